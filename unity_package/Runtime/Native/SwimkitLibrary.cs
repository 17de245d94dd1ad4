// Loads the native runtime in the one order that lets a project hold a single ONNX Runtime, checks its
// ABI version, and turns status codes into SwimkitException.
//
// Loading order: (1) ONNX Runtime by the name the ONNX Runtime package for Unity imports it by
// ("onnxruntime": its Plugins/<platform> copy), through one call to OrtGetApiBase; (2) libswimkit,
// whose dependency on ONNX Runtime (libonnxruntime.so.1 / onnxruntime.dll) the system loader then
// resolves to the library already loaded. Without the package (a player build with both libraries in
// one Plugins folder, or a standalone test) step 1 finds nothing and libswimkit resolves ONNX Runtime
// beside itself.
// Mono binds a P/Invoke when it compiles the method that calls it, and a binding that failed stays
// failed: a method that calls libswimkit and is compiled before ONNX Runtime is loaded would keep
// throwing DllNotFoundException. So Initialize holds no libswimkit call itself (CheckVersion does,
// compiled only after the preload), and every Core entry point that can come first calls Initialize
// and then a separate, non-inlined method that makes the calls.
using System;
using System.Runtime.CompilerServices;
using System.Runtime.InteropServices;

namespace Swimkit.Native
{
    public static class SwimkitLibrary
    {
#if UNITY_IOS && !UNITY_EDITOR
        const string OnnxRuntimeLibrary = "__Internal";
#else
        const string OnnxRuntimeLibrary = "onnxruntime";
#endif
        [DllImport(OnnxRuntimeLibrary, CallingConvention = CallingConvention.Cdecl)]
        static extern IntPtr OrtGetApiBase();

        static readonly object gate = new object();
        static bool initialized;

        /// <summary>True when step 1 found ONNX Runtime through its own name (set by Initialize).</summary>
        public static bool OnnxRuntimePreloaded { get; private set; }

        /// <summary>Loads ONNX Runtime, then the runtime, and checks SWK_API_VERSION; idempotent.</summary>
        public static void Initialize()
        {
            if (initialized) return;
            lock (gate)
            {
                if (initialized) return;
                OnnxRuntimePreloaded = PreloadOnnxRuntime();
                CheckVersion();
                initialized = true;
            }
        }

        [MethodImpl(MethodImplOptions.NoInlining)]
        static bool PreloadOnnxRuntime()
        {
            try
            {
                return OrtGetApiBase() != IntPtr.Zero;
            }
            catch (DllNotFoundException)
            {
                return false;
            }
            catch (EntryPointNotFoundException)
            {
                return false;
            }
        }

        [MethodImpl(MethodImplOptions.NoInlining)]
        static void CheckVersion()
        {
            uint version = NativeMethods.swk_api_version();
            if (version != SwkConstants.ApiVersion)
                throw new InvalidOperationException("the swimkit native library has API version " + version +
                                                    ", this package wants " + SwkConstants.ApiVersion +
                                                    ": rebuild the plugin (make unity-plugin)");
        }

        /// <summary>Throws SwimkitException with the runtime's message unless status is Ok.</summary>
        public static void Check(SwkStatus status, string call)
        {
            if (status != SwkStatus.Ok)
                throw new SwimkitException(status, call, Utf8.FromPointer(NativeMethods.swk_last_error_message()));
        }

        /// <summary>The runtime's name for a status ("invalid argument", ...).</summary>
        public static string StatusString(SwkStatus status)
        {
            return Utf8.FromPointer(NativeMethods.swk_status_string(status));
        }
    }
}
