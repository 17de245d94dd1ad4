// Runs every [TestFixture] of the loaded test assemblies (the package's Tests/Runtime and this
// harness's own fixtures): one instance per fixture, [OneTimeSetUp], each [Test] in name order,
// [OneTimeTearDown]. Prints one line per test and ends with "N passed, N failed" (skipped tests are
// counted apart and listed); the exit code is 0 only when nothing failed.
//   mono harness.exe                 run all tests
//   mono harness.exe --filter Name   only tests whose Fixture.Method contains Name
//   mono harness.exe --bench         the benchmark (JSON lines), no tests
//   mono harness.exe --child-no-ort  the loading-order test's child process (see LoadingOrderTests)
//   mono harness.exe --child-unsupported  a process without the plugin (see UnsupportedPlatformTests)
using System;
using System.Collections.Generic;
using System.Linq;
using System.Reflection;
using NUnit.Framework;

namespace Swimkit.Harness
{
    public static class Runner
    {
        public static int Main(string[] args)
        {
            if (args.Length > 0 && args[0] == "--bench") return Bench.Run(args.Skip(1).ToArray());
            if (args.Length > 0 && args[0] == "--child-no-ort") return LoadingOrderTests.Child();
            if (args.Length > 0 && args[0] == "--child-unsupported") return UnsupportedPlatformTests.Child();
            string filter = args.Length > 1 && args[0] == "--filter" ? args[1] : null;
            int passed = 0, failed = 0, skipped = 0;
            var fixtures = AppDomain.CurrentDomain.GetAssemblies()
                .SelectMany(a => a.GetTypes())
                .Where(t => t.GetCustomAttributes(typeof(TestFixtureAttribute), false).Length > 0)
                .OrderBy(t => t.FullName);
            foreach (Type fixture in fixtures)
            {
                var tests = fixture.GetMethods().Where(m => m.GetCustomAttributes(typeof(TestAttribute), false).Length > 0)
                    .Where(m => filter == null || (fixture.Name + "." + m.Name).Contains(filter)).OrderBy(m => m.Name).ToList();
                if (tests.Count == 0) continue;
                object instance = Activator.CreateInstance(fixture);
                string setupError = Invoke(instance, fixture, typeof(OneTimeSetUpAttribute));
                foreach (MethodInfo test in tests)
                {
                    string label = fixture.Name + "." + test.Name;
                    if (setupError != null)
                    {
                        failed++;
                        Console.WriteLine("FAIL " + label + ": one-time set-up failed: " + setupError);
                        continue;
                    }
                    try
                    {
                        test.Invoke(instance, null);
                        passed++;
                        Console.WriteLine("ok   " + label);
                    }
                    catch (TargetInvocationException e) when (e.InnerException is IgnoreException)
                    {
                        skipped++;
                        Console.WriteLine("skip " + label + ": " + e.InnerException.Message);
                    }
                    catch (TargetInvocationException e)
                    {
                        failed++;
                        Console.WriteLine("FAIL " + label + ": " + e.InnerException.GetType().Name + ": " + e.InnerException.Message);
                        if (!(e.InnerException is AssertionException)) Console.WriteLine(e.InnerException.StackTrace);
                    }
                }
                string teardownError = Invoke(instance, fixture, typeof(OneTimeTearDownAttribute));
                if (teardownError != null)
                {
                    failed++;
                    Console.WriteLine("FAIL " + fixture.Name + " one-time tear-down: " + teardownError);
                }
            }
            if (skipped > 0) Console.WriteLine(skipped + " skipped");
            Console.WriteLine(passed + " passed, " + failed + " failed");
            return failed == 0 && passed > 0 ? 0 : 1;
        }

        static string Invoke(object instance, Type fixture, Type attribute)
        {
            foreach (MethodInfo m in fixture.GetMethods().Where(m => m.GetCustomAttributes(attribute, false).Length > 0))
            {
                try
                {
                    m.Invoke(instance, null);
                }
                catch (TargetInvocationException e)
                {
                    return e.InnerException.GetType().Name + ": " + e.InnerException.Message;
                }
            }
            return null;
        }
    }
}
