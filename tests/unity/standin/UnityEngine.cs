// COMPILE CHECK ONLY. Declarations of the part of the UnityEngine API that unity_package's Components
// and Samples use, with no behaviour: every body is empty or returns a default. Compiling the package
// against it (make unity-test) proves that code compiles with these signatures and that nothing outside
// this list is used; it does not run anything and says nothing about how Unity behaves.
using System;
using System.Collections.Generic;

namespace UnityEngine
{
    public class Object
    {
        public string name { get; set; }
        public static T Instantiate<T>(T original, Vector3 position, Quaternion rotation) where T : Object { return null; }
        public static void Destroy(Object o) { }
#if UNITY_2023_1_OR_NEWER
        [System.Obsolete("deprecated from Unity 2023.1: FindFirstObjectByType")]
#endif
        public static T FindObjectOfType<T>() where T : Object { return null; }
        public static T FindAnyObjectByType<T>() where T : Object { return null; }
        public static T FindFirstObjectByType<T>() where T : Object { return null; }
        public static bool operator ==(Object a, Object b) { return ReferenceEquals(a, b); }
        public static bool operator !=(Object a, Object b) { return !ReferenceEquals(a, b); }
        public static implicit operator bool(Object o) { return !ReferenceEquals(o, null); }
        public override bool Equals(object o) { return ReferenceEquals(this, o); }
        public override int GetHashCode() { return 0; }
    }

    public class Component : Object
    {
        public Transform transform { get { return null; } }
        public GameObject gameObject { get { return null; } }
        public T GetComponent<T>() { return default(T); }
        public string tag { get; set; }
    }

    public class Behaviour : Component { public bool enabled { get; set; } }
    public class MonoBehaviour : Behaviour { }

    public class ScriptableObject : Object
    {
        public static T CreateInstance<T>() where T : ScriptableObject { return null; }
    }

    public sealed class GameObject : Object
    {
        public GameObject() { }
        public GameObject(string name) { }
        public Transform transform { get { return null; } }
        public string tag { get; set; }
        public T AddComponent<T>() where T : Component { return null; }
        public T GetComponent<T>() { return default(T); }
        public void SetActive(bool value) { }
    }

    public class Transform : Component
    {
        public Vector3 position { get; set; }
        public Quaternion rotation { get; set; }
        public Vector3 localPosition { get; set; }
        public Vector3 lossyScale { get { return default(Vector3); } }
        public Quaternion localRotation { get; set; }
        public Vector3 forward { get { return default(Vector3); } }
        public Vector3 up { get { return default(Vector3); } }
        public int childCount { get { return 0; } }
        public Matrix4x4 worldToLocalMatrix { get { return default(Matrix4x4); } }
        public Matrix4x4 localToWorldMatrix { get { return default(Matrix4x4); } }
        public Transform GetChild(int index) { return null; }
        public void SetParent(Transform parent, bool worldPositionStays) { }
        public void SetPositionAndRotation(Vector3 position, Quaternion rotation) { }
        public Vector3 TransformPoint(Vector3 p) { return default(Vector3); }
        public Vector3 InverseTransformPoint(Vector3 p) { return default(Vector3); }
    }

    public sealed class TextAsset : Object { public byte[] bytes { get { return null; } } public string text { get { return null; } } }
    public sealed class Shader : Object { public static Shader Find(string name) { return null; } }
    public class Material : Object
    {
        public Material(Shader shader) { }
        public Color color { get; set; }
    }

    public sealed class Mesh : Object
    {
        public BoneWeight[] boneWeights { get; set; }
        public Matrix4x4[] bindposes { get; set; }
        public void SetVertices(List<Vector3> vertices) { }
        public void SetTriangles(List<int> triangles, int submesh) { }
        public void RecalculateNormals() { }
        public void RecalculateBounds() { }
    }

    public class Renderer : Component { public Material sharedMaterial { get; set; } }
    public sealed class SkinnedMeshRenderer : Renderer
    {
        public Mesh sharedMesh { get; set; }
        public Transform[] bones { get; set; }
        public Transform rootBone { get; set; }
        public bool updateWhenOffscreen { get; set; }
    }

    public sealed class Camera : Behaviour
    {
        public static Camera main { get { return null; } }
        public Ray ScreenPointToRay(Vector3 position) { return default(Ray); }
    }

    public struct BoneWeight
    {
        public int boneIndex0, boneIndex1;
        public float weight0, weight1;
    }

    public struct Matrix4x4
    {
        public static Matrix4x4 operator *(Matrix4x4 a, Matrix4x4 b) { return default(Matrix4x4); }
    }

    public struct Vector2
    {
        public float x, y;
        public Vector2(float x, float y) { this.x = x; this.y = y; }
        public static implicit operator Vector3(Vector2 v) { return default(Vector3); }
        public Vector2 normalized { get { return default(Vector2); } }
        public static Vector2 operator -(Vector2 a, Vector2 b) { return default(Vector2); }
    }

