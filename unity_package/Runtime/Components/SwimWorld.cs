// The runtime world of a scene: created on Awake, stepped once per frame with the frame's game time
// (the runtime runs each controller at its own fixed control rate and interpolates between ticks), and
// every swimmer's links read in one batched call. Its transform is the swimming plane's origin: runtime
// metres times metresToUnits, laid on its XZ plane (TopDown) or its XY plane (Side).
using System;
using UnityEngine;
using Swimkit.Native;

namespace Swimkit.Components
{
    [DefaultExecutionOrder(-100)]
    [AddComponentMenu("swimkit/Swim World")]
    public sealed class SwimWorld : MonoBehaviour
    {
        [SerializeField] PlaneView view = PlaneView.TopDown;
        [Tooltip("Unity units per runtime metre")]
        [SerializeField] float metresToUnits = 1f;
        [Tooltip("Read-backs between the last two control ticks (smooth at any frame rate)")]
        [SerializeField] bool interpolation = true;
        [SerializeField] bool projection = true;

        World world;

        /// <summary>Raised once per event of the last step (arrived, path finished, ...).</summary>
        public event Action<SwkEvent> EventRaised;

        public PlaneView View { get { return view; } }
        public float MetresToUnits { get { return metresToUnits; } }

        public World World
        {
            get
            {
                if (world == null)
                {
                    world = new World();
                    world.Interpolation = interpolation;
                    world.Projection = projection;
                }
                return world;
            }
        }

        // Loads ONNX Runtime, then libswimkit, before any scene script can call the runtime.
        [RuntimeInitializeOnLoadMethod(RuntimeInitializeLoadType.SubsystemRegistration)]
        static void LoadNativeLibraries() { SwimkitLibrary.Initialize(); }

        void Awake() { if (World == null) throw new InvalidOperationException("no runtime world"); }

        void Update()
        {
            float dt = Mathf.Min(Time.deltaTime, 1f);
            if (dt <= 0f || world == null) return;
            world.Step(dt);
            world.ReadLinks();
            if (EventRaised != null)
                for (int i = 0; i < world.EventCount; i++) EventRaised(world.Events[i]);
        }

        void OnDestroy()
        {
            if (world != null) world.Dispose();
            world = null;
        }

        /// <summary>World-space frame of link k of a swimmer, from the last batched read.</summary>
        public void LinkPose(ulong swimmer, int k, out Vector3 position, out Quaternion rotation)
        {
            SwkTransform2 t = world.Links[world.LinkOffset(swimmer) + k];
            UnityPlane.ToWorld(transform, t, view, metresToUnits, out position, out rotation);
        }

        public Vector2 ToPlane(Vector3 worldPosition) { return UnityPlane.ToPlane(transform, worldPosition, view, metresToUnits); }

        public SwkPose2 ToPlanePose(Transform t)
        {
            Vector2 p = ToPlane(t.position);
            return new SwkPose2(p.x, p.y, UnityPlane.Heading(transform, t.rotation, view));
        }

        /// <summary>The plane direction of a world-space direction (not normalised).</summary>
        public Vector2 ToPlaneDirection(Vector3 worldDirection)
        {
            return ToPlane(transform.position + worldDirection) - ToPlane(transform.position);
        }

        /// <summary>For samples and first scenes: the main camera (made if missing) looking straight down at
        /// the origin from height.</summary>
        public static Camera TopDownCamera(float height)
        {
            Camera cam = Camera.main;
            if (cam == null) cam = new GameObject("Main Camera") { tag = "MainCamera" }.AddComponent<Camera>();
            cam.transform.SetPositionAndRotation(new Vector3(0f, height, 0f), Quaternion.Euler(90f, 0f, 0f));
            return cam;
        }

        public static SwimWorld FindOrCreate()
        {
            var w = FindObjectOfType<SwimWorld>();
            return w != null ? w : new GameObject("Swim World").AddComponent<SwimWorld>();
        }
    }
}
