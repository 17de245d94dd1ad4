// The owner of a scene's World, for the component that hosts it (SwimWorld): creates the world on the
// first GetOrCreate and disposes it once. Existing never creates one, so cleanup that runs after the host
// (Unity destroys a scene's objects in no set order) finds no world instead of making a new, empty one
// in which the swimmer it removes is unknown. GetOrCreate answers null, and never throws, where the
// native library cannot load (SwimkitLibrary.TryInitialize says why, once) and after Dispose.
using System;
using Swimkit.Native;

namespace Swimkit
{
    public sealed class WorldHost : IDisposable
    {
        readonly Action<World> configure;
        readonly Action<string> report;
        World world;
        bool disposed;

        /// <param name="configure">Called once on the new world (interpolation, projection), or null.</param>
        /// <param name="report">Told once why the native library cannot load, or null.</param>
        public WorldHost(Action<World> configure = null, Action<string> report = null)
        {
            this.configure = configure;
            this.report = report;
        }

        /// <summary>The world if one was created and the host is not disposed; null otherwise. Never creates
        /// one: what cleanup (OnDisable, OnDestroy) must use.</summary>
        public World Existing { get { return disposed || world == null || world.IsDisposed ? null : world; } }

        public bool IsDisposed { get { return disposed; } }

        /// <summary>The world, created on the first call; null after Dispose or where the native library
        /// cannot load.</summary>
        public World GetOrCreate()
        {
            if (disposed) return null;
            if (world != null) return world;
            string problem;
            if (!SwimkitLibrary.TryInitialize(out problem))
            {
                SwimkitLibrary.ReportOnce(problem, report);
                return null;
            }
            world = new World();
            if (configure != null) configure(world);
            return world;
        }

        /// <summary>Disposes the world (if any); from then on Existing and GetOrCreate answer null.</summary>
        public void Dispose()
        {
            disposed = true;
            if (world != null) world.Dispose();
            world = null;
        }
    }
}
