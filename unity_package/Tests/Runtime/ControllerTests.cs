// Native + Core against the real library: loading a controller from a file and from bytes, what it
// reports, and the runtime's errors for bad model input arriving as SwimkitException with its message.
using System;
using System.IO;
using NUnit.Framework;
using Swimkit.Native;

namespace Swimkit.Tests
{
    [TestFixture]
    public class ControllerTests
    {
        [Test]
        public void LoadsFromFileWithItsDomain()
        {
            using (Controller c = Controller.LoadFile(TestModels.ModelPath))
            {
                Assert.AreEqual(SwkControllerKind.DirectDistillation, c.Kind);
                Assert.IsTrue(c.HasDomain, "the sidecar domain was loaded");
                Assert.Greater(c.LinkCount, 1);
                Assert.AreEqual(c.LinkCount - 1, c.JointCount, "a tree of links has one joint fewer");
                Assert.AreEqual(c.LinkCount, c.Links.Length);
                Assert.AreEqual(c.JointCount, c.Joints.Length);
                Assert.Greater(c.ControlRateHz, 0);
                Assert.IsTrue(c.Has(SwkCapabilities.Direction | SwkCapabilities.Goal | SwkCapabilities.Path));
                foreach (SwkJointDesc j in c.Joints) Assert.Less(j.parent, j.child, "a parent precedes its child");
                foreach (SwkLinkShape l in c.Links) Assert.Greater(l.radius, 0);
            }
        }

        [Test]
        public void LoadsFromBytesLikeFromFile()
        {
            using (Controller f = Controller.LoadFile(TestModels.ModelPath))
            using (Controller m = Controller.LoadMemory(File.ReadAllBytes(TestModels.ModelPath), File.ReadAllBytes(TestModels.DomainPath)))
            {
                Assert.IsTrue(m.HasDomain);
                Assert.AreEqual(f.Info.state_dim, m.Info.state_dim);
                Assert.AreEqual(f.Info.link_count, m.Info.link_count);
                Assert.AreEqual(f.Info.control_rate_hz, m.Info.control_rate_hz);
                Assert.AreEqual(f.Links[1].p1x, m.Links[1].p1x);
            }
        }

        [Test]
        public void ReadsMetadata()
        {
            using (Controller c = Controller.LoadFile(TestModels.ModelPath))
            {
                string version = c.GetMetadata("swimkit.contract_version");
                Assert.IsNotNull(version);
                Assert.AreEqual(c.Info.contract_version.ToString(), version);
                Assert.AreEqual("direct_distillation", c.GetMetadata("swimkit.controller_kind"));
                Assert.IsNull(c.GetMetadata("swimkit.no_such_key"));
            }
        }

        // The package's Resources/Swimkit/Controllers, loaded from bytes as ControllerAsset.Shipped loads
        // them: "five_link_mm" (motion matching), "five_link_dd" (direct distillation); default.txt names the
        // default of the two.
        static void AssertShipped(string name, SwkControllerKind kind)
        {
            string dir = TestModels.ResourcesFolder;
            byte[] model = File.ReadAllBytes(Path.Combine(dir, name + ".onnx.bytes"));
            byte[] domain = new ShippedControllers(TestModels.ReadResource).DomainBytes(name);
            Assert.IsNotNull(domain, name + "'s domain is shipped");
            using (Controller c = Controller.LoadMemory(model, domain))
            {
                Assert.AreEqual(kind, c.Kind, name);
                Assert.IsTrue(c.HasDomain, name + " has its domain");
                Assert.IsTrue(c.Has(SwkCapabilities.Direction | SwkCapabilities.Goal | SwkCapabilities.Path), name);
            }
        }

        [Test]
        public void ShippedResourcesHoldBothKindsAndNameTheDefault()
        {
            AssertShipped("five_link_mm", SwkControllerKind.MotionMatching);
            AssertShipped("five_link_dd", SwkControllerKind.DirectDistillation);
            string name = File.ReadAllText(Path.Combine(TestModels.ResourcesFolder, "default.txt")).Trim();
            Assert.IsTrue(name == "five_link_mm" || name == "five_link_dd", "default.txt names a shipped controller: " + name);
        }

