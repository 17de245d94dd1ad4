// A school of a World: boids-style steering parameters (radii, speed, weights), body-aware steering
// (swk_body_steering) and a shared goal or path; members are swimmers of the same world. Positions are runtime plane metres.
using System;
using System.Runtime.CompilerServices;
using Swimkit.Native;

namespace Swimkit
{
    public sealed class School
    {
        readonly World world;
        SwkBodySteering body;
        bool bodySet;
        public ulong Id { get; private set; }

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

        public void Add(Swimmer swimmer)
        {
            SwimkitLibrary.Check(NativeMethods.swk_school_add_member(world.Handle, Id, swimmer.Id), "swk_school_add_member");
        }

        public void Remove(Swimmer swimmer)
        {
            SwimkitLibrary.Check(NativeMethods.swk_school_remove_member(world.Handle, Id, swimmer.Id), "swk_school_remove_member");
        }

        public void SetGoal(float x, float y)
        {
            SwimkitLibrary.Check(NativeMethods.swk_school_set_goal(world.Handle, Id, x, y), "swk_school_set_goal");
        }

        public void SetPath(float[] xy, bool loop)
        {
            if (xy == null) throw new ArgumentNullException("xy");
            if (xy.Length % 2 != 0) throw new ArgumentException("xy holds " + xy.Length + " floats, not (x, y) pairs", "xy");
            SwimkitLibrary.Check(NativeMethods.swk_school_set_path(world.Handle, Id, xy, (UIntPtr)(xy.Length / 2), loop ? 1 : 0),
                                 "swk_school_set_path");
        }

        /// <summary>Removes the school; its members stay in the world as single swimmers.</summary>
        public void Disband()
        {
            SwimkitLibrary.Check(NativeMethods.swk_school_remove(world.Handle, Id), "swk_school_remove");
        }
    }
}
