// The shipped controllers as the package holds them (one domain per swimmer, read without environment
// variables, the way Unity's Test Runner finds them), and ControllerFiles, the editor's
// "Controller from ONNX file" reader: the domain is the file the model names, whatever the model's file
// is called.
using System;
using System.IO;
using System.Linq;
using NUnit.Framework;
using Swimkit.Native;

namespace Swimkit.Tests
{
    [TestFixture]
    public class PackageModelTests
    {
        static string TempFolder(string name)
        {
            string d = Path.Combine(Path.Combine(Path.GetTempPath(), "swimkit-files-" + System.Diagnostics.Process.GetCurrentProcess().Id), name);
            if (Directory.Exists(d)) Directory.Delete(d, true);
            Directory.CreateDirectory(d);
            return d;
        }

        [Test]
        public void TheTestsReadTheShippedControllersFromThePackage()
        {
            string root = TestModels.PackageRoot;
            StringAssert.Contains(TestModels.PackageName, File.ReadAllText(Path.Combine(root, "package.json")));
            foreach (string path in new[] { TestModels.ModelPath, TestModels.MotionMatchingPath })
                using (Controller c = Controller.LoadFile(path))
                    Assert.IsTrue(c.HasDomain, path + " loads by path with the domain it names beside it");
        }

        // A shipped controller reads its own domain (name.domain) when the package ships one, else its
        // swimmer's (five_link.domain, one file when both controllers share it).
        [Test]
        public void EachShippedControllerReadsItsOwnDomainElseTheSwimmers()
        {
            Assert.AreEqual("five_link", ShippedControllers.SwimmerOf("five_link_mm"));
            using (var shipped = new ShippedControllers(TestModels.ReadResource))
            {
                Assert.IsTrue(shipped.Load(ShippedControllers.MotionMatching).HasDomain);
                Assert.IsTrue(shipped.Load(ShippedControllers.DirectDistillation).HasDomain);
                foreach (string name in new[] { ShippedControllers.MotionMatching, ShippedControllers.DirectDistillation })
                    Assert.IsTrue((TestModels.ReadResource(name + ".domain") ?? TestModels.ReadResource("five_link.domain"))
                        .SequenceEqual(shipped.DomainBytes(name)), name);
            }
            byte[] own = { 1, 2, 3 }, swimmers = { 4, 5 };
            var reader = new ShippedControllers(n => n == "five_link_dd.domain" ? own : n == "five_link.domain" ? swimmers : null);
            Assert.AreSame(own, reader.DomainBytes("five_link_dd"));
            Assert.AreSame(swimmers, reader.DomainBytes("five_link_mm"));
            Assert.IsNull(new ShippedControllers(n => null).DomainBytes("five_link_mm"));
        }

        // The editor path: an ONNX file under any name finds the domain its metadata names beside it (the
        // old menu looked for <model file name>.domain and made an asset without one).
        [Test]
        public void AnOnnxFileUnderAnotherNameFindsTheDomainItNames()
        {
            byte[] model = File.ReadAllBytes(TestModels.ModelPath);
            byte[] domain = File.ReadAllBytes(TestModels.DomainPath);
            string named = ControllerFiles.DomainFileName(model);
            Assert.IsNotNull(named, "the shipped model names its domain file");
            string dir = TempFolder("renamed");
            string path = Path.Combine(dir, "my_fish.onnx");
            File.WriteAllBytes(path, model);
            File.WriteAllBytes(Path.Combine(dir, named), domain);
            Assert.AreNotEqual("my_fish.domain", named);
            ControllerBytes read = ControllerFiles.Read(path);
            Assert.IsTrue(domain.SequenceEqual(read.Domain), "the named domain's bytes");
            Assert.AreEqual(Path.Combine(dir, named), read.DomainPath);
            using (Controller c = Controller.LoadMemory(read.Model, read.Domain)) Assert.IsTrue(c.HasDomain);
        }

        [Test]
        public void AMissingDomainNamesTheFileAndAChosenOneIsTaken()
        {
            byte[] model = File.ReadAllBytes(TestModels.ModelPath);
            string named = ControllerFiles.DomainFileName(model);
            string dir = TempFolder("alone");
            string path = Path.Combine(dir, "fish.onnx");
            File.WriteAllBytes(path, model);
            var e = Assert.Throws<FileNotFoundException>(() => ControllerFiles.Read(path));
            StringAssert.Contains("'" + named + "'", e.Message);
            string elsewhere = Path.Combine(TempFolder("domains"), "any_name.bytes");
            File.Copy(TestModels.DomainPath, elsewhere);
            Assert.IsTrue(File.ReadAllBytes(elsewhere).SequenceEqual(ControllerFiles.Read(path, elsewhere).Domain));
        }

        [Test]
        public void NonConformingBytesAreRefusedWithTheRuntimesMessage()
        {
            string dir = TempFolder("bad");
            string path = Path.Combine(dir, "not_a_model.onnx");
            File.WriteAllBytes(path, new byte[] { 8, 1, 18, 3, 1, 2, 3 });
            var e = Assert.Throws<SwimkitException>(() => ControllerFiles.Read(path));
            Assert.AreNotEqual(SwkStatus.Ok, e.Status);
            // a domain of the wrong width for the model
            byte[] model = File.ReadAllBytes(TestModels.ModelPath);
            string good = Path.Combine(dir, "fish.onnx");
            File.WriteAllBytes(good, model);
            string wrong = Path.Combine(dir, "wrong.domain");
            File.WriteAllBytes(wrong, new byte[] { 0, 1, 2, 3, 4, 5, 6, 7 });
            Assert.Throws<SwimkitException>(() => ControllerFiles.Read(good, wrong));
        }
    }
}
