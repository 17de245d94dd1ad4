// Obstacle components: a solid circle (radius around this transform) and a wall (a half-plane through
// this transform whose water side faces its +Z in TopDown view, +Y in Side view). Each registers with a
// SwimWorld while enabled and follows its transform: Core's ObstacleSlot re-registers it when it moved
// or changed (checked every frame before the world steps; nothing is sent while it stays put) and
// removes it safely whatever Unity destroys first. The circle's radius, in world units, passes through
// the world's scale as positions do. Every swimmer steers away from them. Drawn as gizmos.
using UnityEngine;

namespace Swimkit.Components
{
    public abstract class SwimObstacle : MonoBehaviour
    {
        [SerializeField] protected SwimWorld world;
        readonly ObstacleSlot slot = new ObstacleSlot();

        /// <summary>The runtime id while registered, else 0.</summary>
        public ulong Id { get { return slot.Id; } }

        protected abstract void Sync(World w, ObstacleSlot s);

        void OnEnable()
        {
            if (world == null) world = SwimWorld.FindOrCreate();
            Resync();
        }

        void Update() { Resync(); }

        void Resync()
        {
            World w = world != null ? world.World : null;
            if (w == null) { slot.Release(); return; }
            Sync(w, slot);
        }

        void OnDisable() { slot.Release(); }
    }

    [DefaultExecutionOrder(-200)]   // registered before SwimWorld (-100) steps
    [AddComponentMenu("swimkit/Circle Obstacle")]
    public sealed class CircleObstacle : SwimObstacle
    {
        [Tooltip("Radius in Unity units (world space)")]
        [SerializeField] float radius = 1f;

        public float Radius { get { return radius; } set { radius = value; } }

        protected override void Sync(World w, ObstacleSlot s)
        {
            Vector2 c = world.ToPlane(transform.position);
            s.SyncCircle(w, c.x, c.y, world.ToPlaneLength(radius));
        }

        void OnDrawGizmos()
        {
            Gizmos.color = new Color(1f, 0.5f, 0.2f, 1f);
            Gizmos.DrawWireSphere(transform.position, radius);
        }
    }

    [DefaultExecutionOrder(-200)]
    [AddComponentMenu("swimkit/Wall Obstacle")]
    public sealed class WallObstacle : SwimObstacle
    {
        Vector3 WaterSide
        {
            get { return world != null && world.View == PlaneView.Side ? transform.up : transform.forward; }
        }

        protected override void Sync(World w, ObstacleSlot s)
        {
            Vector2 p = world.ToPlane(transform.position);
            Vector2 n = world.ToPlaneDirection(WaterSide).normalized;
            s.SyncWall(w, p.x, p.y, n.x, n.y);
        }

        void OnDrawGizmos()
        {
            Gizmos.color = new Color(1f, 0.5f, 0.2f, 1f);
            Vector3 along = Vector3.Cross(WaterSide, world != null && world.View == PlaneView.Side ? Vector3.forward : Vector3.up);
            Gizmos.DrawLine(transform.position - 5f * along, transform.position + 5f * along);
            Gizmos.DrawLine(transform.position, transform.position + WaterSide);
        }
    }
}
