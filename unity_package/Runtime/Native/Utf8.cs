// UTF-8 at the ABI boundary: C# strings to NUL-terminated bytes for `const char*` arguments, and the
// runtime's `const char*` results back to strings (the same on every platform, unlike LPStr's ANSI).
using System;
using System.Runtime.InteropServices;
using System.Text;

namespace Swimkit.Native
{
    public static class Utf8
    {
        /// <summary>NUL-terminated UTF-8 bytes of s; a null s stays null (the header's NULL).</summary>
        public static byte[] Terminated(string s)
        {
            if (s == null) return null;
            var bytes = new byte[Encoding.UTF8.GetByteCount(s) + 1];
            Encoding.UTF8.GetBytes(s, 0, s.Length, bytes, 0);
            return bytes;
        }

        /// <summary>The string at a NUL-terminated UTF-8 pointer ("" for NULL).</summary>
        public static string FromPointer(IntPtr p)
        {
            if (p == IntPtr.Zero) return "";
            int n = 0;
            while (Marshal.ReadByte(p, n) != 0) n++;
            var bytes = new byte[n];
            Marshal.Copy(p, bytes, 0, n);
            return Encoding.UTF8.GetString(bytes);
        }

        /// <summary>The string in a buffer the runtime filled, up to its first NUL.</summary>
        public static string FromBuffer(byte[] buffer)
        {
            int n = Array.IndexOf(buffer, (byte)0);
            return Encoding.UTF8.GetString(buffer, 0, n < 0 ? buffer.Length : n);
        }
    }
}
