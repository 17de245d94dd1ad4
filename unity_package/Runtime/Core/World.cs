// A runtime world: swimmers, schools and obstacles stepped at each controller's fixed control rate,
// with read-backs interpolated between ticks. Takes controllers and game-time dt; hands on, after each
// Step, the step's events and (ReadLinks) every swimmer's link transforms in one batched buffer with
// each swimmer's offset into it. Step and ReadLinks allocate nothing once their buffers have grown to
// the world's size; buffers grow only when swimmers are added.
// It keeps the registry of what it holds (its swimmers, with their school, and its obstacles), so that
// teardown in any order is safe: RemoveIfPresent / RemoveObstacleIfPresent do nothing for what is
// already gone or once the world is disposed. LinkOffset and the Links buffer always describe the same
// read: after an add or a remove the next LinkOffset reads the links again in the new layout.
using System;
using System.Collections.Generic;
using System.Runtime.CompilerServices;
using Swimkit.Native;

namespace Swimkit
{
    public sealed class World : IDisposable
    {
        readonly WorldHandle handle;
        readonly Dictionary<ulong, Swimmer> swimmers = new Dictionary<ulong, Swimmer>();
        readonly HashSet<ulong> obstacles = new HashSet<ulong>();
        readonly Dictionary<ulong, int> linkOffsetOf = new Dictionary<ulong, int>();
        readonly List<Controller> controllers = new List<Controller>();
        ulong[] ids = new ulong[0];
        SwkTransform2[] links = new SwkTransform2[0];
        // Events one swimmer can raise in one control tick: one of arrived / path finished / path looped,
        // arrived together with path finished, one projected, one reset. The buffer is sized for one tick
        // of every swimmer when swimmers are added, so a game's steady frames read events without
        // allocating; a frame long enough for several ticks may still grow it once.
        const int EventsPerSwimmerTick = 4;
        SwkEvent[] events = new SwkEvent[16];
        int linkTotal, eventCount;
        bool indexStale;

        public WorldHandle Handle { get { return handle; } }

        public World()
        {
            SwimkitLibrary.Initialize();
            handle = Create();
        }

        // Compiled after SwimkitLibrary.Initialize (see there).
        [MethodImpl(MethodImplOptions.NoInlining)]
        static WorldHandle Create()
        {
            WorldHandle h;
            SwimkitLibrary.Check(NativeMethods.swk_world_create(out h), "swk_world_create");
            return h;
        }

        public void Dispose() { handle.Dispose(); }

        /// <summary>True once Dispose has run: every call but the *IfPresent removals then throws
        /// ObjectDisposedException.</summary>
        public bool IsDisposed { get { return handle.IsClosed; } }

        /// <summary>True while swimmer was added to this world and not removed.</summary>
        public bool Contains(Swimmer swimmer)
        {
            Swimmer s;
            return swimmer != null && swimmers.TryGetValue(swimmer.Id, out s) && ReferenceEquals(s, swimmer);
        }

        /// <summary>True while obstacle (an AddCircle / AddWall id of this world) is registered.</summary>
        public bool ContainsObstacle(ulong obstacle) { return obstacles.Contains(obstacle); }

        /// <summary>Obstacles registered now.</summary>
        public int ObstacleCount { get { return obstacles.Count; } }

        /// <summary>Read-backs between the last two ticks (default true) or at the last tick.</summary>
        public bool Interpolation
        {
            set { SwimkitLibrary.Check(NativeMethods.swk_world_set_interpolation(handle, value ? 1 : 0), "swk_world_set_interpolation"); }
        }

        /// <summary>Feasible-domain projection of each predicted state (default true).</summary>
        public bool Projection
        {
            set { SwimkitLibrary.Check(NativeMethods.swk_world_set_projection(handle, value ? 1 : 0), "swk_world_set_projection"); }
        }

        public int SwimmerCount
        {
            get
            {
                UIntPtr n;
                SwimkitLibrary.Check(NativeMethods.swk_world_swimmer_count(handle, out n), "swk_world_swimmer_count");
                return (int)n;
            }
        }

