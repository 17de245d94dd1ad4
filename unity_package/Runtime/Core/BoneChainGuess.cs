// Guesses how a rigged model's chain of bones maps onto a controller's links, from plain data: the
// local position of each chain bone's child (in the bone's own frame). Each link gets the chain bone
// at the evenly spaced index along the chain, and the bone axis that points to its child (the last
// bone keeps its parent's axis). The editor's "Guess from chain" button feeds it a walked bone chain.
using System;

namespace Swimkit
{
    /// <summary>A bone's local axis that a link's +x (its forward) is laid along.</summary>
    public enum BoneAxis
    {
        PositiveX = 0, NegativeX = 1, PositiveY = 2, NegativeY = 3, PositiveZ = 4, NegativeZ = 5,
    }

    public static class BoneChainGuess
    {
        /// <summary>For linkCount links, the chain index of each link's bone.</summary>
        public static int[] Indices(int linkCount, int chainLength)
        {
            if (linkCount < 1) throw new ArgumentOutOfRangeException("linkCount", "a controller has at least one link");
            if (chainLength < linkCount)
                throw new ArgumentException("the bone chain has " + chainLength + " bones, the controller has " + linkCount +
                                            " links: pick a root bone with a longer chain", "chainLength");
            var idx = new int[linkCount];
            for (int k = 0; k < linkCount; k++)
                idx[k] = linkCount == 1 ? 0 : (int)Math.Round(k * (chainLength - 1) / (double)(linkCount - 1));
            return idx;
        }

        /// <summary>The axis of the largest component of a child's local position (x, y, z).</summary>
        public static BoneAxis AxisToward(float x, float y, float z)
        {
            float ax = Math.Abs(x), ay = Math.Abs(y), az = Math.Abs(z);
            if (ax >= ay && ax >= az) return x >= 0 ? BoneAxis.PositiveX : BoneAxis.NegativeX;
            if (ay >= az) return y >= 0 ? BoneAxis.PositiveY : BoneAxis.NegativeY;
            return z >= 0 ? BoneAxis.PositiveZ : BoneAxis.NegativeZ;
        }

        /// <summary>Per link, the axis its bone points to the next chain bone along. childLocal holds,
        /// for chain bones 0 .. chainLength - 2, the next bone's local position as (x, y, z) triples.
        /// A fish's chain runs head to tail while its links' +x point forward (toward the head), so
        /// the axis pointing tailward is flipped.</summary>
        public static BoneAxis[] Axes(int[] indices, float[] childLocal)
        {
            if (indices == null || childLocal == null) throw new ArgumentNullException(indices == null ? "indices" : "childLocal");
            int segments = childLocal.Length / 3;
            if (segments < 1) throw new ArgumentException("the chain needs at least two bones to guess an axis", "childLocal");
            var axes = new BoneAxis[indices.Length];
            for (int k = 0; k < indices.Length; k++)
            {
                int i = Math.Min(indices[k], segments - 1);
                axes[k] = Opposite(AxisToward(childLocal[3 * i], childLocal[3 * i + 1], childLocal[3 * i + 2]));
            }
            return axes;
        }

        public static BoneAxis Opposite(BoneAxis a) { return (BoneAxis)((int)a ^ 1); }

        /// <summary>The rotation (x, y, z, w) that turns a bone's axis onto the engine's +X: a bone's
        /// rotation is then linkRotation * ToForward(axis) * offset.</summary>
        public static EngineFrame ToForward(BoneAxis axis)
        {
            const float h = 0.70710678f;
            var f = new EngineFrame();
            switch (axis)
            {
                case BoneAxis.PositiveX: f.Qw = 1f; break;
                case BoneAxis.NegativeX: f.Qy = 1f; break;                 // 180 deg about Y
                case BoneAxis.PositiveY: f.Qz = -h; f.Qw = h; break;       // -90 deg about Z
                case BoneAxis.NegativeY: f.Qz = h; f.Qw = h; break;        // +90 deg about Z
                case BoneAxis.PositiveZ: f.Qy = h; f.Qw = h; break;        // +90 deg about Y
                case BoneAxis.NegativeZ: f.Qy = -h; f.Qw = h; break;       // -90 deg about Y
                default: throw new ArgumentOutOfRangeException("axis");
            }
            return f;
        }
    }
}
