// The logic the Components forward Unity's messages to, in Core, against the real library (one test per
// defect of the package's first-contact review, each failing on the logic the Components held before):
// goal changes sent from the first (a goal at the world origin included), the batched link read right
// after an add or a remove, school members released with their bodies, cleanup that never creates a
// world and survives any teardown order, no controller asset resolving to the shipped default or a
// clear error, spawn headings from the model's forward axis, obstacles re-registered when moved with
// their radius through the world's scale, and the native library's availability asked without throwing.
using System;
using System.Collections.Generic;
using System.IO;
using NUnit.Framework;
using Swimkit.Native;

namespace Swimkit.Tests
{
    [TestFixture]
    public class ComponentLogicTests
    {
        Controller controller;

        [OneTimeSetUp] public void Load() { controller = Controller.LoadFile(TestModels.ModelPath); }
        [OneTimeTearDown] public void Release() { if (controller != null) controller.Dispose(); }

        static void SameLinks(World w, Swimmer s, string what)
        {
            var own = new SwkTransform2[s.Controller.LinkCount];
            Assert.AreEqual(own.Length, s.GetLinks(own));
            int offset = w.LinkOffset(s.Id);   // first: it may read again, into a new buffer
            for (int k = 0; k < own.Length; k++)
            {
                Assert.AreEqual(own[k].x, w.Links[offset + k].x, 0.0, what + ": swimmer " + s.Id + " link " + k + " x");
                Assert.AreEqual(own[k].y, w.Links[offset + k].y, 0.0, what + ": swimmer " + s.Id + " link " + k + " y");
                Assert.AreEqual(own[k].angle, w.Link(s.Id, k).angle, 0.0, what + ": World.Link");
            }
        }

        // Defect 2: the goal tracking started at the origin, so a first goal there was never sent.
        [Test]
        public void AGoalAtTheWorldOriginIsSent()
        {
            using (var w = new World())
            {
                Swimmer s = w.AddSwimmer(controller, new SwkPose2(2f, 0f, (float)Math.PI));
                Assert.IsTrue(s.FollowGoal(0f, 0f, 0.3f, 0.2f), "the first goal is sent, at the origin too");
                Assert.IsFalse(s.FollowGoal(0f, 0f, 0.3f, 0.2f), "an unchanged goal is not sent again");
                w.Step(1f / 30f);
                Assert.AreEqual(2f, s.Status.goal_distance, 0.1, "the runtime steers it to the origin");
                Assert.IsTrue(s.FollowGoal(0f, 0.5f, 0.3f, 0.2f), "a moved goal is sent");
                s.SetDirection(1f, 0f, 0.3f);
                Assert.IsTrue(s.FollowGoal(0f, 0.5f, 0.3f, 0.2f), "after another control the goal is sent again");

                School school = w.CreateSchool();
                school.Spawn(controller, new SwkPose2(1f, 1f, 0f));
                Assert.IsTrue(school.FollowGoal(0f, 0f), "a school's first goal at the origin is sent");
                Assert.IsFalse(school.FollowGoal(0f, 0f));
                school.SetPath(new float[] { 1f, 0f, 2f, 0f }, true);
                Assert.IsTrue(school.FollowGoal(0f, 0f), "after a path the goal is sent again");
            }
        }

        // Defect 4: LinkOffset rebuilt the offsets without reading the links again, so for one frame after
        // an add every swimmer read a new buffer of zeros, and after a remove one read another's pose.
        [Test]
        public void BatchedLinksAreRightTheFrameAfterAnAddAndARemove()
        {
            using (var w = new World())
            {
                var swimmers = new List<Swimmer>();
                for (int i = 0; i < 3; i++)
                {
                    Swimmer s = w.AddSwimmer(controller, new SwkPose2(1f + i, 0.5f * i, 0.4f * i));
                    s.SetDirection(0f, 1f, 0.3f);
                    swimmers.Add(s);
                }
                for (int i = 0; i < 10; i++) w.Step(1f / 30f);
                w.ReadLinks();
                swimmers.Add(w.AddSwimmer(controller, new SwkPose2(-2f, 1f, 1f)));   // after the frame's read
                foreach (Swimmer s in swimmers) SameLinks(w, s, "after an add");
                w.Step(1f / 30f);
                w.ReadLinks();
                w.RemoveSwimmer(swimmers[0]);
                swimmers.RemoveAt(0);
                foreach (Swimmer s in swimmers) SameLinks(w, s, "after a remove");
                Assert.AreEqual(3 * controller.LinkCount, w.LinkTotal);
            }
        }

