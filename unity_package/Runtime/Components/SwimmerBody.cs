// Drives a rigged model from one runtime swimmer: adds the swimmer at this transform's pose, steers it
// (direction, goal transform or SwimPath) and each LateUpdate lays the mapped bones onto the per-link
// transforms of the world's batched read. Link k -> bone, with the bone axis that the link's forward
// lies along and an extra rotation / position offset per bone. A SwimSchool attaches swimmers it spawns
// instead of this component adding its own. The logic lives in Core: the spawn heading from the model's
// forward axis (PlaneMapping.Heading), goal changes (Swimmer.FollowGoal, which sends the first goal
// wherever it is), the batched link read (World.Link) and teardown in any order (World.RemoveIfPresent,
// School.Release); this component forwards Unity's messages and reads and writes Transforms.
using System;
using UnityEngine;
using Swimkit.Native;

namespace Swimkit.Components
{
    [Serializable]
    public sealed class BoneBinding
    {
        public Transform bone;
        public BoneAxis axis = BoneAxis.PositiveX;
        public Vector3 rotationOffset;
        public Vector3 positionOffset;
    }

    public enum SteeringMode { None, Direction, Goal, Path }

    [AddComponentMenu("swimkit/Swimmer Body")]
    public sealed class SwimmerBody : MonoBehaviour
    {
        [SerializeField] SwimWorld world;
        [Tooltip("None: the package's shipped default controller")]
        [SerializeField] ControllerAsset controller;
        [Tooltip("The model's own forward axis, which the swimmer's heading at spawn is read from (Unity models usually face +Z)")]
        [SerializeField] BoneAxis modelForward = BoneAxis.PositiveZ;
        [Tooltip("One entry per controller link, link 0 (the root) first")]
        [SerializeField] BoneBinding[] bones = new BoneBinding[0];
        [Tooltip("Set every bone's position too (off: only the root moves, the others only rotate)")]
        [SerializeField] bool drivePositions;
        [Tooltip("The bone chain 'Guess from chain' walks (editor button)")]
        [SerializeField] Transform chainRoot;

        [SerializeField] SteeringMode steering = SteeringMode.Goal;
        [SerializeField] Vector3 direction = Vector3.right;
        [SerializeField] Transform goal;
        [SerializeField] SwimPath path;
        [Tooltip("m/s; 0: the controller's own (nominal) speed, the pace its training data swam at")]
        [SerializeField] float speed;
        [SerializeField] float arrivalRadius = 0.3f;

        Swimmer swimmer;
        Quaternion[] offsets = new Quaternion[0];

        public Swimmer Swimmer { get { return swimmer; } }
        public BoneBinding[] Bones { get { return bones; } set { bones = value; CacheOffsets(); } }
        public Transform ChainRoot { get { return chainRoot; } }
        public ControllerAsset ControllerAsset { get { return controller; } set { controller = value; } }
        /// <summary>The model's forward axis (default +Z), which the spawn heading is read from.</summary>
        public BoneAxis ModelForward { get { return modelForward; } set { modelForward = value; } }

        /// <summary>Drives this body from a school's member: when this body is destroyed the member leaves its
        /// school and the world (Swimmer.Leave).</summary>
        public void Attach(SwimWorld owner, Swimmer member)
        {
            world = owner;
            swimmer = member;
            steering = SteeringMode.None;
        }

        void Start()
        {
            CacheOffsets();
            if (swimmer != null) return;
            if (world == null) world = SwimWorld.FindOrCreate();
            World w = world.World;
            if (w == null) return;   // no native plugin here: said once by NativeSupport
            swimmer = w.AddSwimmer(ControllerAsset.ControllerFor(controller, this), world.ToPlanePose(transform, modelForward));
            if (steering == SteeringMode.Path && path != null)
                swimmer.SetPath(path.PlanePoints(world), CurrentPace, path.Loop, arrivalRadius);
            if (steering == SteeringMode.Direction)
            {
                Vector2 d = world.ToPlaneDirection(direction);
                swimmer.SetDirection(d.x, d.y, CurrentPace);
            }
        }

        void CacheOffsets()
        {
            if (offsets.Length != bones.Length) offsets = new Quaternion[bones.Length];
            for (int k = 0; k < bones.Length; k++)
                offsets[k] = UnityPlane.Rotation(BoneChainGuess.ToForward(bones[k].axis)) * Quaternion.Euler(bones[k].rotationOffset);
        }

        float CurrentPace { get { return swimmer.Controller.Pace(speed); } }

        /// <summary>Swims toward a world-space point from now on.</summary>
        public void SetGoal(Vector3 worldPoint)
        {
            if (!Live) return;
            Vector2 g = world.ToPlane(worldPoint);
            swimmer.SetGoal(g.x, g.y, CurrentPace, arrivalRadius);
        }

        bool Live { get { return swimmer != null && world != null && swimmer.IsLiveIn(world.Existing); } }

        void LateUpdate()
        {
            if (!Live) return;
            if (steering == SteeringMode.Goal && goal != null)
            {
                Vector2 g = world.ToPlane(goal.position);
                swimmer.FollowGoal(g.x, g.y, CurrentPace, arrivalRadius);
            }
            int n = Mathf.Min(bones.Length, swimmer.Controller.LinkCount);
            for (int k = 0; k < n; k++)
            {
                Transform b = bones[k].bone;
                if (b == null) continue;
                Vector3 p;
                Quaternion r;
                world.LinkPose(swimmer.Id, k, out p, out r);
                Quaternion rotation = r * offsets[k];
                if (k == 0 || drivePositions) b.SetPositionAndRotation(p + r * bones[k].positionOffset, rotation);
                else b.rotation = rotation;
            }
        }

        // Whatever Unity destroyed first: nothing once the world or the swimmer is gone.
        void OnDestroy()
        {
            if (swimmer != null) swimmer.Leave();
            swimmer = null;
        }
    }
}
