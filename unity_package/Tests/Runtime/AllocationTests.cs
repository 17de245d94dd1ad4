// The per-frame path (Step + ReadLinks + one swimmer's offset) allocates no managed memory once the
// world's buffers have grown: counted with GC.GetAllocatedBytesForCurrentThread over many frames.
using System;
using NUnit.Framework;
using Swimkit.Native;

namespace Swimkit.Tests
{
    [TestFixture]
    public class AllocationTests
    {
        [Test]
        public void SteppingASchoolAllocatesNothing()
        {
            using (Controller c = Controller.LoadFile(TestModels.ModelPath))
            using (var w = new World())
            {
                School school = w.CreateSchool();
                Swimmer first = null;
                for (int i = 0; i < 100; i++)
                {
                    Swimmer s = w.AddSwimmer(c, new SwkPose2((i % 10) * 0.45f, (i / 10) * 0.45f, 0f));
                    school.Add(s);
                    if (first == null) first = s;
                }
                school.SetPath(new float[] { 10f, 2f, -5f, 2f }, true);
                w.AddCircle(6f, 2f, 1f);
                for (int i = 0; i < 20; i++)
                {
                    w.Step(1f / 60f);
                    w.ReadLinks();
                }
                long before = GC.GetAllocatedBytesForCurrentThread();
                int collections = GC.CollectionCount(0);
                float sum = 0f;
                for (int i = 0; i < 300; i++)
                {
                    w.Step(i % 3 == 0 ? 1f / 30f : 1f / 144f);
                    w.ReadLinks();
                    sum += w.Links[w.LinkOffset(first.Id)].x + w.EventCount;
                }
                long allocated = GC.GetAllocatedBytesForCurrentThread() - before;
                Assert.AreEqual(0L, allocated, "managed bytes allocated over 300 frames");
                Assert.AreEqual(collections, GC.CollectionCount(0), "no gen-0 collection");
                Assert.IsFalse(float.IsNaN(sum));
            }
        }
    }
}
