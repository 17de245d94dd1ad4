// The runtime world of a scene: created on Awake, stepped once per frame with the frame's game time
// (the runtime runs each controller at its own fixed control rate and interpolates between ticks), and
// every swimmer's links read in one batched call. Its transform is the swimming plane's origin: runtime
// metres times metresToUnits, laid on its XZ plane (TopDown) or its XY plane (Side). The world's
// lifetime is Core's WorldHost: World creates it, Existing (for cleanup) never does. Where the native
// plugin cannot load, World is null and the package says so once (NativeSupport).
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

        WorldHost host;

        /// <summary>Raised once per event of the last step (arrived, path finished, ...).</summary>
        public event Action<SwkEvent> EventRaised;

        public PlaneView View { get { return view; } }
        public float MetresToUnits { get { return metresToUnits; } }

        WorldHost Host
        {
            get
            {
                if (host == null)
                    host = new WorldHost(w => { w.Interpolation = interpolation; w.Projection = projection; }, NativeSupport.Report);
                return host;
            }
        }

        /// <summary>The runtime world, created on first use; null where the native plugin cannot load (said
        /// once) and after this component is destroyed. Cleanup code uses Existing instead.</summary>
        public World World { get { return Host.GetOrCreate(); } }

        /// <summary>The world if it exists; never creates one (safe in OnDisable / OnDestroy, whatever order
        /// Unity destroys objects in).</summary>
        public World Existing { get { return host == null ? null : host.Existing; } }

        // Loads ONNX Runtime, then libswimkit, before any scene script can call the runtime; where no plugin
        // loads it says so once and returns.
        [RuntimeInitializeOnLoadMethod(RuntimeInitializeLoadType.SubsystemRegistration)]
        static void LoadNativeLibraries() { NativeSupport.Available(); }

        void Awake() { if (World == null) enabled = false; }

        void Update()
        {
            World world = Existing;
            float dt = Mathf.Min(Time.deltaTime, SwkConstants.MaxStepDt);
            if (dt <= 0f || world == null) return;
            world.Step(dt);
            world.ReadLinks();
            if (EventRaised != null)
                for (int i = 0; i < world.EventCount; i++) EventRaised(world.Events[i]);
        }

        void OnDestroy() { Host.Dispose(); }

        /// <summary>World-space frame of link k of a swimmer, from the last batched read (read again in the
        /// new layout after an add or remove: World.Link).</summary>
        public void LinkPose(ulong swimmer, int k, out Vector3 position, out Quaternion rotation)
        {
            SwkTransform2 t = Existing.Link(swimmer, k);
            UnityPlane.ToWorld(transform, t, view, metresToUnits, out position, out rotation);
        }

        public Vector2 ToPlane(Vector3 worldPosition) { return UnityPlane.ToPlane(transform, worldPosition, view, metresToUnits); }

        /// <summary>The plane pose of a transform whose model faces its forward axis (Unity models usually
        /// +Z: BoneAxis.PositiveZ).</summary>
        public SwkPose2 ToPlanePose(Transform t, BoneAxis forward = BoneAxis.PositiveZ)
        {
            Vector2 p = ToPlane(t.position);
            return new SwkPose2(p.x, p.y, UnityPlane.Heading(transform, t.rotation, view, forward));
        }

        /// <summary>A length in world units (an obstacle's radius) in plane metres: divided by this
        /// transform's scale along the plane, as positions are, and by metresToUnits.</summary>
        public float ToPlaneLength(float units)
        {
            Vector3 s = transform.lossyScale;
            return PlaneMapping.LengthToPlane(units, s.x, s.y, s.z, view, metresToUnits);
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
#if UNITY_2023_1_OR_NEWER
            var w = FindFirstObjectByType<SwimWorld>();
#else
            var w = FindObjectOfType<SwimWorld>();
#endif
            return w != null ? w : new GameObject("Swim World").AddComponent<SwimWorld>();
        }
    }
}
