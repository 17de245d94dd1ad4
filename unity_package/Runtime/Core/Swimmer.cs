// One swimmer of a World: its controls (direction, goal, path, avoidance) and its read-backs (root,
// links, status, state). Positions are runtime plane metres (PlaneMapping turns them into engine
// space). A swimmer in a school is steered by the school; its own controls wait until it leaves.
// It remembers the goal it was last sent, so FollowGoal (a goal that may move every frame) sends only a
// change, and the first goal always, wherever it lies (the world origin included).
using System;
using Swimkit.Native;

namespace Swimkit
{
    public sealed class Swimmer
    {
        readonly World world;
        public ulong Id { get; private set; }
        public Controller Controller { get; private set; }
        public World World { get { return world; } }
        /// <summary>The school it belongs to (School.Add), or null.</summary>
        public School School { get; internal set; }
        /// <summary>True once it was removed from its world (World.RemoveSwimmer or RemoveIfPresent).</summary>
        public bool IsRemoved { get { return Removed; } }
        internal bool Removed;

        bool hasGoal;
        float goalX, goalY, goalSpeed, goalRadius;
        SwkBodySteering body;
        bool bodySet;

        internal Swimmer(World world, ulong id, Controller controller)
        {
            this.world = world;
            Id = id;
            Controller = controller;
        }

        WorldHandle H { get { return world.Handle; } }

        public void SetDirection(float dirX, float dirY, float speed)
        {
            SwimkitLibrary.Check(NativeMethods.swk_swimmer_set_direction(H, Id, dirX, dirY, speed), "swk_swimmer_set_direction");
            hasGoal = false;
        }

        public void SetGoal(float x, float y, float speed, float arrivalRadius)
        {
            SwimkitLibrary.Check(NativeMethods.swk_swimmer_set_goal(H, Id, x, y, speed, arrivalRadius), "swk_swimmer_set_goal");
            hasGoal = true;
            goalX = x;
            goalY = y;
            goalSpeed = speed;
            goalRadius = arrivalRadius;
        }

        /// <summary>Sends the goal unless it is the one last sent (same point, speed and radius): for a goal
        /// read every frame. The first call always sends, at any point. True when it sent.</summary>
        public bool FollowGoal(float x, float y, float speed, float arrivalRadius)
        {
            if (hasGoal && x == goalX && y == goalY && speed == goalSpeed && arrivalRadius == goalRadius) return false;
            SetGoal(x, y, speed, arrivalRadius);
            return true;
        }

        /// <summary>Its obstacle avoidance by its body or its root point (swk_swimmer_set_body_steering;
        /// every swimmer starts with School.DefaultBodySteering()). A school member keeps its school's setting while it
        /// belongs to one. Reads back the value last set here (the default before).</summary>
        public SwkBodySteering BodySteering
        {
            get { return bodySet ? body : School.DefaultBodySteering(); }
            set
            {
                SwimkitLibrary.Check(NativeMethods.swk_swimmer_set_body_steering(H, Id, ref value), "swk_swimmer_set_body_steering");
                body = value;
                bodySet = true;
            }
        }

        /// <summary>xy: interleaved (x, y) points (PathMath.Interleave builds it).</summary>
        public void SetPath(float[] xy, float speed, bool loop, float arrivalRadius)
        {
            if (xy == null) throw new ArgumentNullException("xy");
            if (xy.Length % 2 != 0) throw new ArgumentException("xy holds " + xy.Length + " floats, not (x, y) pairs", "xy");
            SwimkitLibrary.Check(NativeMethods.swk_swimmer_set_path(H, Id, xy, (UIntPtr)(xy.Length / 2), speed, loop ? 1 : 0, arrivalRadius),
                                 "swk_swimmer_set_path");
            hasGoal = false;
        }

        public void SetAvoidance(float weight, float distance)
        {
            SwimkitLibrary.Check(NativeMethods.swk_swimmer_set_avoidance(H, Id, weight, distance), "swk_swimmer_set_avoidance");
        }

        public SwkSwimmerStatus Status
        {
            get
            {
                SwkSwimmerStatus s;
                SwimkitLibrary.Check(NativeMethods.swk_swimmer_get_status(H, Id, out s), "swk_swimmer_get_status");
                return s;
            }
        }

        public SwkPose2 Root
        {
            get
            {
                SwkPose2 p;
                SwimkitLibrary.Check(NativeMethods.swk_swimmer_get_root(H, Id, out p), "swk_swimmer_get_root");
                return p;
            }
        }

        /// <summary>Writes this swimmer's link transforms into into[0 .. LinkCount - 1]; returns the count.</summary>
        public int GetLinks(SwkTransform2[] into)
        {
            if (into == null) throw new ArgumentNullException("into");
            UIntPtr n;
            SwimkitLibrary.Check(NativeMethods.swk_swimmer_get_links(H, Id, into, (UIntPtr)into.Length, out n), "swk_swimmer_get_links");
            return (int)n;
        }

        /// <summary>The last tick's state (Controller.StateDim floats).</summary>
        public int GetState(float[] into)
        {
            if (into == null) throw new ArgumentNullException("into");
            UIntPtr n;
            SwimkitLibrary.Check(NativeMethods.swk_swimmer_get_state(H, Id, into, (UIntPtr)into.Length, out n), "swk_swimmer_get_state");
            return (int)n;
        }

        /// <summary>True while a component may drive it: not removed, and existing (the world its component
        /// sees now, SwimWorld.Existing) is the live world it was added to.</summary>
        public bool IsLiveIn(World existing)
        {
            return !Removed && existing != null && existing == world && !world.IsDisposed;
        }

        /// <summary>Teardown-safe end of the body that drives it (its GameObject went): it leaves its school
        /// (School.Release) and the world, so no swimmer is left steering a school or swimming unseen,
        /// whoever added it. Nothing once it or the world is gone. True when it did something.</summary>
        public bool Leave()
        {
            bool did = School != null && School.Release(this);
            return world.RemoveIfPresent(this) || did;
        }
    }
}