        public SwkWorldStats Stats
        {
            get
            {
                SwkWorldStats s;
                SwimkitLibrary.Check(NativeMethods.swk_world_get_stats(handle, out s), "swk_world_get_stats");
                return s;
            }
        }

        /// <summary>Contact resolution since the world began (swk_body_steering.resolve).</summary>
        public SwkContactStats ContactStats
        {
            get
            {
                SwkContactStats s;
                SwimkitLibrary.Check(NativeMethods.swk_world_get_contact_stats(handle, out s), "swk_world_get_contact_stats");
                return s;
            }
        }

        /// <summary>Adds a swimmer at pose (plane metres, heading in rad); optional initial state and recurrent
        /// values must have the controller's state_dim and recurrent_dim.</summary>
        public Swimmer AddSwimmer(Controller controller, SwkPose2 pose, float[] initialState = null, float[] initialRecurrent = null)
        {
            if (controller == null) throw new ArgumentNullException("controller");
            var d = new SwkSwimmerDesc();
            d.pose = pose;
            ulong id;
            using (var state = new PinnedFloats(initialState))
            using (var recurrent = new PinnedFloats(initialRecurrent))
            {
                d.initial_state = state.Pointer;
                d.initial_state_count = state.Count;
                d.initial_recurrent = recurrent.Pointer;
                d.initial_recurrent_count = recurrent.Count;
                SwimkitLibrary.Check(NativeMethods.swk_world_add_swimmer(handle, controller.Handle, ref d, out id), "swk_world_add_swimmer");
            }
            if (!controllers.Contains(controller)) controllers.Add(controller);
            var swimmer = new Swimmer(this, id, controller);
            swimmers[id] = swimmer;
            indexStale = true;
            if (events.Length < EventsPerSwimmerTick * swimmers.Count)
                events = new SwkEvent[Math.Max(EventsPerSwimmerTick * swimmers.Count, 2 * events.Length)];
            return swimmer;
        }

        /// <summary>Removes a swimmer (and so its school membership); one that is not in this world is
        /// SwkStatus.NotFound.</summary>
        public void RemoveSwimmer(Swimmer swimmer)
        {
            if (swimmer == null) throw new ArgumentNullException("swimmer");
            SwimkitLibrary.Check(NativeMethods.swk_world_remove_swimmer(handle, swimmer.Id), "swk_world_remove_swimmer");
            Forget(swimmer);
        }

        /// <summary>Teardown-safe removal: removes swimmer if it is still in this world and the world is not
        /// disposed; otherwise (removed before, or the world went first) does nothing. True if it removed it.</summary>
        public bool RemoveIfPresent(Swimmer swimmer)
        {
            if (IsDisposed || !Contains(swimmer)) return false;
            RemoveSwimmer(swimmer);
            return true;
        }

        void Forget(Swimmer swimmer)
        {
            Swimmer known;
            if (swimmers.TryGetValue(swimmer.Id, out known) && ReferenceEquals(known, swimmer)) swimmers.Remove(swimmer.Id);
            if (swimmer.School != null) swimmer.School.Forget(swimmer);
            swimmer.Removed = true;
            indexStale = true;
        }

        public School CreateSchool(SwkSchoolParams parameters)
        {
            ulong id;
            SwimkitLibrary.Check(NativeMethods.swk_school_create(handle, ref parameters, out id), "swk_school_create");
            return new School(this, id);
        }

        public School CreateSchool() { return CreateSchool(School.DefaultParams()); }

        /// <summary>A solid disc steering every swimmer away.</summary>
        public ulong AddCircle(float cx, float cy, float radius)
        {
            ulong id;
            SwimkitLibrary.Check(NativeMethods.swk_world_add_circle(handle, cx, cy, radius, out id), "swk_world_add_circle");
            obstacles.Add(id);
            return id;
        }

        /// <summary>A wall through (px, py) whose water side faces (nx, ny): the solid is {p : dot(n, p) &lt; dot(n, point)}.</summary>
        public ulong AddWall(float px, float py, float nx, float ny)
        {
            ulong id;
            SwimkitLibrary.Check(NativeMethods.swk_world_add_half_plane(handle, nx, ny, nx * px + ny * py, out id), "swk_world_add_half_plane");
            obstacles.Add(id);
            return id;
        }

