// Core maths with no native code: the plane -> Unity frame mapping (positions, rotations, inverse),
// bone-axis rotations, bone-chain guessing and path maths.
using System;
using NUnit.Framework;

namespace Swimkit.Tests
{
    [TestFixture]
    public class MappingTests
    {
        // v rotated by the quaternion q (x, y, z, w).
        static float[] Rotate(EngineFrame q, float x, float y, float z)
        {
            float tx = 2f * (q.Qy * z - q.Qz * y), ty = 2f * (q.Qz * x - q.Qx * z), tz = 2f * (q.Qx * y - q.Qy * x);
            return new[] { x + q.Qw * tx + (q.Qy * tz - q.Qz * ty), y + q.Qw * ty + (q.Qz * tx - q.Qx * tz), z + q.Qw * tz + (q.Qx * ty - q.Qy * tx) };
        }

        static void Near(float[] v, float x, float y, float z, string what)
        {
            Assert.AreEqual(x, v[0], 1e-5, what + " x");
            Assert.AreEqual(y, v[1], 1e-5, what + " y");
            Assert.AreEqual(z, v[2], 1e-5, what + " z");
        }

        [Test]
        public void TopViewPutsThePlaneOnXZAndKeepsForward()
        {
            foreach (float a in new[] { 0f, 0.7f, -2.5f, (float)Math.PI / 2 })
            {
                EngineFrame f = PlaneMapping.ToEngine(1.5f, -2f, a, PlaneView.TopDown, 2f);
                Assert.AreEqual(3f, f.Px, 1e-6);
                Assert.AreEqual(0f, f.Py, 1e-6);
                Assert.AreEqual(-4f, f.Pz, 1e-6);
                // The swimmer's forward (+X) lies along the plane direction (cos a, sin a) = engine (cos a, 0, sin a).
                Near(Rotate(f, 1f, 0f, 0f), (float)Math.Cos(a), 0f, (float)Math.Sin(a), "forward at " + a);
                Near(Rotate(f, 0f, 1f, 0f), 0f, 1f, 0f, "up stays up");
            }
        }

        [Test]
        public void SideViewPutsThePlaneOnXY()
        {
            EngineFrame f = PlaneMapping.ToEngine(1f, 2f, 0.5f, PlaneView.Side, 1f);
            Assert.AreEqual(2f, f.Py, 1e-6);
            Assert.AreEqual(0f, f.Pz, 1e-6);
            Near(Rotate(f, 1f, 0f, 0f), (float)Math.Cos(0.5), (float)Math.Sin(0.5), 0f, "forward");
        }

        [Test]
        public void ToPlaneInvertsToEngine()
        {
            foreach (PlaneView v in new[] { PlaneView.TopDown, PlaneView.Side })
            {
                EngineFrame f = PlaneMapping.ToEngine(-3.25f, 7.5f, 1f, v, 0.5f);
                float x, y;
                PlaneMapping.ToPlane(f.Px, f.Py, f.Pz, v, 0.5f, out x, out y);
                Assert.AreEqual(-3.25f, x, 1e-5);
                Assert.AreEqual(7.5f, y, 1e-5);
            }
            Assert.AreEqual(-Math.PI / 2, PlaneMapping.AngleFromEngineDegrees(90f, PlaneView.TopDown), 1e-6);
            Assert.AreEqual(Math.PI / 2, PlaneMapping.AngleFromEngineDegrees(90f, PlaneView.Side), 1e-6);
        }

        [Test]
        public void BoneAxisRotationsTurnTheAxisOntoForward()
        {
            var axes = new[] { new[] { 1f, 0f, 0f }, new[] { -1f, 0f, 0f }, new[] { 0f, 1f, 0f }, new[] { 0f, -1f, 0f }, new[] { 0f, 0f, 1f }, new[] { 0f, 0f, -1f } };
            for (int i = 0; i < axes.Length; i++)
            {
                EngineFrame q = BoneChainGuess.ToForward((BoneAxis)i);
                Assert.AreEqual(1.0, q.Qx * q.Qx + q.Qy * q.Qy + q.Qz * q.Qz + q.Qw * q.Qw, 1e-6, "unit quaternion");
                Near(Rotate(q, axes[i][0], axes[i][1], axes[i][2]), 1f, 0f, 0f, ((BoneAxis)i).ToString());
            }
        }

        [Test]
        public void ChainGuessSpreadsLinksAndFindsTheAxis()
        {
            int[] idx = BoneChainGuess.Indices(5, 9);
            Assert.AreEqual("0,2,4,6,8", string.Join(",", idx));
            Assert.AreEqual("0", string.Join(",", BoneChainGuess.Indices(1, 3)));
            Assert.Throws<ArgumentException>(() => BoneChainGuess.Indices(5, 3));
            // A chain whose bones point along their local +Y toward the tail: the links' forward is -Y.
            var childLocal = new float[3 * 8];
            for (int i = 0; i < 8; i++) childLocal[3 * i + 1] = 0.1f;
            foreach (BoneAxis a in BoneChainGuess.Axes(idx, childLocal)) Assert.AreEqual(BoneAxis.NegativeY, a);
            Assert.AreEqual(BoneAxis.NegativeZ, BoneChainGuess.AxisToward(0.1f, 0.2f, -0.3f));
        }

        [Test]
        public void PathMaths()
        {
            var xy = new float[6];
            PathMath.Interleave(new[] { 0f, 3f, 3f }, new[] { 0f, 0f, 4f }, 3, xy);
            Assert.AreEqual("0,0,3,0,3,4", string.Join(",", xy));
            Assert.AreEqual(7f, PathMath.Length(xy, false), 1e-6);
            Assert.AreEqual(12f, PathMath.Length(xy, true), 1e-5);
            float x, y;
            PathMath.PointAt(xy, false, 5f, out x, out y);
            Assert.AreEqual(3f, x, 1e-6);
            Assert.AreEqual(2f, y, 1e-6);
            PathMath.PointAt(xy, false, 50f, out x, out y);
            Assert.AreEqual(4f, y, 1e-6);
            PathMath.PointAt(xy, true, 12f + 1f, out x, out y);
            Assert.AreEqual(1f, x, 1e-5);
            Assert.AreEqual(0f, y, 1e-5);
            float d = PathMath.Nearest(xy, false, 4f, 1f, out x, out y);
            Assert.AreEqual(1f, d, 1e-6);
            Assert.AreEqual(3f, x, 1e-6);
            Assert.AreEqual(1f, y, 1e-6);
            Assert.Throws<ArgumentException>(() => PathMath.Interleave(new[] { 0f }, new[] { 0f }, 1, new float[1]));
        }
    }
}
