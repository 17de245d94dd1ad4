// Body-aware steering (swk_body_steering) through Core against the real library: the runtime's defaults,
// a school's and a single swimmer's setting taken and read back, out-of-range values refused with the
// runtime's message (the previous setting kept), and contact resolution counted by World.ContactStats
// while on and not at all once turned off.
using System;
using NUnit.Framework;
using Swimkit.Native;

namespace Swimkit.Tests
{
    [TestFixture]
    public class BodySteeringTests
    {
        Controller controller;

        [OneTimeSetUp] public void Load() { controller = Controller.LoadFile(TestModels.ModelPath); }
        [OneTimeTearDown] public void Release() { if (controller != null) controller.Dispose(); }

        static SwimkitException Refused(TestDelegate call)
        {
            var e = Assert.Throws<SwimkitException>(call);
            Assert.AreEqual(SwkStatus.InvalidArgument, e.Status, e.Message);
            return e;
        }

        [Test]
        public void DefaultsAreTheHeaders()
        {
            SwkBodySteering d = School.DefaultBodySteering();
            Assert.AreEqual(1, d.enabled);
            Assert.AreEqual(0.15f, d.clearance, 1e-6);
            Assert.AreEqual(1.5f, d.lookahead, 1e-6);
            Assert.AreEqual(1.2f, d.turn_limit, 1e-6);
            Assert.AreEqual(1, d.resolve);
        }

        [Test]
        public void PathFollowingDefaultsAreTheHeaders()
        {
            SwkPathFollowing f = NativeMethods.swk_path_following_default();
            Assert.AreEqual(1, f.enabled);
            Assert.AreEqual(4.0f, f.lookahead, 1e-6);
            Assert.AreEqual(0.0f, f.lane, 1e-6);
            Assert.AreEqual(1.3f, f.catch_up, 1e-6);
            Assert.LessOrEqual(f.catch_up, SwkConstants.MaxCatchUp);
        }

        [Test]
        public void SchoolAndSwimmerTakeItAndReadItBack()
        {
            using (var w = new World())
            {
                School school = w.CreateSchool();
                Swimmer s = w.AddSwimmer(controller, new SwkPose2(0f, 0f, 0f));
                Assert.AreEqual(School.DefaultBodySteering().lookahead, school.BodySteering.lookahead, 0.0, "the default before any set");
                SwkBodySteering b = School.DefaultBodySteering();
                b.lookahead = SwkConstants.MaxLookahead;
                b.turn_limit = (float)Math.PI;
                b.clearance = 0f;
                b.resolve = 0;
                school.BodySteering = b;
                Assert.AreEqual(SwkConstants.MaxLookahead, school.BodySteering.lookahead, 0.0);
                Assert.AreEqual(0, school.BodySteering.resolve);
                b.enabled = 0;
                s.BodySteering = b;
                Assert.AreEqual(0, s.BodySteering.enabled);
                for (int i = 0; i < 10; i++) w.Step(1f / 30f);
                Assert.AreEqual(0UL, w.Stats.nonfinite_resets);
            }
        }

        [Test]
        public void OutOfRangeValuesAreRefusedAndTheLastSettingKept()
        {
            using (var w = new World())
            {
                School school = w.CreateSchool();
                Swimmer s = w.AddSwimmer(controller, new SwkPose2(0f, 0f, 0f));
                SwkBodySteering b = School.DefaultBodySteering();
                b.lookahead = SwkConstants.MaxLookahead * 1.5f;
                StringAssert.Contains("lookahead", Refused(() => school.BodySteering = b).RuntimeMessage);
                b = School.DefaultBodySteering();
                b.turn_limit = float.NaN;
                Refused(() => s.BodySteering = b);
                b = School.DefaultBodySteering();
                b.clearance = SwkConstants.MaxAvoidDistance * 2f;
                Refused(() => school.BodySteering = b);
                b = School.DefaultBodySteering();
                b.turn_limit = -0.5f;
                Refused(() => s.BodySteering = b);
                Assert.AreEqual(School.DefaultBodySteering().lookahead, school.BodySteering.lookahead, 0.0, "a refused value is not kept");
                Assert.AreEqual(School.DefaultBodySteering().turn_limit, s.BodySteering.turn_limit, 0.0);
                w.RemoveSwimmer(s);
                var e = Assert.Throws<SwimkitException>(() => s.BodySteering = School.DefaultBodySteering());
                Assert.AreEqual(SwkStatus.NotFound, e.Status);
            }
        }

        // Twelve members spawned 5 cm apart overlap: with resolution on (the default) the runtime moves them
        // apart and counts it; with it off it looks at nothing.
        static SwkContactStats PackedSchool(Controller c, bool resolve)
        {
            using (var w = new World())
            {
                School school = w.CreateSchool();
                if (!resolve)
                {
                    SwkBodySteering b = School.DefaultBodySteering();
                    b.resolve = 0;
                    school.BodySteering = b;
                }
                for (int i = 0; i < 12; i++) school.Add(w.AddSwimmer(c, new SwkPose2((i % 4) * 0.05f, (i / 4) * 0.05f, 0f)));
                school.SetGoal(3f, 0f);
                for (int i = 0; i < 30; i++) w.Step(1f / 30f);
                Assert.AreEqual(0UL, w.Stats.nonfinite_resets);
                return w.ContactStats;
            }
        }

        [Test]
        public void ContactResolutionIsCountedAndCanBeTurnedOff()
        {
            SwkContactStats on = PackedSchool(controller, true);
            Assert.Greater(on.swimmer_ticks, 0UL, "resolution looked at the members");
            Assert.Greater(on.member_pairs, 0UL, "overlapping members were moved apart");
            Assert.Greater(on.total_move_m, 0.0);
            Assert.LessOrEqual(on.max_move_m, on.total_move_m);
            SwkContactStats off = PackedSchool(controller, false);
            Assert.AreEqual(0UL, off.member_pairs, "resolve = 0: none moved");
            Assert.AreEqual(0.0, off.total_move_m, 0.0);
        }
    }
}
