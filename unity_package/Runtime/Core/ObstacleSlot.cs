// One obstacle component's registration in a World: Sync is called with the obstacle's current plane
// geometry (every frame is fine: nothing is sent while it stays the same) and re-registers it when it
// moved, changed size or the world changed; Release removes it, safely in any teardown order (nothing
// once the world is disposed or the obstacle already gone).
using System;

namespace Swimkit
{
    public sealed class ObstacleSlot
    {
        enum Kind { None, Circle, Wall }

        World world;
        ulong id;
        Kind kind;
        float a, b, c, d;

        /// <summary>The runtime id while registered, else 0.</summary>
        public ulong Id { get { return world != null && !world.IsDisposed && world.ContainsObstacle(id) ? id : 0; } }
        /// <summary>The world it is registered in, or null.</summary>
        public World World { get { return Id != 0 ? world : null; } }

        /// <summary>A solid disc at (cx, cy) of radius (plane metres). True when it (re)registered.</summary>
        public bool SyncCircle(World w, float cx, float cy, float radius)
        {
            if (w == null) throw new ArgumentNullException("w");
            if (Same(w, Kind.Circle, cx, cy, radius, 0f)) return false;
            Release();
            id = w.AddCircle(cx, cy, radius);
            Remember(w, Kind.Circle, cx, cy, radius, 0f);
            return true;
        }

        /// <summary>A wall through (px, py) whose water side faces (nx, ny). True when it (re)registered.</summary>
        public bool SyncWall(World w, float px, float py, float nx, float ny)
        {
            if (w == null) throw new ArgumentNullException("w");
            if (Same(w, Kind.Wall, px, py, nx, ny)) return false;
            Release();
            id = w.AddWall(px, py, nx, ny);
            Remember(w, Kind.Wall, px, py, nx, ny);
            return true;
        }

        /// <summary>Removes the obstacle if it is still registered; true when it did.</summary>
        public bool Release()
        {
            bool removed = world != null && world.RemoveObstacleIfPresent(id);
            world = null;
            id = 0;
            kind = Kind.None;
            return removed;
        }

        bool Same(World w, Kind k, float a1, float b1, float c1, float d1)
        {
            return Id != 0 && ReferenceEquals(w, world) && k == kind && a1 == a && b1 == b && c1 == c && d1 == d;
        }

        void Remember(World w, Kind k, float a1, float b1, float c1, float d1)
        {
            world = w;
            kind = k;
            a = a1; b = b1; c = c1; d = d1;
        }
    }
}
