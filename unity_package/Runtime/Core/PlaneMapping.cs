// The runtime's swimming plane (x-y, right-handed, angles counter-clockwise from +x; swimkit.h) in a
// Y-up, left-handed engine frame such as Unity's, without UnityEngine types. Top view (the floor
// plane): plane (x, y) -> (x, 0, y), angle a -> yaw -a about +Y. Side view: (x, y) -> (x, y, 0),
// angle a about +Z. Both keep the picture unmirrored. A swimmer's forward (+x of its root) maps to the
// engine's +X at angle 0.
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
    }
}
