// Where the tests find their controllers: SWIMKIT_TEST_MODEL names a direct-distillation model and
// SWIMKIT_TEST_MM_MODEL a motion-matching one, each with its domain sidecar beside it (make unity-test
// sets them to the shipped five_link controllers when there are some, the reference controllers
// otherwise); SWIMKIT_TEST_RESOURCES names the package's Resources/Swimkit/Controllers folder;
// SWIMKIT_TEST_GAIT_POLICY optionally names a gait policy (which the runtime must refuse). Without
// them the tests are skipped, as inside a Unity project.
using System;
using System.IO;
using NUnit.Framework;

namespace Swimkit.Tests
{
    public static class TestModels
    {
        static string ExistingPath(string variable)
        {
            string p = Environment.GetEnvironmentVariable(variable);
            if (string.IsNullOrEmpty(p)) Assert.Ignore(variable + " is not set");
            if (!File.Exists(p) && !Directory.Exists(p)) Assert.Fail(variable + " names a missing file: " + p);
            return p;
        }

        /// <summary>The direct-distillation test controller.</summary>
        public static string ModelPath { get { return ExistingPath("SWIMKIT_TEST_MODEL"); } }

        /// <summary>The motion-matching test controller.</summary>
        public static string MotionMatchingPath { get { return ExistingPath("SWIMKIT_TEST_MM_MODEL"); } }

        /// <summary>The package's shipped-controller folder (Resources/Swimkit/Controllers).</summary>
        public static string ResourcesFolder { get { return ExistingPath("SWIMKIT_TEST_RESOURCES"); } }

        /// <summary>The domain sidecar next to the model (same base name, .domain).</summary>
        public static string DomainPath { get { return Path.ChangeExtension(ModelPath, ".domain"); } }

        public static string GaitPolicyPath
        {
            get
            {
                string p = Environment.GetEnvironmentVariable("SWIMKIT_TEST_GAIT_POLICY");
                if (string.IsNullOrEmpty(p)) Assert.Ignore("SWIMKIT_TEST_GAIT_POLICY is not set");
                return p;
            }
        }
    }
}
