// UnityEngine types for PlaneMapping: a SwimWorld's plane (its own transform, view and scale) to
// world-space positions and rotations, and back.
using UnityEngine;
using Swimkit.Native;

namespace Swimkit.Components
{
    public static class UnityPlane
    {
        public static Vector3 Position(EngineFrame f) { return new Vector3(f.Px, f.Py, f.Pz); }
        public static Quaternion Rotation(EngineFrame f) { return new Quaternion(f.Qx, f.Qy, f.Qz, f.Qw); }

        /// <summary>A plane transform in world space, given the plane's origin transform.</summary>
        public static void ToWorld(Transform origin, SwkTransform2 t, PlaneView view, float metresToUnits,
                                   out Vector3 position, out Quaternion rotation)
        {
            EngineFrame f = PlaneMapping.ToEngine(t.x, t.y, t.angle, view, metresToUnits);
            position = origin.TransformPoint(Position(f));
            rotation = origin.rotation * Rotation(f);
        }

        /// <summary>The plane point of a world-space position.</summary>
        public static Vector2 ToPlane(Transform origin, Vector3 world, PlaneView view, float metresToUnits)
        {
            Vector3 local = origin.InverseTransformPoint(world);
            float x, y;
            PlaneMapping.ToPlane(local.x, local.y, local.z, view, metresToUnits, out x, out y);
            return new Vector2(x, y);
        }

        /// <summary>The plane heading of a world-space rotation whose model faces its forward axis.</summary>
        public static float Heading(Transform origin, Quaternion world, PlaneView view, BoneAxis forward)
        {
            Quaternion q = Quaternion.Inverse(origin.rotation) * world;
            return PlaneMapping.Heading(q.x, q.y, q.z, q.w, forward, view);
        }
    }
}
