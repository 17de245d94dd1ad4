// make bench-unity: JSON lines from the C# side of the ABI, with the C benchmark run in the same
// process tree for comparison.
//   pinvoke_call: ns per call of swk_noop (bare P/Invoke) and of swk_world_swimmer_count (P/Invoke with a
//     SafeHandle argument and an out parameter);
//   school_step_csharp: the C benchmark's 1,000-swimmer school world (bench_common.h's bench_world: grid,
//     looping path, two circles, two walls) stepped from C# at dt = 1/30 s, each step followed by one
//     batched read of every link transform (World.ReadLinks), plus managed bytes allocated per step;
//   school_step_c: swk_bench's school_step line (packed layout) for the same model and size;
//   ratio: C# time per step over C time per step, rounds alternating C and C#.
//   mono harness.exe --bench MODEL SWK_BENCH [SCHOOL_SIZE] [ROUNDS]
using System;
using System.Diagnostics;
using System.Globalization;
using System.Linq;
using System.Text.RegularExpressions;
using Swimkit.Native;

namespace Swimkit.Harness
{
    public static class Bench
    {
        static string F(double v) { return v.ToString("0.###", CultureInfo.InvariantCulture); }

        /// <summary>ns per call of bare P/Invoke and of a SafeHandle call.</summary>
        public static void CallCost(int calls, out double bareNs, out double handleNs)
        {
            SwimkitLibrary.Initialize();
            CallCostLoaded(calls, out bareNs, out handleNs);
        }

        // Compiled after SwimkitLibrary.Initialize: Mono binds P/Invokes when it compiles their caller.
        [System.Runtime.CompilerServices.MethodImpl(System.Runtime.CompilerServices.MethodImplOptions.NoInlining)]
        static void CallCostLoaded(int calls, out double bareNs, out double handleNs)
        {
            using (var w = new World())
            {
                var sw = Stopwatch.StartNew();
                int bad = 0;
                for (int i = 0; i < calls; i++) bad += NativeMethods.swk_noop(i & 1) != SwkStatus.Ok ? 1 : 0;
                bareNs = sw.Elapsed.TotalMilliseconds * 1e6 / calls;
                UIntPtr n;
                sw.Restart();
                for (int i = 0; i < calls; i++) bad += NativeMethods.swk_world_swimmer_count(w.Handle, out n) != SwkStatus.Ok ? 1 : 0;
                handleNs = sw.Elapsed.TotalMilliseconds * 1e6 / calls;
                if (bad != 0) throw new InvalidOperationException(bad + " calls failed");
            }
        }

        /// <summary>bench_common.h's bench_world in C#: n swimmers on a grid, one school (or solo).</summary>
        public static World BenchWorld(Controller c, int n)
        {
            var w = new World();
            School school = w.CreateSchool();
            int side = 1;
            while (side * side < n) side++;
            const float spacing = 0.45f;
            float extent = side * spacing;
            var path = new[] { extent + 12f, extent * 0.5f, -8f, extent * 0.5f };
            for (int i = 0; i < n; i++) school.Add(w.AddSwimmer(c, new SwkPose2((i % side) * spacing, (i / side) * spacing, 0f)));
            w.AddCircle(extent + 3f, extent * 0.3f, 1.5f);
            w.AddCircle(extent + 6f, extent * 0.7f, 1.5f);
            w.AddWall(0f, -3f, 0f, 1f);                 // half-plane (0, 1, -3)
            w.AddWall(0f, extent + 3f, 0f, -1f);        // half-plane (0, -1, -(extent + 3))
            school.SetPath(path, true);
            return w;
        }

        /// <summary>Steps per second of step + batched link read, and the managed bytes the timed steps allocated.</summary>
        public static double SchoolSteps(Controller c, int n, int steps, out long allocatedBytes)
        {
            using (World w = BenchWorld(c, n))
            {
                const float dt = 1f / 30f;
                for (int i = 0; i < 10; i++)
                {
                    w.Step(dt);
                    w.ReadLinks();
                }
                var sw = new Stopwatch();
                long before = GC.GetAllocatedBytesForCurrentThread();
                sw.Start();
                for (int i = 0; i < steps; i++)
                {
                    w.Step(dt);
                    w.ReadLinks();
                }
                sw.Stop();
                allocatedBytes = GC.GetAllocatedBytesForCurrentThread() - before;
                double seconds = sw.Elapsed.TotalSeconds;
                return steps / seconds;
            }
        }

        static double CSchoolSteps(string swkBench, string model, int n, out string line)
        {
            var psi = new ProcessStartInfo(swkBench, "\"" + model + "\" " + n) { UseShellExecute = false, RedirectStandardOutput = true };
            using (Process p = Process.Start(psi))
            {
                string output = p.StandardOutput.ReadToEnd();
                p.WaitForExit();
                if (p.ExitCode != 0) throw new InvalidOperationException(swkBench + " exited with " + p.ExitCode);
                line = output.Split('\n').First(l => l.Contains("\"bench\": \"school_step\"") && l.Contains("\"layout\": \"packed\""));
                return double.Parse(Regex.Match(line, "\"steps_per_s\": ([0-9.]+)").Groups[1].Value, CultureInfo.InvariantCulture);
            }
        }

        public static int Run(string[] args)
        {
            if (args.Length < 2)
            {
                Console.Error.WriteLine("usage: harness.exe --bench MODEL SWK_BENCH [SCHOOL_SIZE] [ROUNDS]");
                return 2;
            }
            string model = args[0], swkBench = args[1];
            int n = args.Length > 2 ? int.Parse(args[2]) : 1000;
            int rounds = args.Length > 3 ? int.Parse(args[3]) : 2;
            int steps = Math.Max(30, Math.Min(2000, 200000 / n));   // the C benchmark's step count
            double bare, handle;
            CallCost(5000000, out bare, out handle);
            Console.WriteLine("{\"bench\": \"pinvoke_call\", \"noop_ns\": " + F(bare) + ", \"safehandle_call_ns\": " + F(handle) +
                              ", \"calls\": 5000000, \"runtime\": \"mono " + Environment.Version + "\"}");
            using (Controller c = Controller.LoadFile(model, new ControllerLoadOptions { IntraOpThreads = 1 }))
            {
                var ratios = new double[rounds];
                for (int r = 0; r < rounds; r++)
                {
                    string cLine;
                    double cRate = CSchoolSteps(swkBench, model, n, out cLine);
                    long bytes;
                    double csRate = SchoolSteps(c, n, steps, out bytes);
                    ratios[r] = cRate / csRate;
                    Console.WriteLine("{\"bench\": \"school_step_c\", \"round\": " + r + ", \"line\": " + cLine.Trim() + "}");
                    Console.WriteLine("{\"bench\": \"school_step_csharp\", \"round\": " + r + ", \"school_size\": " + n + ", \"steps\": " + steps +
                                      ", \"steps_per_s\": " + F(csRate) + ", \"ms_per_step\": " + F(1000.0 / csRate) +
                                      ", \"links_read_per_step\": " + n * c.LinkCount + ", \"managed_bytes_allocated\": " + bytes + "}");
                    Console.WriteLine("{\"bench\": \"csharp_over_c\", \"round\": " + r + ", \"time_ratio\": " + F(ratios[r]) + "}");
                }
                Array.Sort(ratios);
                Console.WriteLine("{\"bench\": \"csharp_over_c_median\", \"time_ratio\": " + F(ratios[rounds / 2]) + ", \"rounds\": " + rounds +
                                  ", \"model\": \"" + System.IO.Path.GetFileName(model) + "\"}");
            }
            return 0;
        }
    }
}