    public struct Vector3
    {
        public float x, y, z;
        public Vector3(float x, float y, float z) { this.x = x; this.y = y; this.z = z; }
        public static Vector3 right { get { return default(Vector3); } }
        public static Vector3 up { get { return default(Vector3); } }
        public static Vector3 forward { get { return default(Vector3); } }
        public static Vector3 zero { get { return default(Vector3); } }
        public static Vector3 Cross(Vector3 a, Vector3 b) { return default(Vector3); }
        public static Vector3 operator +(Vector3 a, Vector3 b) { return default(Vector3); }
        public static Vector3 operator -(Vector3 a, Vector3 b) { return default(Vector3); }
        public static Vector3 operator *(float s, Vector3 a) { return default(Vector3); }
        public static Vector3 operator *(Vector3 a, float s) { return default(Vector3); }
        public static bool operator ==(Vector3 a, Vector3 b) { return false; }
        public static bool operator !=(Vector3 a, Vector3 b) { return true; }
        public override bool Equals(object o) { return false; }
        public override int GetHashCode() { return 0; }
    }

    public struct Quaternion
    {
        public float x, y, z, w;
        public Quaternion(float x, float y, float z, float w) { this.x = x; this.y = y; this.z = z; this.w = w; }
        public static Quaternion Euler(float x, float y, float z) { return default(Quaternion); }
        public static Quaternion Euler(Vector3 euler) { return default(Quaternion); }
        public static Quaternion Inverse(Quaternion q) { return default(Quaternion); }
        public static Quaternion LookRotation(Vector3 forward) { return default(Quaternion); }
        public static Quaternion operator *(Quaternion a, Quaternion b) { return default(Quaternion); }
        public static Vector3 operator *(Quaternion q, Vector3 v) { return default(Vector3); }
    }

    public struct Color
    {
        public float r, g, b, a;
        public Color(float r, float g, float b, float a = 1f) { this.r = r; this.g = g; this.b = b; this.a = a; }
    }

    public struct Ray { public Vector3 GetPoint(float distance) { return default(Vector3); } }
    public struct Plane
    {
        public Plane(Vector3 normal, Vector3 point) { }
        public bool Raycast(Ray ray, out float enter) { enter = 0f; return false; }
    }

    public static class Mathf
    {
        public const float PI = 3.14159274f;
        public static float Min(float a, float b) { return 0f; }
        public static int Min(int a, int b) { return 0; }
        public static float Sin(float a) { return 0f; }
        public static float Cos(float a) { return 0f; }
        public static float Atan2(float y, float x) { return 0f; }
        public static float Sqrt(float a) { return 0f; }
        public static float Sign(float a) { return 0f; }
        public static float Lerp(float a, float b, float t) { return 0f; }
        public static int CeilToInt(float a) { return 0; }
    }

    public static class Time
    {
        public static float deltaTime { get { return 0f; } }
        public static float time { get { return 0f; } }
    }

#if ENABLE_INPUT_SYSTEM
    // With the Input System package active the legacy Input class throws InvalidOperationException.
    [System.Obsolete("the legacy Input class throws under the Input System package: UnityEngine.InputSystem")]
#endif
    public static class Input
    {
        public static bool GetMouseButtonDown(int button) { return false; }
        public static Vector3 mousePosition { get { return default(Vector3); } }
    }

    public static class Debug
    {
        public static void Log(object message) { }
        public static void LogWarning(object message) { }
        public static void LogError(object message) { }
    }

    public static class Resources { public static T Load<T>(string path) where T : Object { return null; } }

    public static class Gizmos
    {
        public static Color color { get; set; }
        public static void DrawLine(Vector3 a, Vector3 b) { }
        public static void DrawWireSphere(Vector3 c, float r) { }
    }

    public enum RuntimeInitializeLoadType { AfterSceneLoad, BeforeSceneLoad, AfterAssembliesLoaded, BeforeSplashScreen, SubsystemRegistration }

    [AttributeUsage(AttributeTargets.Method)] public sealed class RuntimeInitializeOnLoadMethodAttribute : Attribute { public RuntimeInitializeOnLoadMethodAttribute(RuntimeInitializeLoadType t) { } }
    [AttributeUsage(AttributeTargets.Field)] public sealed class SerializeField : Attribute { }
    [AttributeUsage(AttributeTargets.Field)] public sealed class HideInInspector : Attribute { }
    [AttributeUsage(AttributeTargets.Field)] public sealed class TooltipAttribute : Attribute { public TooltipAttribute(string t) { } }
    [AttributeUsage(AttributeTargets.Field)] public sealed class RangeAttribute : Attribute { public RangeAttribute(float a, float b) { } }
    [AttributeUsage(AttributeTargets.Class)] public sealed class AddComponentMenu : Attribute { public AddComponentMenu(string m) { } }
    [AttributeUsage(AttributeTargets.Class)] public sealed class DefaultExecutionOrder : Attribute { public DefaultExecutionOrder(int o) { } }
    [AttributeUsage(AttributeTargets.Class)] public sealed class CreateAssetMenuAttribute : Attribute { public string menuName { get; set; } public string fileName { get; set; } }
}

#if ENABLE_INPUT_SYSTEM
namespace UnityEngine.InputSystem
{
    public sealed class ButtonControl { public bool wasPressedThisFrame { get { return false; } } }
    public sealed class Vector2Control { public UnityEngine.Vector2 ReadValue() { return default(UnityEngine.Vector2); } }
    public sealed class Mouse
    {
        public static Mouse current { get { return null; } }
        public ButtonControl leftButton { get { return null; } }
        public Vector2Control position { get { return null; } }
    }
}
#endif
