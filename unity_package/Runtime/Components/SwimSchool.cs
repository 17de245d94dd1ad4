// A school spawned from a prefab: count instances around this transform, each a runtime swimmer in one
// school whose steering radii and weights are edited in the inspector (pushed to the runtime when they
// change in play mode). The school follows a goal transform or a SwimPath. Each instance's SwimmerBody
// (added if the prefab has none, driving its root only) is attached to its member. Core holds the logic:
// School.Spawn makes members the school owns, a destroyed member's body releases its swimmer
// (School.Release), destroying this component dissolves the school and its members (School.Dissolve),
// FollowGoal sends the first goal wherever it is, no controller asset means the shipped default, and the
// spawn grid is centred on this transform (School.GridOffset).
using UnityEngine;
using Swimkit.Native;

namespace Swimkit.Components
{
    [System.Serializable]
    public struct SchoolSettings
    {
        [Tooltip("m: alignment and cohesion look this far")] public float neighborRadius;
        [Tooltip("m: closer neighbours push apart")] public float separationRadius;
        [Tooltip("m: obstacles closer than this push away")] public float avoidDistance;
        [Tooltip("m/s: the members' desired speed; 0: the controller's own (nominal) speed")] public float speed;
        public float separation, alignment, cohesion, goal, avoid;

        public static SchoolSettings From(SwkSchoolParams p)
        {
            return new SchoolSettings
            {
                neighborRadius = p.neighbor_radius, separationRadius = p.separation_radius, avoidDistance = p.avoid_distance,
                speed = p.speed, separation = p.w_separation, alignment = p.w_alignment, cohesion = p.w_cohesion,
                goal = p.w_goal, avoid = p.w_avoid,
            };
        }

        /// <summary>The runtime's parameters; a speed of 0 or less becomes nominalSpeed.</summary>
        public SwkSchoolParams ToNative(float nominalSpeed)
        {
            return new SwkSchoolParams
            {
                neighbor_radius = neighborRadius, separation_radius = separationRadius, avoid_distance = avoidDistance,
                speed = speed > 0f ? speed : nominalSpeed, w_separation = separation, w_alignment = alignment, w_cohesion = cohesion, w_goal = goal,
                w_avoid = avoid,
            };
        }
    }

    [AddComponentMenu("swimkit/Swim School")]
    public sealed class SwimSchool : MonoBehaviour
    {
        [SerializeField] SwimWorld world;
        [Tooltip("None: the package's shipped default controller")]
        [SerializeField] ControllerAsset controller;
        [SerializeField] GameObject prefab;
        [Tooltip("The members' forward axis when the prefab has no Swimmer Body (one that has uses its own Model Forward)")]
        [SerializeField] BoneAxis modelForward = BoneAxis.PositiveZ;
        [SerializeField, Range(1, 5000)] int count = 50;
        [Tooltip("Unity units: members spawn on a grid this far apart")]
        [SerializeField] float spacing = 0.5f;
        [SerializeField] SchoolSettings settings;
        [SerializeField] bool settingsInitialized;
        [SerializeField] Transform goal;
        [SerializeField] SwimPath path;

        School school;
        Controller running;

        public School School { get { return school; } }
        /// <summary>Sets up a school made from code (before its Start runs).</summary>
        public void Configure(SwimWorld owner, ControllerAsset asset, GameObject instancePrefab, int members, SwimPath followPath)
        {
            world = owner;
            controller = asset;
            prefab = instancePrefab;
            count = members;
            path = followPath;
        }

        void Reset() { InitSettings(); }

        void InitSettings()
        {
            settings = SchoolSettings.From(School.DefaultParams());
            settings.speed = 0f;  // the controller's nominal speed: the pace its training data swam at
            settingsInitialized = true;
        }

        void Start()
        {
            if (!settingsInitialized) InitSettings();
            if (world == null) world = SwimWorld.FindOrCreate();
            World w = world.World;
            if (w == null) return;   // no native plugin here: said once by NativeSupport
            running = ControllerAsset.ControllerFor(controller, this);
            school = w.CreateSchool(settings.ToNative(running.Pace(0f)));
            for (int i = 0; i < count; i++)
            {
                float dx, dz;
                School.GridOffset(i, count, spacing, out dx, out dz);
                Vector3 at = transform.TransformPoint(new Vector3(dx, 0f, dz));
                GameObject go = prefab != null ? Instantiate(prefab, at, transform.rotation) : new GameObject("member " + i);
                go.transform.position = at;
                SwimmerBody body = go.GetComponent<SwimmerBody>();
                if (body == null)
                {
                    body = go.AddComponent<SwimmerBody>();
                    body.ModelForward = modelForward;
                    body.Bones = new[] { new BoneBinding { bone = go.transform, axis = modelForward } };
                }
                Swimmer member = school.Spawn(running, world.ToPlanePose(go.transform, body.ModelForward));
                body.Attach(world, member);
                go.SetActive(true);
            }
            if (path != null) school.SetPath(path.PlanePoints(world), path.Loop);
        }

        bool Live { get { return school != null && world != null && school.IsLiveIn(world.Existing); } }

        void Update()
        {
            if (!Live || goal == null) return;
            Vector2 g = world.ToPlane(goal.position);
            school.FollowGoal(g.x, g.y);
        }

        void OnValidate()
        {
            if (Live) school.Params = settings.ToNative(running.Pace(0f));
        }

        // The members it spawned leave the world with it (their GameObjects stay, undriven); nothing once the
        // world is gone.
        void OnDestroy()
        {
            if (school != null) school.Dissolve();
            school = null;
        }
    }
}