        // Defect 5: a member whose GameObject was destroyed stayed in the world, steering the school.
        [Test]
        public void AReleasedMemberLeavesTheWorldAndTheSchool()
        {
            using (var w = new World())
            {
                School school = w.CreateSchool();
                var members = new Swimmer[3];
                for (int i = 0; i < 3; i++) members[i] = school.Spawn(controller, new SwkPose2(0.5f * i, 0f, 0f));
                Swimmer guest = w.AddSwimmer(controller, new SwkPose2(0f, 1f, 0f));
                school.Add(guest);
                Assert.AreEqual(4, school.MemberCount);
                Assert.IsTrue(school.Owns(members[1]) && !school.Owns(guest));

                Assert.IsTrue(school.Release(members[1]), "its body went: the swimmer goes too");
                Assert.AreEqual(3, w.SwimmerCount);
                Assert.AreEqual(3, school.MemberCount);
                Assert.IsTrue(members[1].IsRemoved);
                Assert.IsNull(members[1].School);
                Assert.IsFalse(school.Release(members[1]), "twice: nothing");
                Assert.IsTrue(school.Release(guest), "a member the school did not spawn only leaves the school");
                Assert.AreEqual(3, w.SwimmerCount);
                Assert.IsFalse(guest.IsRemoved);

                w.RemoveSwimmer(members[0]);   // removed from the world directly: it leaves the list too
                Assert.AreEqual(1, school.MemberCount);
                for (int i = 0; i < 5; i++) w.Step(1f / 30f);

                school.Dissolve();   // the school's component went: its spawned members go with it
                Assert.IsTrue(school.IsRemoved);
                Assert.IsTrue(members[2].IsRemoved);
                Assert.AreEqual(1, w.SwimmerCount, "only the guest stays");
                school.Dissolve();
            }
        }

        // Defect 6: cleanup asked the world's lazy getter, which made a new world in which the swimmer it
        // removed was unknown.
        [Test]
        public void CleanupNeverCreatesAWorldAndSurvivesAnyTeardownOrder()
        {
            int configured = 0;
            var host = new WorldHost(w => configured++);
            Assert.IsNull(host.Existing, "nothing before the first GetOrCreate");
            Assert.AreEqual(0, configured);
            World world = host.GetOrCreate();
            Assert.IsNotNull(world);
            Assert.AreSame(world, host.GetOrCreate());
            Assert.AreSame(world, host.Existing);
            Assert.AreEqual(1, configured);
            School school = world.CreateSchool();
            Swimmer member = school.Spawn(controller, new SwkPose2(0f, 0f, 0f));
            Swimmer single = world.AddSwimmer(controller, new SwkPose2(1f, 0f, 0f));
            var slot = new ObstacleSlot();
            slot.SyncCircle(world, 3f, 0f, 0.5f);

            host.Dispose();   // the world's component is destroyed first
            Assert.IsTrue(world.IsDisposed);
            Assert.IsNull(host.Existing, "cleanup finds no world");
            Assert.IsNull(host.GetOrCreate(), "and none is made");
            Assert.AreEqual(1, configured);
            Assert.IsFalse(world.RemoveIfPresent(single), "a body's cleanup after the world: nothing, no throw");
            Assert.IsFalse(school.Release(member));
            school.Dissolve();
            Assert.IsFalse(slot.Release(), "an obstacle's cleanup after the world");
            Assert.AreEqual(0UL, slot.Id);
            host.Dispose();
        }

        [Test]
        public void RemovalsBeforeTheWorldGoAreMadeOnce()
        {
            using (var w = new World())
            {
                Swimmer s = w.AddSwimmer(controller, new SwkPose2(0f, 0f, 0f));
                Assert.IsTrue(w.Contains(s));
                Assert.IsTrue(w.RemoveIfPresent(s));
                Assert.IsFalse(w.Contains(s));
                Assert.IsFalse(w.RemoveIfPresent(s));
                using (var other = new World())
                {
                    Swimmer foreign = other.AddSwimmer(controller, new SwkPose2(0f, 0f, 0f));
                    Assert.IsFalse(w.RemoveIfPresent(foreign), "another world's swimmer");
                    Assert.AreEqual(1, other.SwimmerCount);
                }
            }
        }

