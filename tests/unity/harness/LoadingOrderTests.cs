// The loading order SwimkitLibrary.Initialize relies on, against the real files in the layout of a
// Unity project: the package's plugin (unity_package/Plugins/Linux/x86_64/libswimkit.so, RUNPATH
// $ORIGIN, no ONNX Runtime beside it) and the ONNX Runtime package's own library in another folder
// (Swimkit.Native.dll.config maps "swimkit" and "onnxruntime" to those two paths, as Unity loads plugins by
// path). With the preload, exactly one ONNX Runtime is mapped, the package's; without it (a child
// process that calls the plugin first) the plugin cannot load at all.
using System;
using System.Diagnostics;
using System.IO;
using System.Linq;
using NUnit.Framework;
using Swimkit.Native;

namespace Swimkit.Harness
{
    [TestFixture]
    public class LoadingOrderTests
    {
        [Test]
        public void OnnxRuntimeIsPreloadedAndIsTheOnlyOne()
        {
            SwimkitLibrary.Initialize();
            Assert.IsTrue(SwimkitLibrary.OnnxRuntimePreloaded, "OrtGetApiBase answered through the ONNX Runtime package's library");
            var mapped = File.ReadAllLines("/proc/self/maps").Select(l => l.Split(new[] { ' ' }, StringSplitOptions.RemoveEmptyEntries))
                .Where(f => f.Length >= 6).Select(f => f[5]).Distinct().ToList();
            var ort = mapped.Where(p => Path.GetFileName(p).StartsWith("libonnxruntime.so")).ToList();
            Assert.AreEqual(1, ort.Count, "ONNX Runtime libraries mapped: " + string.Join(", ", ort));
            string expected = Environment.GetEnvironmentVariable("SWIMKIT_UNITY_ORT");
            if (!string.IsNullOrEmpty(expected)) Assert.AreEqual(Path.GetFullPath(expected), ort[0], "the ONNX Runtime package's copy");
            Assert.IsTrue(mapped.Any(p => p.EndsWith("Plugins/Linux/x86_64/libswimkit.so")), "the package's plugin is the one loaded");
        }

        [Test]
        public void WithoutThePreloadThePluginCannotLoad()
        {
            string mono = Path.Combine(Path.GetDirectoryName(Process.GetCurrentProcess().MainModule.FileName), "mono");
            var psi = new ProcessStartInfo(File.Exists(mono) ? mono : "mono",
                                           "\"" + typeof(LoadingOrderTests).Assembly.Location + "\" --child-no-ort")
            { UseShellExecute = false, RedirectStandardOutput = true, RedirectStandardError = true };
            psi.EnvironmentVariables.Remove("LD_LIBRARY_PATH");
            using (Process p = Process.Start(psi))
            {
                string output = p.StandardOutput.ReadToEnd() + p.StandardError.ReadToEnd();
                p.WaitForExit();
                Assert.AreEqual(3, p.ExitCode, "child: " + output);
                StringAssert.Contains("DllNotFoundException", output);
            }
        }

        /// <summary>The child: calls the plugin before ONNX Runtime is loaded. 3: it failed to load (expected).</summary>
        public static int Child()
        {
            try
            {
                Console.WriteLine("api version " + NativeMethods.swk_api_version() + ": the plugin loaded without the preload");
                return 0;
            }
            catch (DllNotFoundException e)
            {
                Console.WriteLine("DllNotFoundException: " + e.Message);
                return 3;
            }
        }
    }
}
