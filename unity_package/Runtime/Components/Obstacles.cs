// Obstacle components: a solid circle (radius around this transform) and a wall (a half-plane through
// this transform whose water side faces its +Z in TopDown view, +Y in Side view). Each registers with a
// SwimWorld while enabled; every swimmer steers away from it. Drawn as gizmos.
using UnityEngine;

namespace Swimkit.Components
{
    public abstract class SwimObstacle : MonoBehaviour
    {
        [SerializeField] protected SwimWorld world;
        ulong id;

        protected abstract ulong Register(World w);

        void OnEnable()
        {
            if (world == null) world = SwimWorld.FindOrCreate();
            id = Register(world.World);
        }

        void OnDisable()
        {
            if (id != 0 && world != null && world.World != null) world.World.RemoveObstacle(id);
            id = 0;
        }
    }

    [AddComponentMenu("swimkit/Circle Obstacle")]
    public sealed class CircleObstacle : SwimObstacle
    {
        [Tooltip("Radius in Unity units")]
        [SerializeField] float radius = 1f;

        protected override ulong Register(World w)
        {
            Vector2 c = world.ToPlane(transform.position);
            return w.AddCircle(c.x, c.y, radius / world.MetresToUnits);
        }

        void OnDrawGizmos()
        {
            Gizmos.color = new Color(1f, 0.5f, 0.2f, 1f);
            Gizmos.DrawWireSphere(transform.position, radius);
        }
    }

    [AddComponentMenu("swimkit/Wall Obstacle")]
    public sealed class WallObstacle : SwimObstacle
    {
        Vector3 WaterSide
        {
            get { return world != null && world.View == PlaneView.Side ? transform.up : transform.forward; }
        }

        protected override ulong Register(World w)
        {
            Vector2 p = world.ToPlane(transform.position);
            Vector2 n = world.ToPlaneDirection(WaterSide).normalized;
            return w.AddWall(p.x, p.y, n.x, n.y);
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
