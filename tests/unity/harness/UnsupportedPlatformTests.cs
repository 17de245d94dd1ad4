// Where no plugin loads (an editor or player platform the package ships none for: macOS, Windows ARM64,
// ...), asking for the native library never throws and says why once. A child process runs this
// harness from a copy of its assemblies whose Swimkit.Native.dll.config maps both native libraries to
// files that do not exist, as on such a platform, and checks SwimkitLibrary.TryInitialize, ReportOnce
// and WorldHost there.
using System;
using System.Diagnostics;
using System.IO;
using NUnit.Framework;
using Swimkit.Native;

namespace Swimkit.Harness
{
    [TestFixture]
    public class UnsupportedPlatformTests
    {
        [Test]
        public void WithoutAPluginNothingThrowsAndTheReasonIsSaidOnce()
        {
            string here = Path.GetDirectoryName(typeof(UnsupportedPlatformTests).Assembly.Location);
            string dir = Path.Combine(Path.GetTempPath(), "swimkit-unsupported-" + Process.GetCurrentProcess().Id);
            Directory.CreateDirectory(dir);
            try
            {
                foreach (string f in new[] { "harness.exe", "Swimkit.Native.dll", "Swimkit.Core.dll" })
                    File.Copy(Path.Combine(here, f), Path.Combine(dir, f), true);
                File.WriteAllText(Path.Combine(dir, "Swimkit.Native.dll.config"),
                    "<configuration>\n  <dllmap dll=\"swimkit\" target=\"" + dir + "/Plugins/macOS/libswimkit.dylib\"/>\n" +
                    "  <dllmap dll=\"onnxruntime\" target=\"" + dir + "/Plugins/macOS/libonnxruntime.dylib\"/>\n</configuration>\n");
                string mono = Path.Combine(Path.GetDirectoryName(Process.GetCurrentProcess().MainModule.FileName), "mono");
                var psi = new ProcessStartInfo(File.Exists(mono) ? mono : "mono", "\"" + Path.Combine(dir, "harness.exe") + "\" --child-unsupported")
                { UseShellExecute = false, RedirectStandardOutput = true, RedirectStandardError = true, WorkingDirectory = dir };
                psi.EnvironmentVariables.Remove("LD_LIBRARY_PATH");
                using (Process p = Process.Start(psi))
                {
                    string output = p.StandardOutput.ReadToEnd() + p.StandardError.ReadToEnd();
                    p.WaitForExit();
                    Assert.AreEqual(0, p.ExitCode, "child: " + output);
                    StringAssert.Contains("reported once: swimkit: the native runtime cannot load here", output);
                    StringAssert.Contains("DllNotFoundException", output);
                    StringAssert.Contains("Linux x86_64 and Windows x86_64 only", output);
                }
            }
            finally
            {
                Directory.Delete(dir, true);
            }
        }

        /// <summary>The child: no native library can load. 0: nothing threw and the reason was said once.</summary>
        public static int Child()
        {
            try
            {
                int reports = 0;
                string said = null;
                var host = new WorldHost(null, m => { reports++; said = m; });
                for (int i = 0; i < 3; i++)
                    if (host.GetOrCreate() != null) { Console.WriteLine("a world without a native library"); return 1; }
                string problem;
                if (SwimkitLibrary.TryInitialize(out problem)) { Console.WriteLine("TryInitialize: true"); return 1; }
                if (problem == null || problem != said) { Console.WriteLine("TryInitialize's reason differs: " + problem); return 1; }
                if (SwimkitLibrary.IsAvailable) { Console.WriteLine("IsAvailable: true"); return 1; }
                if (SwimkitLibrary.ReportOnce(problem, m => reports++)) { Console.WriteLine("reported twice"); return 1; }
                if (reports != 1) { Console.WriteLine(reports + " reports"); return 1; }
                Console.WriteLine("reported once: " + said);
                return 0;
            }
            catch (Exception e)
            {
                Console.WriteLine("threw " + e);
                return 4;
            }
        }
    }
}
