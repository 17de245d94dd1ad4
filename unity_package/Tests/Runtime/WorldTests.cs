// Worlds, swimmers and schools against the real library: steering reaches goals, the batched link read
// matches each swimmer's own read, offsets follow removals, schools follow paths around obstacles, and
// every read-back is finite; once with each controller kind the package ships.
using System;
using NUnit.Framework;
using Swimkit.Native;

namespace Swimkit.Tests
{
    [TestFixture]
    public sealed class DirectDistillationWorldTests : WorldTests
    {
        protected override string ModelPath { get { return TestModels.ModelPath; } }
    }

    [TestFixture]
    public sealed class MotionMatchingWorldTests : WorldTests
    {
        protected override string ModelPath { get { return TestModels.MotionMatchingPath; } }
    }

    public abstract class WorldTests
    {
        Controller controller;

        protected abstract string ModelPath { get; }

        [OneTimeSetUp] public void Load() { controller = Controller.LoadFile(ModelPath); }
        [OneTimeTearDown] public void Release() { if (controller != null) controller.Dispose(); }

        static float Distance(SwkPose2 p, float x, float y) { return (float)Math.Sqrt((p.x - x) * (p.x - x) + (p.y - y) * (p.y - y)); }

        [Test]
        public void SwimmerSwimsTowardItsGoal()
        {
            using (var w = new World())
            {
                Swimmer s = w.AddSwimmer(controller, new SwkPose2(0f, 0f, 0f));
                s.SetGoal(2f, 1.5f, 0.5f, 0.25f);
                float before = Distance(s.Root, 2f, 1.5f);
                for (int i = 0; i < 240; i++) w.Step(1f / 60f);
                float after = Distance(s.Root, 2f, 1.5f);
                Assert.Less(after, before - 0.3f, "moved toward the goal (" + before + " -> " + after + ")");
                SwkSwimmerStatus st = s.Status;
                Assert.Greater(st.interpolation, 0f);
                Assert.LessOrEqual(st.interpolation, 1f);
                Assert.AreEqual(240UL, w.Stats.steps);
            }
        }

        [Test]
        public void BatchedLinksMatchEachSwimmersLinks()
        {
            using (var w = new World())
            {
                var swimmers = new Swimmer[5];
                for (int i = 0; i < swimmers.Length; i++)
                {
                    swimmers[i] = w.AddSwimmer(controller, new SwkPose2(i * 0.6f, 0f, 0.3f * i));
                    swimmers[i].SetDirection(0f, 1f, 0.5f);
                }
                w.RemoveSwimmer(swimmers[1]);
                for (int i = 0; i < 30; i++) w.Step(1f / 30f);
                w.ReadLinks();
                Assert.AreEqual(4 * controller.LinkCount, w.LinkTotal);
                var own = new SwkTransform2[controller.LinkCount];
                foreach (int i in new[] { 0, 2, 3, 4 })
                {
                    Assert.AreEqual(controller.LinkCount, swimmers[i].GetLinks(own));
                    int offset = w.LinkOffset(swimmers[i].Id);
                    for (int k = 0; k < own.Length; k++)
                    {
                        Assert.AreEqual(own[k].x, w.Links[offset + k].x);
                        Assert.AreEqual(own[k].angle, w.Links[offset + k].angle);
                    }
                    SwkPose2 root = swimmers[i].Root;
                    Assert.AreEqual(root.x, w.Links[offset].x, 1e-5, "link 0 is the root");
                }
                Assert.Throws<ArgumentException>(() => w.LinkOffset(swimmers[1].Id));
            }
        }

