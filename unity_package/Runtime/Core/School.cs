// A school of a World: boids-style steering parameters (radii, speed, weights), body-aware steering
// (swk_body_steering) and a shared goal or path; members are swimmers of the same world. Positions are
// runtime plane metres. It keeps its member list: Spawn adds a swimmer that the school owns (Release
// and Dissolve remove owned ones from the world), Add takes in someone else's swimmer; a member removed
// from the world leaves the list by itself. FollowGoal sends only a changed goal (the first always).
using System;
using System.Collections.Generic;
using System.Runtime.CompilerServices;
using Swimkit.Native;

namespace Swimkit
{
    public sealed class School
    {
        readonly World world;
        readonly List<Swimmer> members = new List<Swimmer>();
        readonly HashSet<Swimmer> owned = new HashSet<Swimmer>();
        bool hasGoal, removed;
        float goalX, goalY;
        SwkBodySteering body;
        bool bodySet;

        public ulong Id { get; private set; }
        public World World { get { return world; } }

        internal School(World world, ulong id)
        {
            this.world = world;
            Id = id;
        }

        /// <summary>The runtime's defaults (swk_school_params_default).</summary>
        public static SwkSchoolParams DefaultParams()
        {
            SwimkitLibrary.Initialize();
            return DefaultParamsLoaded();
        }

        /// <summary>The body steering every school and swimmer starts with (swk_body_steering_default).</summary>
        public static SwkBodySteering DefaultBodySteering()
        {
            SwimkitLibrary.Initialize();
            return DefaultBodySteeringLoaded();
        }

        // Compiled after SwimkitLibrary.Initialize (see there).
        [MethodImpl(MethodImplOptions.NoInlining)]
        static SwkSchoolParams DefaultParamsLoaded() { return NativeMethods.swk_school_params_default(); }
        [MethodImpl(MethodImplOptions.NoInlining)]
        static SwkBodySteering DefaultBodySteeringLoaded() { return NativeMethods.swk_body_steering_default(); }

        public SwkSchoolParams Params
        {
            set { SwimkitLibrary.Check(NativeMethods.swk_school_set_params(world.Handle, Id, ref value), "swk_school_set_params"); }
        }

        /// <summary>Separation and obstacle avoidance by the members' bodies (swk_school_set_body_steering);
        /// reads back the value last set here (DefaultBodySteering before).</summary>
        public SwkBodySteering BodySteering
        {
            get { return bodySet ? body : DefaultBodySteering(); }
            set
            {
                SwimkitLibrary.Check(NativeMethods.swk_school_set_body_steering(world.Handle, Id, ref value), "swk_school_set_body_steering");
                body = value;
                bodySet = true;
            }
        }

        /// <summary>The members, in the order they joined (a copy is not made: do not keep it across changes).</summary>
        public IReadOnlyList<Swimmer> Members { get { return members; } }
        public int MemberCount { get { return members.Count; } }

        /// <summary>True once Disband or Dissolve removed the school.</summary>
        public bool IsRemoved { get { return removed; } }

        /// <summary>True while a component may drive it: not removed, and existing (the world its component
        /// sees now) is the live world it belongs to.</summary>
        public bool IsLiveIn(World existing)
        {
            return !removed && existing != null && existing == world && !world.IsDisposed;
        }

        /// <summary>Where member i of count spawns relative to the school's centre, in units of spacing: a
        /// square grid of ceil(sqrt(count)) columns whose bounding box is centred on the centre.</summary>
        public static void GridOffset(int i, int count, float spacing, out float x, out float y)
        {
            if (count < 1 || i < 0 || i >= count) throw new ArgumentOutOfRangeException("i", "member " + i + " of " + count);
            int side = (int)Math.Ceiling(Math.Sqrt(count));
            int rows = (count + side - 1) / side;
            x = (i % side - 0.5f * (side - 1)) * spacing;
            y = (i / side - 0.5f * (rows - 1)) * spacing;
        }

