// COMPILE CHECK ONLY: the part of the UnityEditor API that unity_package/Editor uses, with no behaviour
// (see UnityEngine.cs).
using System;

namespace UnityEditor
{
    public class Editor : UnityEngine.ScriptableObject
    {
        public UnityEngine.Object target { get { return null; } }
        public virtual void OnInspectorGUI() { }
        public bool DrawDefaultInspector() { return false; }
    }

    [AttributeUsage(AttributeTargets.Class)] public sealed class CustomEditor : Attribute { public CustomEditor(Type t) { } }
    [AttributeUsage(AttributeTargets.Method)] public sealed class MenuItem : Attribute { public MenuItem(string path) { } }
    [AttributeUsage(AttributeTargets.Method)] public sealed class InitializeOnLoadMethodAttribute : Attribute { }

    public static class EditorUtility
    {
        public static bool DisplayDialog(string title, string message, string ok) { return false; }
        public static string OpenFilePanel(string title, string directory, string extension) { return null; }
        public static void SetDirty(UnityEngine.Object o) { }
    }

    public static class SessionState
    {
        public static bool GetBool(string key, bool defaultValue) { return defaultValue; }
        public static void SetBool(string key, bool value) { }
    }

    public static class Undo { public static void RecordObject(UnityEngine.Object o, string name) { } }

    public static class AssetDatabase
    {
        public static string GenerateUniqueAssetPath(string path) { return path; }
        public static void CreateAsset(UnityEngine.Object asset, string path) { }
        public static void SaveAssets() { }
        public static string GetAssetPath(UnityEngine.Object asset) { return null; }
        public static bool IsValidFolder(string path) { return false; }
    }

    public static class Selection { public static UnityEngine.Object activeObject { get; set; } }
}

namespace UnityEngine
{
    public static class GUILayout { public static bool Button(string text) { return false; } }
}
