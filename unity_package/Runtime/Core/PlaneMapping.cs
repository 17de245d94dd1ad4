// The runtime's swimming plane (x-y, right-handed, angles counter-clockwise from +x; swimkit.h) in a
// Y-up, left-handed engine frame such as Unity's, without UnityEngine types. Top view (the floor
// plane): plane (x, y) -> (x, 0, y), angle a -> yaw -a about +Y. Side view: (x, y) -> (x, y, 0),
// angle a about +Z. Both keep the picture unmirrored. A swimmer's forward (+x of its root) maps to the
// engine's +X at angle 0. A model's own forward (Unity models usually face +Z) gives the heading a
// swimmer spawns with (Heading), and lengths such as an obstacle's radius scale by the plane origin's
// scale as positions do (LengthToPlane).
using System;

namespace Swimkit
{
    public enum PlaneView
    {
        /// <summary>The plane lies on the floor (XZ): fish seen from above.</summary>
        TopDown = 0,
        /// <summary>The plane is the XY wall: fish seen from the side.</summary>
        Side = 1,
    }

    /// <summary>A position and a rotation (quaternion x, y, z, w) in the engine frame.</summary>
    public struct EngineFrame
    {
        public float Px, Py, Pz;
        public float Qx, Qy, Qz, Qw;
    }

    public static class PlaneMapping
    {
        /// <summary>Engine position and rotation of a plane transform, scaled by metresToUnits.</summary>
        public static EngineFrame ToEngine(float x, float y, float angle, PlaneView view, float metresToUnits)
        {
            var f = new EngineFrame();
            float h = 0.5f * angle, s = (float)Math.Sin(h), c = (float)Math.Cos(h);
            f.Qw = c;
            if (view == PlaneView.TopDown)
            {
                f.Px = x * metresToUnits; f.Py = 0f; f.Pz = y * metresToUnits;
                f.Qy = -s;   // yaw -angle about +Y
            }
            else
            {
                f.Px = x * metresToUnits; f.Py = y * metresToUnits; f.Pz = 0f;
                f.Qz = s;    // angle about +Z
            }
            return f;
        }

        /// <summary>The plane point of an engine position (the off-plane coordinate is dropped).</summary>
        public static void ToPlane(float ex, float ey, float ez, PlaneView view, float metresToUnits, out float x, out float y)
        {
            x = ex / metresToUnits;
            y = (view == PlaneView.TopDown ? ez : ey) / metresToUnits;
        }

        /// <summary>The plane angle of an engine yaw (degrees about +Y, top view) or roll (about +Z, side view).</summary>
        public static float AngleFromEngineDegrees(float degrees, PlaneView view)
        {
            float a = degrees * (float)(Math.PI / 180.0);
            return view == PlaneView.TopDown ? -a : a;
        }

        /// <summary>The unit vector of a model axis in its own frame.</summary>
        public static void AxisVector(BoneAxis axis, out float x, out float y, out float z)
        {
            x = y = z = 0f;
            switch (axis)
            {
                case BoneAxis.PositiveX: x = 1f; break;
                case BoneAxis.NegativeX: x = -1f; break;
                case BoneAxis.PositiveY: y = 1f; break;
                case BoneAxis.NegativeY: y = -1f; break;
                case BoneAxis.PositiveZ: z = 1f; break;
                case BoneAxis.NegativeZ: z = -1f; break;
                default: throw new ArgumentOutOfRangeException("axis");
            }
        }

        /// <summary>Rotates (x, y, z) by the unit quaternion (qx, qy, qz, qw).</summary>
        public static void Rotate(float qx, float qy, float qz, float qw, ref float x, ref float y, ref float z)
        {
            // v + 2 w (q x v) + 2 q x (q x v)
            float tx = 2f * (qy * z - qz * y), ty = 2f * (qz * x - qx * z), tz = 2f * (qx * y - qy * x);
            float rx = x + qw * tx + (qy * tz - qz * ty);
            float ry = y + qw * ty + (qz * tx - qx * tz);
            float rz = z + qw * tz + (qx * ty - qy * tx);
            x = rx; y = ry; z = rz;
        }

        /// <summary>The plane heading of a model whose rotation relative to the plane's origin is (qx, qy, qz,
        /// qw) and whose forward is its forward axis (Unity models: usually PositiveZ; the procedural fish:
        /// PositiveX).</summary>
        public static float Heading(float qx, float qy, float qz, float qw, BoneAxis forward, PlaneView view)
        {
            float x, y, z;
            AxisVector(forward, out x, out y, out z);
            Rotate(qx, qy, qz, qw, ref x, ref y, ref z);
            return (float)(view == PlaneView.TopDown ? Math.Atan2(z, x) : Math.Atan2(y, x));
        }

        /// <summary>A length in engine units (an obstacle's radius) in plane metres, under a plane origin of
        /// scale (sx, sy, sz): positions pass through the origin's scale, so lengths do too (the geometric
        /// mean of the plane's two axes: X and Z for TopDown, X and Y for Side).</summary>
        public static float LengthToPlane(float units, float sx, float sy, float sz, PlaneView view, float metresToUnits)
        {
            float s = (float)Math.Sqrt(Math.Abs(sx * (view == PlaneView.TopDown ? sz : sy)));
            return units / (s * metresToUnits);
        }
    }
}