        static Func<string, byte[]> ResourceFolder(string dir)
        {
            return name =>
            {
                foreach (string ext in new[] { ".bytes", ".txt" })
                {
                    string p = Path.Combine(dir, name + ext);
                    if (File.Exists(p)) return File.ReadAllBytes(p);
                }
                return null;
            };
        }

        // Defect 1 (its null check): a Swim School with no controller asset hit a NullReferenceException.
        [Test]
        public void NoControllerAssetRunsTheShippedDefaultOrSaysWhatToSet()
        {
            using (var shipped = new ShippedControllers(ResourceFolder(TestModels.ResourcesFolder)))
            {
                string name = shipped.DefaultName;
                Assert.IsTrue(name == ShippedControllers.MotionMatching || name == ShippedControllers.DirectDistillation, name);
                var warnings = new List<string>();
                Controller c = shipped.Resolve(null, "School (SwimSchool)", warnings.Add);
                Assert.IsNotNull(c);
                Assert.Greater(c.LinkCount, 0);
                Assert.IsTrue(c.HasDomain, "the shipped domain is loaded with it");
                Assert.AreEqual(1, warnings.Count);
                StringAssert.Contains("School (SwimSchool) has no controller asset", warnings[0]);
                StringAssert.Contains(name, warnings[0]);
                Assert.AreSame(c, shipped.Resolve(null, "School (SwimSchool)", warnings.Add), "loaded once");
                Assert.AreEqual(1, warnings.Count, "said once per component");
                Assert.AreSame(controller, shipped.Resolve(controller, "Fish (SwimmerBody)", warnings.Add));
                Assert.AreEqual(1, warnings.Count);
                Assert.AreSame(c, shipped.Load(name));
                using (var w = new World())
                {
                    School school = w.CreateSchool();
                    school.Spawn(c, new SwkPose2(0f, 0f, 0f));
                    w.Step(1f / 30f);
                }
            }
            using (var none = new ShippedControllers(n => null))
            {
                var e = Assert.Throws<InvalidOperationException>(() => none.Resolve(null, "School (SwimSchool)", null));
                StringAssert.Contains("School (SwimSchool) has no controller asset", e.Message);
                StringAssert.Contains("set its Controller", e.Message);
            }
            using (var noModel = new ShippedControllers(n => n == "default" ? System.Text.Encoding.UTF8.GetBytes("five_link_xx\n") : null))
            {
                var e = Assert.Throws<InvalidOperationException>(() => noModel.Resolve(null, "Fish (SwimmerBody)", null));
                StringAssert.Contains("five_link_xx.onnx.bytes is missing", e.Message);
            }
        }

        // Defect 10: the spawn heading came from the GameObject's +X, while Unity models face +Z.
        [Test]
        public void SpawnHeadingFollowsTheModelsForwardAxis()
        {
            const float h = 0.70710678f;
            float halfPi = (float)(Math.PI / 2);
            Assert.AreEqual(halfPi, PlaneMapping.Heading(0f, 0f, 0f, 1f, BoneAxis.PositiveZ, PlaneView.TopDown), 1e-6,
                            "an unrotated +Z model faces the plane's +y in top view");
            Assert.AreEqual(0f, PlaneMapping.Heading(0f, 0f, 0f, 1f, BoneAxis.PositiveX, PlaneView.TopDown), 1e-6);
            // Unity's Quaternion.Euler(0, 90, 0) turns +Z onto +X: heading 0.
            Assert.AreEqual(0f, PlaneMapping.Heading(0f, h, 0f, h, BoneAxis.PositiveZ, PlaneView.TopDown), 1e-6);
            Assert.AreEqual(-halfPi, PlaneMapping.Heading(0f, h, 0f, h, BoneAxis.PositiveX, PlaneView.TopDown), 1e-6);
            // The mapping's own round trip: a swimmer at plane angle a, mapped into the engine, reads back a.
            foreach (float a in new[] { 0.3f, -2.5f, 3f })
            {
                EngineFrame f = PlaneMapping.ToEngine(0f, 0f, a, PlaneView.TopDown, 1f);
                Assert.AreEqual(a, PlaneMapping.Heading(f.Qx, f.Qy, f.Qz, f.Qw, BoneAxis.PositiveX, PlaneView.TopDown), 1e-5);
                EngineFrame g = PlaneMapping.ToEngine(0f, 0f, a, PlaneView.Side, 1f);
                Assert.AreEqual(a, PlaneMapping.Heading(g.Qx, g.Qy, g.Qz, g.Qw, BoneAxis.PositiveX, PlaneView.Side), 1e-5);
            }
            Assert.AreEqual(-halfPi, PlaneMapping.Heading(0f, 0f, 0f, 1f, BoneAxis.NegativeY, PlaneView.Side), 1e-6);
            using (var w = new World())
            {
                Swimmer s = w.AddSwimmer(controller, new SwkPose2(0f, 0f, PlaneMapping.Heading(0f, 0f, 0f, 1f, BoneAxis.PositiveZ, PlaneView.TopDown)));
                Assert.AreEqual(halfPi, s.Root.heading, 1e-5, "it spawns facing where the model faces");
            }
        }

