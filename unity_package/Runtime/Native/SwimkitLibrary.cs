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
// Where no plugin loads (an editor or player platform the package ships none for, or a stale plugin),
// TryInitialize answers false with a message saying so, never throws, and ReportOnce tells it once per
// process: hooks that run on every script reload and every Play use it.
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
        static string failure;
        static bool reported;

        /// <summary>The platforms the package ships a plugin for.</summary>
        public const string ShippedPlatforms = "Linux x86_64 and Windows x86_64";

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

        /// <summary>Initialize, without throwing: false, and why, where the native library cannot load or has
        /// another API version. The first failure is kept (a binding that failed stays failed).</summary>
        public static bool TryInitialize(out string problem)
        {
            problem = null;
            if (initialized) return true;
            lock (gate)
            {
                if (initialized) return true;
                if (failure != null)
                {
                    problem = failure;
                    return false;
                }
                try
                {
                    Initialize();
                    return true;
                }
                catch (DllNotFoundException e) { failure = Unavailable(e); }
                catch (EntryPointNotFoundException e) { failure = Unavailable(e); }
                catch (BadImageFormatException e) { failure = Unavailable(e); }
                catch (TypeLoadException e) { failure = Unavailable(e); }
                catch (InvalidOperationException e) { failure = "swimkit: " + e.Message; }
                problem = failure;
                return false;
            }
        }

        /// <summary>True once the native library is loaded and checked; never throws (TryInitialize).</summary>
        public static bool IsAvailable { get { string p; return TryInitialize(out p); } }

        static string Unavailable(Exception e)
        {
            return "swimkit: the native runtime cannot load here (" + Environment.OSVersion.Platform + ", " + 8 * IntPtr.Size +
                   "-bit; " + e.GetType().Name + ": " + e.Message + "). The package ships plugins for " + ShippedPlatforms +
                   " only (Documentation~/platforms.md): swimmers stay still on this platform.";
        }

        /// <summary>Passes problem to report the first time it is called in this process with a problem;
        /// afterwards does nothing. True when it reported.</summary>
        public static bool ReportOnce(string problem, Action<string> report)
        {
            if (problem == null || report == null) return false;
            lock (gate)
            {
                if (reported) return false;
                reported = true;
            }
            report(problem);
            return true;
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