        public void RemoveObstacle(ulong obstacle)
        {
            SwimkitLibrary.Check(NativeMethods.swk_world_remove_obstacle(handle, obstacle), "swk_world_remove_obstacle");
            obstacles.Remove(obstacle);
        }

        /// <summary>Teardown-safe removal of an obstacle: nothing for an id that is not registered or once
        /// the world is disposed. True if it removed it.</summary>
        public bool RemoveObstacleIfPresent(ulong obstacle)
        {
            if (IsDisposed || !obstacles.Contains(obstacle)) return false;
            RemoveObstacle(obstacle);
            return true;
        }

        /// <summary>Advances by dt in (0, 1] s of game time and reads the step's events.</summary>
        public void Step(float dt)
        {
            SwimkitLibrary.Check(NativeMethods.swk_world_step(handle, dt), "swk_world_step");
            UIntPtr n;
            SwimkitLibrary.Check(NativeMethods.swk_world_get_events(handle, null, UIntPtr.Zero, out n), "swk_world_get_events");
            if ((int)n > events.Length) events = new SwkEvent[Math.Max((int)n, 2 * events.Length)];
            SwimkitLibrary.Check(NativeMethods.swk_world_get_events(handle, events, (UIntPtr)events.Length, out n), "swk_world_get_events");
            eventCount = (int)n;
        }

        /// <summary>The last Step's events: entries 0 .. EventCount - 1 of Events.</summary>
        public int EventCount { get { return eventCount; } }
        public SwkEvent[] Events { get { return events; } }

        /// <summary>Reads every swimmer's link transforms in one call into Links (plane frame).</summary>
        public void ReadLinks()
        {
            if (indexStale) RebuildIndex();
            UIntPtr n;
            SwimkitLibrary.Check(NativeMethods.swk_world_get_links(handle, links, (UIntPtr)linkTotal, out n), "swk_world_get_links");
        }

        /// <summary>The buffer ReadLinks fills; a swimmer's links start at LinkOffset(swimmer).</summary>
        public SwkTransform2[] Links { get { return links; } }
        public int LinkTotal { get { return linkTotal; } }

        /// <summary>Where a swimmer's LinkCount transforms start in Links. Offsets and the buffer always
        /// describe one read: after a swimmer was added or removed since the last ReadLinks, this reads the
        /// links again in the new layout first (so neither a new buffer of zeros nor the old layout under the
        /// new offsets is ever seen). Read Links after calling it.</summary>
        public int LinkOffset(ulong swimmer)
        {
            if (indexStale) ReadLinks();
            int offset;
            if (!linkOffsetOf.TryGetValue(swimmer, out offset))
                throw new ArgumentException("swimmer " + swimmer + " is not in this world", "swimmer");
            return offset;
        }

        /// <summary>Link k of a swimmer from the batched read (LinkOffset, then Links).</summary>
        public SwkTransform2 Link(ulong swimmer, int k)
        {
            int offset = LinkOffset(swimmer);
            Swimmer s = swimmers[swimmer];
            if (k < 0 || k >= s.Controller.LinkCount)
                throw new ArgumentOutOfRangeException("k", "link " + k + " of a swimmer with " + s.Controller.LinkCount + " links");
            return links[offset + k];
        }

        void RebuildIndex()
        {
            UIntPtr n;
            SwimkitLibrary.Check(NativeMethods.swk_world_get_ids(handle, null, UIntPtr.Zero, out n), "swk_world_get_ids");
            if ((int)n > ids.Length) ids = new ulong[(int)n];
            SwimkitLibrary.Check(NativeMethods.swk_world_get_ids(handle, ids, (UIntPtr)ids.Length, out n), "swk_world_get_ids");
            linkOffsetOf.Clear();
            int offset = 0;
            for (int i = 0; i < (int)n; i++)
            {
                linkOffsetOf[ids[i]] = offset;
                offset += swimmers[ids[i]].Controller.LinkCount;
            }
            linkTotal = offset;
            if (linkTotal > links.Length) links = new SwkTransform2[linkTotal];
            indexStale = false;
        }
    }
}