        // Defect 11: an obstacle was registered once (moving it moved only its gizmo), and its radius
        // ignored the world's scale.
        [Test]
        public void AMovedObstacleIsRegisteredAgain()
        {
            using (var w = new World())
            {
                var slot = new ObstacleSlot();
                Assert.IsTrue(slot.SyncCircle(w, 0f, 0f, 1f));
                ulong first = slot.Id;
                Assert.AreNotEqual(0UL, first);
                Assert.IsFalse(slot.SyncCircle(w, 0f, 0f, 1f), "unchanged: nothing sent");
                Assert.AreEqual(first, slot.Id);
                Assert.IsTrue(slot.SyncCircle(w, 2f, 0f, 1f), "moved: registered again");
                Assert.AreNotEqual(first, slot.Id);
                Assert.AreEqual(1, w.ObstacleCount);
                var e = Assert.Throws<SwimkitException>(() => w.RemoveObstacle(first));
                Assert.AreEqual(SwkStatus.NotFound, e.Status, "the old registration is gone from the runtime");
                Assert.IsTrue(slot.SyncCircle(w, 2f, 0f, 1.5f), "resized");
                var wall = new ObstacleSlot();
                Assert.IsTrue(wall.SyncWall(w, 0f, -2f, 0f, 1f));
                Assert.IsFalse(wall.SyncWall(w, 0f, -2f, 0f, 1f));
                Assert.IsTrue(wall.SyncWall(w, 0f, -2f, 0.6f, 0.8f), "turned");
                Assert.AreEqual(2, w.ObstacleCount);
                using (var other = new World())
                {
                    Assert.IsTrue(slot.SyncCircle(other, 2f, 0f, 1.5f), "another world");
                    Assert.AreEqual(1, w.ObstacleCount);
                    Assert.AreEqual(1, other.ObstacleCount);
                    Assert.IsTrue(slot.Release());
                    Assert.AreEqual(0, other.ObstacleCount);
                }
                Assert.IsTrue(wall.Release());
                Assert.IsFalse(wall.Release());
                Assert.AreEqual(0, w.ObstacleCount);
            }
        }

        [Test]
        public void ACirclesRadiusPassesThroughTheWorldsScale()
        {
            Assert.AreEqual(1f, PlaneMapping.LengthToPlane(1f, 1f, 1f, 1f, PlaneView.TopDown, 1f), 1e-6);
            Assert.AreEqual(0.5f, PlaneMapping.LengthToPlane(1f, 2f, 7f, 2f, PlaneView.TopDown, 1f), 1e-6, "a world scaled 2 in its plane");
            Assert.AreEqual(0.25f, PlaneMapping.LengthToPlane(1f, 2f, 7f, 2f, PlaneView.TopDown, 2f), 1e-6, "and metres to units 2");
            Assert.AreEqual(0.5f, PlaneMapping.LengthToPlane(1f, 2f, 2f, 7f, PlaneView.Side, 1f), 1e-6, "side view: X and Y");
            // Positions pass through the same scale: the plane point of (2, 0, 0) under scale 2 is x = 1, so
            // a circle of world radius 2 there reaches the plane origin.
            float x, y;
            PlaneMapping.ToPlane(2f / 2f, 0f, 0f, PlaneView.TopDown, 1f, out x, out y);
            Assert.AreEqual(x, PlaneMapping.LengthToPlane(2f, 2f, 1f, 2f, PlaneView.TopDown, 1f), 1e-6);
        }

