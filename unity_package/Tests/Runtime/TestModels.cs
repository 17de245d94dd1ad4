// Where the tests find their controllers: SWIMKIT_TEST_MODEL names a direct-distillation model with
// its domain sidecar beside it (make unity-test sets it to the shipped learned controller when there
// is one, the reference controller otherwise); SWIMKIT_TEST_GAIT_POLICY optionally names a gait policy
// (which the runtime must refuse). Without them the tests are skipped, as inside a Unity project.
using System;
using System.IO;
using NUnit.Framework;

namespace Swimkit.Tests
{
    public static class TestModels
    {
        public static string ModelPath
        {
            get
            {
                string p = Environment.GetEnvironmentVariable("SWIMKIT_TEST_MODEL");
                if (string.IsNullOrEmpty(p)) Assert.Ignore("SWIMKIT_TEST_MODEL is not set");
                if (!File.Exists(p)) Assert.Fail("SWIMKIT_TEST_MODEL names a missing file: " + p);
                return p;
            }
        }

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
