// Where the tests find their controllers: in the package itself, so that they run inside Unity's Test
// Runner with nothing set (Documentation~/index.md, "Running the tests"). The package root is
// Packages/com.swimkit.swimmers in a Unity project (Path.GetFullPath resolves it to the package's folder)
// or, for the repository's Mono harness, a unity_package folder above the working directory. The shipped
// controllers (Runtime/Resources/Swimkit/Controllers) are written once per process to a temporary folder
// as model + the domain file the model names (ControllerFiles.Write), for the tests that load by path.
// SWIMKIT_TEST_MODEL, SWIMKIT_TEST_MM_MODEL and SWIMKIT_TEST_RESOURCES, when set, name other files
// instead; SWIMKIT_TEST_GAIT_POLICY optionally names a gait policy (which the runtime must refuse).
using System;
using System.Collections.Generic;
using System.IO;
using NUnit.Framework;

namespace Swimkit.Tests
{
    public static class TestModels
    {
        public const string PackageName = "com.swimkit.swimmers";
        static readonly Dictionary<string, string> written = new Dictionary<string, string>();

        static string FromEnvironment(string variable)
        {
            string p = Environment.GetEnvironmentVariable(variable);
            if (string.IsNullOrEmpty(p)) return null;
            if (!File.Exists(p) && !Directory.Exists(p)) Assert.Fail(variable + " names a missing file: " + p);
            return p;
        }

        /// <summary>The package's folder (the one holding package.json).</summary>
        public static string PackageRoot
        {
            get
            {
                var candidates = new List<string> { Path.GetFullPath(Path.Combine("Packages", PackageName)) };
                for (string d = Directory.GetCurrentDirectory(); d != null; d = Path.GetDirectoryName(d))
                    candidates.Add(Path.Combine(d, "unity_package"));
                foreach (string c in candidates)
                    if (File.Exists(Path.Combine(c, "package.json")) && File.ReadAllText(Path.Combine(c, "package.json")).Contains(PackageName))
                        return c;
                Assert.Fail("the " + PackageName + " package folder is not found (looked in " + string.Join(", ", candidates.ToArray()) + ")");
                return null;
            }
        }

        /// <summary>The package's shipped-controller folder (Resources/Swimkit/Controllers).</summary>
        public static string ResourcesFolder
        {
            get
            {
                return FromEnvironment("SWIMKIT_TEST_RESOURCES") ??
                       Path.Combine(Path.Combine(Path.Combine(Path.Combine(PackageRoot, "Runtime"), "Resources"), "Swimkit"), "Controllers");
            }
        }

        /// <summary>Resource name ("five_link_dd.onnx", "default") to the bytes of the shipped file, or null.</summary>
        public static byte[] ReadResource(string name)
        {
            foreach (string ext in new[] { ".bytes", ".txt" })
            {
                string p = Path.Combine(ResourcesFolder, name + ext);
                if (File.Exists(p)) return File.ReadAllBytes(p);
            }
            return null;
        }

        /// <summary>A shipped controller written out as files (model + the domain it names); its model's path.</summary>
        public static string Shipped(string name)
        {
            lock (written)
            {
                string path;
                if (written.TryGetValue(name, out path) && File.Exists(path)) return path;
                byte[] model = ReadResource(name + ".onnx");
                if (model == null) Assert.Fail("the package has no " + name + ".onnx.bytes in " + ResourcesFolder);
                byte[] domain = new ShippedControllers(ReadResource).DomainBytes(name);
                string folder = Path.Combine(Path.Combine(Path.GetTempPath(), "swimkit-tests-" + System.Diagnostics.Process.GetCurrentProcess().Id), name);
                path = ControllerFiles.Write(model, domain, folder, name + ".onnx");
                written[name] = path;
                return path;
            }
        }

        /// <summary>The direct-distillation test controller (the package's five_link_dd).</summary>
        public static string ModelPath { get { return FromEnvironment("SWIMKIT_TEST_MODEL") ?? Shipped(ShippedControllers.DirectDistillation); } }

        /// <summary>The motion-matching test controller (the package's five_link_mm).</summary>
        public static string MotionMatchingPath { get { return FromEnvironment("SWIMKIT_TEST_MM_MODEL") ?? Shipped(ShippedControllers.MotionMatching); } }

        /// <summary>The domain sidecar next to the direct-distillation model (the file its metadata names).</summary>
        public static string DomainPath
        {
            get
            {
                string model = ModelPath;
                string named = ControllerFiles.DomainFileName(File.ReadAllBytes(model));
                return Path.Combine(Path.GetDirectoryName(model), named ?? Path.GetFileNameWithoutExtension(model) + ".domain");
            }
        }

        public static string GaitPolicyPath
        {
            get
            {
                string p = Environment.GetEnvironmentVariable("SWIMKIT_TEST_GAIT_POLICY");
                if (string.IsNullOrEmpty(p)) Assert.Ignore("SWIMKIT_TEST_GAIT_POLICY is not set (the package ships no gait policy)");
                return p;
            }
        }
    }
}