        // Defect 8 (in process; tests/unity/harness' UnsupportedPlatformTests runs a process without the plugin).
        [Test]
        public void AvailabilityIsAskedWithoutThrowing()
        {
            string problem;
            Assert.IsTrue(SwimkitLibrary.TryInitialize(out problem), problem);
            Assert.IsNull(problem);
            Assert.IsTrue(SwimkitLibrary.IsAvailable);
            Assert.IsFalse(SwimkitLibrary.ReportOnce(null, m => Assert.Fail("nothing to report")));
        }

        // A body's end (SwimmerBody.OnDestroy, now Swimmer.Leave): the component used to release only a
        // school member, so a swimmer its body had added and then put in a school (School.Add) left the
        // school but swam on unseen in the world.
        [Test]
        public void ABodysEndTakesItsSwimmerOutOfTheSchoolAndTheWorld()
        {
            using (var w = new World())
            {
                School school = w.CreateSchool();
                Swimmer spawned = school.Spawn(controller, new SwkPose2(0f, 0f, 0f));
                Swimmer own = w.AddSwimmer(controller, new SwkPose2(0f, 1f, 0f));   // a Swimmer Body's own
                school.Add(own);
                Swimmer single = w.AddSwimmer(controller, new SwkPose2(1f, 1f, 0f));
                Assert.AreEqual(3, w.SwimmerCount);

                Assert.IsTrue(own.Leave());
                Assert.IsFalse(w.Contains(own), "not left swimming unseen");
                Assert.IsNull(own.School);
                Assert.AreEqual(1, school.MemberCount);
                Assert.IsTrue(spawned.Leave());
                Assert.IsTrue(single.Leave());
                Assert.AreEqual(0, w.SwimmerCount);
                Assert.AreEqual(0, school.MemberCount);
                Assert.IsFalse(single.Leave(), "twice: nothing");
                w.Step(1f / 30f);
            }
        }

        [Test]
        public void LiveOnlyInTheWorldItWasAddedTo()
        {
            World first = new World();
            Swimmer s = first.AddSwimmer(controller, new SwkPose2(0f, 0f, 0f));
            School school = first.CreateSchool();
            Assert.IsTrue(s.IsLiveIn(first) && school.IsLiveIn(first));
            Assert.IsFalse(s.IsLiveIn(null) || school.IsLiveIn(null), "no world (no plugin, or torn down)");
            using (var second = new World())
                Assert.IsFalse(s.IsLiveIn(second) || school.IsLiveIn(second), "a world made after a reload");
            first.RemoveSwimmer(s);
            Assert.IsFalse(s.IsLiveIn(first));
            first.Dispose();
            Assert.IsFalse(school.IsLiveIn(first), "the world was disposed");
        }

        // The spawn grid (SwimSchool.Start): the component's grid, (i % side - side / 2) * spacing, put the
        // school's centre half a spacing off its transform; School.GridOffset centres the grid's bounds.
        [Test]
        public void TheSpawnGridIsCentredOnTheSchool()
        {
            foreach (int count in new[] { 1, 2, 9, 10, 50 })
            {
                float minX = float.MaxValue, maxX = float.MinValue, minY = float.MaxValue, maxY = float.MinValue;
                var seen = new HashSet<string>();
                for (int i = 0; i < count; i++)
                {
                    float x, y;
                    School.GridOffset(i, count, 0.5f, out x, out y);
                    minX = Math.Min(minX, x); maxX = Math.Max(maxX, x);
                    minY = Math.Min(minY, y); maxY = Math.Max(maxY, y);
                    Assert.IsTrue(seen.Add(x + "," + y), "member " + i + " of " + count + " has a cell of its own");
                }
                Assert.AreEqual(0f, minX + maxX, 1e-5, count + " members: centred in x");
                Assert.AreEqual(0f, minY + maxY, 1e-5, count + " members: centred in y");
            }
            float ax, ay, bx, by;
            School.GridOffset(0, 9, 0.5f, out ax, out ay);
            School.GridOffset(1, 9, 0.5f, out bx, out by);
            Assert.AreEqual(0.5f, bx - ax, 1e-6, "neighbours are spacing apart");
            Assert.AreEqual(-0.5f, ax, 1e-6);
            Assert.Throws<ArgumentOutOfRangeException>(() => { float x, y; School.GridOffset(9, 9, 0.5f, out x, out y); });
        }
    }
}