        [Test]
        public void SchoolFollowsItsPathAroundObstacles()
        {
            using (var w = new World())
            {
                School school = w.CreateSchool();
                for (int i = 0; i < 40; i++) school.Add(w.AddSwimmer(controller, new SwkPose2((i % 8) * 0.45f, (i / 8) * 0.45f, 0f)));
                w.AddCircle(6f, 1f, 1f);
                w.AddWall(0f, -2f, 0f, 1f);
                school.SetPath(new float[] { 12f, 1f, -6f, 1f }, true);
                for (int i = 0; i < 300; i++) w.Step(1f / 30f);
                w.ReadLinks();
                Assert.AreEqual(40 * controller.LinkCount, w.LinkTotal);
                float meanX = 0f;
                for (int i = 0; i < w.LinkTotal; i++)
                {
                    SwkTransform2 t = w.Links[i];
                    Assert.IsFalse(float.IsNaN(t.x) || float.IsInfinity(t.x) || float.IsNaN(t.angle), "finite link " + i);
                    Assert.LessOrEqual(Math.Abs(t.angle), (float)Math.PI + 1e-6f);
                }
                for (int i = 0; i < w.LinkTotal; i += controller.LinkCount) meanX += w.Links[i].x / 40f;
                Assert.Greater(meanX, 1.6f + 0.5f, "the school's centroid moved along the path toward +x");
                Assert.AreEqual(0UL, w.Stats.nonfinite_resets);
            }
        }

        [Test]
        public void ArrivalRaisesAnEvent()
        {
            using (var w = new World())
            {
                Swimmer s = w.AddSwimmer(controller, new SwkPose2(0f, 0f, 0f));
                s.SetGoal(0.6f, 0f, 0.5f, 0.3f);
                bool arrived = false;
                for (int i = 0; i < 600 && !arrived; i++)
                {
                    w.Step(1f / 60f);
                    for (int e = 0; e < w.EventCount; e++)
                        arrived |= w.Events[e].swimmer == s.Id && w.Events[e].type == SwkEventType.Arrived;
                }
                Assert.IsTrue(arrived, "an Arrived event within 10 s");
                Assert.IsTrue((s.Status.flags & SwkSwimmerFlags.Arrived) != 0);
            }
        }

        // A designer path with a curve and a turn back, at the controller's own pace: the swimmer keeps
        // near it and raises PathFinished at its end (both shipped kinds must; the lead one is steered
        // by its desired trajectory along the remaining waypoints).
        [Test]
        public void SwimmerFinishesACurvedPath()
        {
            using (var w = new World())
            {
                Swimmer s = w.AddSwimmer(controller, new SwkPose2(0f, 0f, 0f));
                var path = new float[] { 0.8f, 0.3f, 1.6f, 0.6f, 2.2f, 1.2f, 1.6f, 1.8f, 0.8f, 1.8f };
                float speed = controller.Info.nominal_speed > 0f ? controller.Info.nominal_speed : 0.3f;
                s.SetPath(path, speed, false, 0.3f);
                bool finished = false;
                float worst = 0f;
                int steps = 0;
                for (; steps < 60 * 60 && !finished; steps++)
                {
                    w.Step(1f / 60f);
                    for (int e = 0; e < w.EventCount; e++)
                        finished |= w.Events[e].swimmer == s.Id && w.Events[e].type == SwkEventType.PathFinished;
                    SwkPose2 p = s.Root;
                    float nx, ny;
                    float near = PathMath.Nearest(path, false, p.x, p.y, out nx, out ny);
                    if (steps > 120) worst = Math.Max(worst, near);  // the first 2 s: from the start onto the path
                }
                Assert.IsTrue(finished, "PathFinished within 60 s (" + steps + " steps)");
                Assert.Less(worst, 0.6f, "stayed within 0.6 m of the path");
                Assert.AreEqual(0UL, w.Stats.nonfinite_resets);
            }
        }

        [Test]
        public void InitialStateIsTaken()
        {
            using (var w = new World())
            {
                var state = new float[controller.StateDim];
                state[0] = 0.25f;
                Swimmer s = w.AddSwimmer(controller, new SwkPose2(0f, 0f, 0f), state);
                var back = new float[controller.StateDim];
                Assert.AreEqual(controller.StateDim, s.GetState(back));
                Assert.AreEqual(0.25f, back[0], 1e-6);
            }
        }
    }
}
