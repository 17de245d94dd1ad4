// A designer path: waypoints in this transform's space, optionally looping, drawn as gizmos. Hands on
// its points in a SwimWorld's plane as the interleaved (x, y) buffer the runtime takes.
using UnityEngine;

namespace Swimkit.Components
{
    [AddComponentMenu("swimkit/Swim Path")]
    public sealed class SwimPath : MonoBehaviour
    {
        [SerializeField] Vector3[] waypoints = { new Vector3(-3f, 0f, 0f), new Vector3(0f, 0f, 3f), new Vector3(3f, 0f, 0f) };
        [SerializeField] bool loop = true;
        [SerializeField] Color color = new Color(0.2f, 0.8f, 1f, 1f);

        public bool Loop { get { return loop; } }
        public int Count { get { return waypoints == null ? 0 : waypoints.Length; } }

        public void SetWaypoints(Vector3[] localPoints, bool isLoop)
        {
            waypoints = localPoints;
            loop = isLoop;
        }

        /// <summary>The waypoints in world's plane as (x0, y0, x1, y1, ...).</summary>
        public float[] PlanePoints(SwimWorld world)
        {
            var xy = new float[2 * Count];
            for (int i = 0; i < Count; i++)
            {
                Vector2 p = world.ToPlane(transform.TransformPoint(waypoints[i]));
                xy[2 * i] = p.x;
                xy[2 * i + 1] = p.y;
            }
            return xy;
        }

        void OnDrawGizmos()
        {
            if (Count == 0) return;
            Gizmos.color = color;
            for (int i = 0; i < Count; i++)
            {
                Vector3 a = transform.TransformPoint(waypoints[i]);
                Gizmos.DrawWireSphere(a, 0.1f);
                if (i + 1 < Count || (loop && Count > 2))
                    Gizmos.DrawLine(a, transform.TransformPoint(waypoints[(i + 1) % Count]));
            }
        }
    }
}
