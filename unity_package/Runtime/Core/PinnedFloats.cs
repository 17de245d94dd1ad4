// Pins an optional float array for one call that takes a (pointer, count) pair in a struct; null stays
// (NULL, 0).
using System;
using System.Runtime.InteropServices;

namespace Swimkit
{
    struct PinnedFloats : IDisposable
    {
        GCHandle pin;
        public readonly IntPtr Pointer;
        public readonly UIntPtr Count;

        public PinnedFloats(float[] values)
        {
            pin = values == null ? default(GCHandle) : GCHandle.Alloc(values, GCHandleType.Pinned);
            Pointer = values == null ? IntPtr.Zero : pin.AddrOfPinnedObject();
            Count = values == null ? UIntPtr.Zero : (UIntPtr)values.Length;
        }

        public void Dispose()
        {
            if (pin.IsAllocated) pin.Free();
        }
    }
}