        public void Add(Swimmer swimmer)
        {
            if (swimmer == null) throw new ArgumentNullException("swimmer");
            SwimkitLibrary.Check(NativeMethods.swk_school_add_member(world.Handle, Id, swimmer.Id), "swk_school_add_member");
            if (swimmer.School != null && swimmer.School != this) swimmer.School.Forget(swimmer);
            if (swimmer.School != this) members.Add(swimmer);
            swimmer.School = this;
        }

        /// <summary>Adds a new swimmer to the world at pose and makes it a member that the school owns.</summary>
        public Swimmer Spawn(Controller controller, SwkPose2 pose)
        {
            Swimmer s = world.AddSwimmer(controller, pose);
            try
            {
                Add(s);
            }
            catch
            {
                world.RemoveSwimmer(s);
                throw;
            }
            owned.Add(s);
            return s;
        }

        /// <summary>True for a member Spawn made.</summary>
        public bool Owns(Swimmer swimmer) { return swimmer != null && owned.Contains(swimmer); }

        /// <summary>Takes a member out of the school; it stays in the world as a single swimmer.</summary>
        public void Remove(Swimmer swimmer)
        {
            if (swimmer == null) throw new ArgumentNullException("swimmer");
            SwimkitLibrary.Check(NativeMethods.swk_school_remove_member(world.Handle, Id, swimmer.Id), "swk_school_remove_member");
            Forget(swimmer);
        }

        /// <summary>Teardown-safe end of one member (its body went): a member the school owns is removed from
        /// the world, any other only leaves the school. Nothing when it is no longer a member or the world
        /// is disposed. True when it did something.</summary>
        public bool Release(Swimmer swimmer)
        {
            if (swimmer == null || swimmer.School != this || world.IsDisposed || swimmer.IsRemoved) return false;
            if (Owns(swimmer)) world.RemoveSwimmer(swimmer);
            else Remove(swimmer);
            return true;
        }

        internal void Forget(Swimmer swimmer)
        {
            if (swimmer.School == this) swimmer.School = null;
            members.Remove(swimmer);
            owned.Remove(swimmer);
        }

        public void SetGoal(float x, float y)
        {
            SwimkitLibrary.Check(NativeMethods.swk_school_set_goal(world.Handle, Id, x, y), "swk_school_set_goal");
            hasGoal = true;
            goalX = x;
            goalY = y;
        }

        /// <summary>Sends the goal unless it is the one last sent: for a goal read every frame. The first call
        /// always sends, at any point. True when it sent.</summary>
        public bool FollowGoal(float x, float y)
        {
            if (hasGoal && x == goalX && y == goalY) return false;
            SetGoal(x, y);
            return true;
        }

        public void SetPath(float[] xy, bool loop)
        {
            if (xy == null) throw new ArgumentNullException("xy");
            if (xy.Length % 2 != 0) throw new ArgumentException("xy holds " + xy.Length + " floats, not (x, y) pairs", "xy");
            SwimkitLibrary.Check(NativeMethods.swk_school_set_path(world.Handle, Id, xy, (UIntPtr)(xy.Length / 2), loop ? 1 : 0),
                                 "swk_school_set_path");
            hasGoal = false;
        }

        /// <summary>Removes the school; its members stay in the world as single swimmers.</summary>
        public void Disband()
        {
            SwimkitLibrary.Check(NativeMethods.swk_school_remove(world.Handle, Id), "swk_school_remove");
            removed = true;
            foreach (Swimmer s in members) s.School = null;
            members.Clear();
            owned.Clear();
        }

        /// <summary>Teardown-safe end of the school (its component went): the members it spawned are removed
        /// from the world, the others stay as single swimmers, and the school is removed. Nothing once
        /// removed or once the world is disposed.</summary>
        public void Dissolve()
        {
            if (removed || world.IsDisposed) return;
            var spawned = new List<Swimmer>(owned);
            foreach (Swimmer s in spawned) world.RemoveIfPresent(s);
            Disband();
        }
    }
}
