// Polyline maths for designer paths in the runtime plane: the interleaved (x, y) buffer the runtime's
// set_path calls take, length, the point at a distance along the path, and the nearest point. Points
// are given as parallel x / y arrays so the Components layer can fill them from Vector3s without
// allocating per call.
using System;

namespace Swimkit
{
    public static class PathMath
    {
        /// <summary>Writes count points as (x0, y0, x1, y1, ...) into xy (length at least 2 * count).</summary>
        public static void Interleave(float[] xs, float[] ys, int count, float[] xy)
        {
            if (xs == null || ys == null || xy == null) throw new ArgumentNullException(xs == null ? "xs" : ys == null ? "ys" : "xy");
            if (count < 0 || count > xs.Length || count > ys.Length)
                throw new ArgumentOutOfRangeException("count", "count " + count + " exceeds the point arrays");
            if (xy.Length < 2 * count) throw new ArgumentException("xy holds " + xy.Length + " floats, needs " + 2 * count, "xy");
            for (int i = 0; i < count; i++)
            {
                xy[2 * i] = xs[i];
                xy[2 * i + 1] = ys[i];
            }
        }

        static int SegmentCount(int count, bool loop) { return count < 2 ? 0 : (loop ? count : count - 1); }

        /// <summary>Length of the polyline through (xy) pairs; a loop adds the closing segment.</summary>
        public static float Length(float[] xy, bool loop)
        {
            int n = xy.Length / 2;
            float total = 0f;
            for (int i = 0; i < SegmentCount(n, loop); i++)
            {
                int j = (i + 1) % n;
                total += Hypot(xy[2 * j] - xy[2 * i], xy[2 * j + 1] - xy[2 * i + 1]);
            }
            return total;
        }

        /// <summary>The point at arc length distance along the path (clamped, or wrapped for a loop).</summary>
        public static void PointAt(float[] xy, bool loop, float distance, out float x, out float y)
        {
            int n = xy.Length / 2;
            if (n == 0) throw new ArgumentException("the path has no points", "xy");
            x = xy[0];
            y = xy[1];
            int segments = SegmentCount(n, loop);
            if (segments == 0) return;
            float length = Length(xy, loop);
            if (loop && length > 0f) distance = distance - length * (float)Math.Floor(distance / length);
            if (distance <= 0f) return;
            for (int i = 0; i < segments; i++)
            {
                int j = (i + 1) % n;
                float dx = xy[2 * j] - xy[2 * i], dy = xy[2 * j + 1] - xy[2 * i + 1];
                float seg = Hypot(dx, dy);
                if (distance <= seg && seg > 0f)
                {
                    float t = distance / seg;
                    x = xy[2 * i] + t * dx;
                    y = xy[2 * i + 1] + t * dy;
                    return;
                }
                distance -= seg;
            }
            int last = loop ? 0 : n - 1;
            x = xy[2 * last];
            y = xy[2 * last + 1];
        }

        /// <summary>The nearest point of the path to (px, py); returns its distance.</summary>
        public static float Nearest(float[] xy, bool loop, float px, float py, out float x, out float y)
        {
            int n = xy.Length / 2;
            if (n == 0) throw new ArgumentException("the path has no points", "xy");
            x = xy[0];
            y = xy[1];
            float best = Hypot(px - x, py - y);
            for (int i = 0; i < SegmentCount(n, loop); i++)
            {
                int j = (i + 1) % n;
                float ax = xy[2 * i], ay = xy[2 * i + 1], dx = xy[2 * j] - ax, dy = xy[2 * j + 1] - ay;
                float len2 = dx * dx + dy * dy;
                float t = len2 > 0f ? Math.Max(0f, Math.Min(1f, ((px - ax) * dx + (py - ay) * dy) / len2)) : 0f;
                float qx = ax + t * dx, qy = ay + t * dy, d = Hypot(px - qx, py - qy);
                if (d < best)
                {
                    best = d;
                    x = qx;
                    y = qy;
                }
            }
            return best;
        }

        static float Hypot(float a, float b) { return (float)Math.Sqrt(a * a + b * b); }
    }
}