        [Test]
        public void MotionMatchingModelReadsItsKindAndTrajectory()
        {
            using (Controller c = Controller.LoadFile(TestModels.MotionMatchingPath))
            {
                Assert.AreEqual(SwkControllerKind.MotionMatching, c.Kind);
                Assert.AreEqual("motion_matching", c.GetMetadata("swimkit.controller_kind"));
                Assert.IsTrue(c.HasDomain);
                Assert.Greater(c.Info.nominal_speed, 0f, "a learned pace to walk designer trajectories at");
                Assert.AreEqual(c.NominalSpeed, c.Pace(0f), "0 asks for the controller's own pace");
                Assert.AreEqual(0.2f, c.Pace(0.2f));
            }
        }

        [Test]
        public void MissingDomainBytesAreRefusedUnlessAllowed()
        {
            byte[] model = File.ReadAllBytes(TestModels.ModelPath);
            var e = Assert.Throws<SwimkitException>(() => Controller.LoadMemory(model, null));
            Assert.AreEqual(SwkStatus.InvalidArgument, e.Status);
            StringAssert.Contains("domain", e.RuntimeMessage);
            using (Controller c = Controller.LoadMemory(model, null, new ControllerLoadOptions { AllowMissingDomain = true }))
                Assert.IsFalse(c.HasDomain);
        }

        [Test]
        public void CorruptModelRaisesModelError()
        {
            byte[] model = File.ReadAllBytes(TestModels.ModelPath);
            byte[] corrupt = new byte[model.Length / 2];
            Array.Copy(model, corrupt, corrupt.Length);
            for (int i = 16; i < corrupt.Length; i += 7) corrupt[i] ^= 0x5a;
            var e = Assert.Throws<SwimkitException>(() => Controller.LoadMemory(corrupt, File.ReadAllBytes(TestModels.DomainPath)));
            Assert.IsTrue(e.Status == SwkStatus.ModelError, "status " + e.Status + ": " + e.Message);
            Assert.IsTrue(e.RuntimeMessage.Length > 0, "the runtime's message travels with the exception");
            StringAssert.Contains(e.RuntimeMessage, e.Message);
        }

        [Test]
        public void CorruptDomainRaisesModelError()
        {
            byte[] domain = File.ReadAllBytes(TestModels.DomainPath);
            domain[0] = (byte)'X';
            var e = Assert.Throws<SwimkitException>(() => Controller.LoadMemory(File.ReadAllBytes(TestModels.ModelPath), domain));
            Assert.AreEqual(SwkStatus.ModelError, e.Status);
        }

        [Test]
        public void MissingFileRaisesIoErrorNamingThePath()
        {
            string path = Path.Combine(Path.GetTempPath(), "swimkit-no-such-model.onnx");
            var e = Assert.Throws<SwimkitException>(() => Controller.LoadFile(path));
            Assert.AreEqual(SwkStatus.IoError, e.Status);
            StringAssert.Contains("swimkit-no-such-model.onnx", e.RuntimeMessage);
        }

        [Test]
        public void GaitPolicyIsUnsupported()
        {
            string path = TestModels.GaitPolicyPath;
            var e = Assert.Throws<SwimkitException>(() => Controller.LoadFile(path));
            Assert.AreEqual(SwkStatus.Unsupported, e.Status);
            StringAssert.Contains("gait", e.RuntimeMessage);
        }

        [Test]
        public void ReleasedControllerIsRefusedByTheSafeHandle()
        {
            Controller c = Controller.LoadFile(TestModels.ModelPath);
            c.Dispose();
            c.Dispose();
            Assert.Throws<ObjectDisposedException>(() => c.GetMetadata("swimkit.controller_kind"));
        }
    }
}
