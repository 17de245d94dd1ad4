// SafeHandles owning a swk_controller* and a swk_world*: the marshaller keeps a handle alive for the
// length of each call and turns a disposed one into ObjectDisposedException before the call is made;
// ReleaseHandle gives the pointer back to the runtime exactly once (Dispose or finalizer).
using System;
using System.Runtime.InteropServices;

namespace Swimkit.Native
{
    public sealed class ControllerHandle : SafeHandle
    {
        public ControllerHandle() : base(IntPtr.Zero, true) { }
        public override bool IsInvalid { get { return handle == IntPtr.Zero; } }
        protected override bool ReleaseHandle()
        {
            NativeMethods.swk_controller_release(handle);
            return true;
        }
    }

    public sealed class WorldHandle : SafeHandle
    {
        public WorldHandle() : base(IntPtr.Zero, true) { }
        public override bool IsInvalid { get { return handle == IntPtr.Zero; } }
        protected override bool ReleaseHandle()
        {
            NativeMethods.swk_world_release(handle);
            return true;
        }
    }
}
