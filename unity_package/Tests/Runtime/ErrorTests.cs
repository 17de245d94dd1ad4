// Bad input from C# reaches the runtime's checks and comes back as SwimkitException with the runtime's
// status and message: wrong sizes, NaN, out-of-range values, unknown and removed ids, short buffers,
// and use of a disposed world.
using System;
using NUnit.Framework;
using Swimkit.Native;

namespace Swimkit.Tests
{
    [TestFixture]
    public class ErrorTests
    {
        Controller controller;
        World world;
        Swimmer swimmer;

        [OneTimeSetUp]
        public void Load()
        {
            controller = Controller.LoadFile(TestModels.ModelPath);
            world = new World();
            swimmer = world.AddSwimmer(controller, new SwkPose2(0f, 0f, 0f));
        }

        [OneTimeTearDown]
        public void Release()
        {
            if (world != null) world.Dispose();
            if (controller != null) controller.Dispose();
        }

        static SwimkitException Refused(SwkStatus status, TestDelegate call, string inMessage)
        {
            var e = Assert.Throws<SwimkitException>(call);
            Assert.AreEqual(status, e.Status, e.Message);
            StringAssert.Contains(inMessage, e.RuntimeMessage);
            return e;
        }

        [Test] public void NaNDt() { Refused(SwkStatus.InvalidArgument, () => world.Step(float.NaN), "dt"); }
        [Test] public void DtOutOfRange() { Refused(SwkStatus.InvalidArgument, () => world.Step(0f), "dt must be in (0, SWK_MAX_STEP_DT = 1] s"); }
        [Test] public void NaNGoal() { Refused(SwkStatus.InvalidArgument, () => swimmer.SetGoal(float.NaN, 0f, 0.5f, 0.2f), ""); }
        [Test] public void InfiniteDirection() { Refused(SwkStatus.InvalidArgument, () => swimmer.SetDirection(float.PositiveInfinity, 0f, 0.5f), ""); }
        [Test] public void NegativeArrivalRadius() { Refused(SwkStatus.InvalidArgument, () => swimmer.SetGoal(1f, 0f, 0.5f, -1f), ""); }

        [Test]
        public void WrongInitialStateSize()
        {
            var e = Refused(SwkStatus.InvalidArgument, () => world.AddSwimmer(controller, new SwkPose2(0f, 0f, 0f), new float[controller.StateDim + 1]),
                            "initial_state has " + (controller.StateDim + 1) + " floats");
            StringAssert.Contains("swk_world_add_swimmer", e.Message);
        }

        [Test]
        public void NaNInitialState()
        {
            var s = new float[controller.StateDim];
            s[1] = float.NaN;
            Refused(SwkStatus.InvalidArgument, () => world.AddSwimmer(controller, new SwkPose2(0f, 0f, 0f), s), "initial_state");
        }

        [Test]
        public void PoseBeyondLimit()
        {
            Refused(SwkStatus.InvalidArgument, () => world.AddSwimmer(controller, new SwkPose2(2e6f, 0f, 0f)), "SWK_POSITION_LIMIT");
        }

        [Test]
        public void RemovedSwimmerIsNotFound()
        {
            Swimmer gone = world.AddSwimmer(controller, new SwkPose2(1f, 1f, 0f));
            world.RemoveSwimmer(gone);
            Refused(SwkStatus.NotFound, () => gone.SetDirection(1f, 0f, 0.5f), "");
            Refused(SwkStatus.NotFound, () => world.RemoveSwimmer(gone), "");
        }

        [Test]
        public void AnotherWorldsIdIsNotFound()
        {
            using (var other = new World())
            {
                Swimmer foreign = other.AddSwimmer(controller, new SwkPose2(0f, 0f, 0f));
                Refused(SwkStatus.NotFound, () => world.RemoveSwimmer(foreign), "");
                Refused(SwkStatus.NotFound, () => world.RemoveObstacle(foreign.Id), "");
            }
        }

        [Test]
        public void ShortBufferGivesTheSizeInTheMessage()
        {
            var e = Refused(SwkStatus.InvalidArgument, () => swimmer.GetLinks(new SwkTransform2[1]), "buffer holds 1");
            StringAssert.Contains("needs " + controller.LinkCount, e.RuntimeMessage);
        }

        [Test]
        public void OddPathIsRefusedBeforeTheCall()
        {
            Assert.Throws<ArgumentException>(() => swimmer.SetPath(new float[] { 1f, 2f, 3f }, 0.5f, false, 0.2f));
            Refused(SwkStatus.InvalidArgument, () => swimmer.SetPath(new float[] { 1f, float.NaN }, 0.5f, false, 0.2f), "");
        }

        [Test]
        public void BadSchoolParams()
        {
            SwkSchoolParams p = School.DefaultParams();
            p.neighbor_radius = -1f;
            Refused(SwkStatus.InvalidArgument, () => world.CreateSchool(p), "");
        }

        [Test]
        public void DisposedWorldThrowsObjectDisposed()
        {
            var w = new World();
            w.Dispose();
            Assert.Throws<ObjectDisposedException>(() => w.Step(0.01f));
        }
    }
}
