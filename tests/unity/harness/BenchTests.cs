// A miniature of make bench-unity inside the test run: a P/Invoke call with a SafeHandle argument
// costs under 1 microsecond, and the batched school step allocates no managed memory per step.
using System;
using NUnit.Framework;

namespace Swimkit.Harness
{
    [TestFixture]
    public class BenchTests
    {
        [Test]
        public void SafeHandleCallCostsUnderOneMicrosecond()
        {
            double bare, handle;
            Bench.CallCost(200000, out bare, out handle);   // warm-up and JIT
            Bench.CallCost(1000000, out bare, out handle);
            Console.WriteLine("     noop " + bare.ToString("0.0") + " ns, SafeHandle call " + handle.ToString("0.0") + " ns");
            Assert.Less(handle, 1000.0, "ns per SafeHandle call");
        }

        [Test]
        public void BatchedSchoolStepAllocatesNothing()
        {
            using (Controller c = Controller.LoadFile(Swimkit.Tests.TestModels.ModelPath))
            {
                long bytes;
                double rate = Bench.SchoolSteps(c, 200, 30, out bytes);
                Console.WriteLine("     200 swimmers: " + rate.ToString("0.0") + " steps/s with the batched read");
                Assert.AreEqual(0L, bytes, "managed bytes allocated over 30 steps");
            }
        }
    }
}
