// A controller's files: an ONNX model that conforms to swimkit's contract, and the feasible-domain file it
// names in its metadata (swimkit.domain_file; the runtime looks for that name beside the model). Used by
// the editor's "Controller from ONNX file" (any model, under any file name: the domain is found by the
// name the model gives, not by the model's own file name) and by the package's tests, which write the
// shipped controllers' bytes out as files to load them by path.
using System;
using System.IO;

namespace Swimkit
{
    /// <summary>A model's bytes and its domain's bytes (null when the model names none), checked to load together.</summary>
    public sealed class ControllerBytes
    {
        public readonly byte[] Model;
        public readonly byte[] Domain;
        /// <summary>Where the domain was read from (null without one).</summary>
        public readonly string DomainPath;

        public ControllerBytes(byte[] model, byte[] domain, string domainPath)
        {
            Model = model;
            Domain = domain;
            DomainPath = domainPath;
        }
    }

    public static class ControllerFiles
    {
        /// <summary>The metadata key by which a model names its domain file.</summary>
        public const string DomainFileKey = "swimkit.domain_file";

        /// <summary>The domain file name the model names, or null when it names none. Throws SwimkitException
        /// (with the runtime's message) when the bytes are not a conforming controller.</summary>
        public static string DomainFileName(byte[] model)
        {
            if (model == null) throw new ArgumentNullException("model");
            using (Controller c = Controller.LoadMemory(model, null, new ControllerLoadOptions { AllowMissingDomain = true }))
            {
                string name = c.GetMetadata(DomainFileKey);
                return string.IsNullOrEmpty(name) ? null : name;
            }
        }

        /// <summary>Reads an ONNX file and its domain: domainPath when given, else the file the model names,
        /// beside the model. The pair is loaded once to check it. FileNotFoundException (naming the file the
        /// model asks for) when that domain is not there; SwimkitException when the runtime refuses either.</summary>
        public static ControllerBytes Read(string modelPath, string domainPath = null)
        {
            if (modelPath == null) throw new ArgumentNullException("modelPath");
            byte[] model = File.ReadAllBytes(modelPath);
            string named = DomainFileName(model);
            if (string.IsNullOrEmpty(domainPath) && named != null)
                domainPath = Path.Combine(Path.GetDirectoryName(Path.GetFullPath(modelPath)), named);
            byte[] domain = null;
            if (!string.IsNullOrEmpty(domainPath))
            {
                if (!File.Exists(domainPath))
                    throw new FileNotFoundException(Path.GetFileName(modelPath) + " names its domain file '" + named +
                                                    "', which is not beside it: choose the domain file", domainPath);
                domain = File.ReadAllBytes(domainPath);
            }
            using (Controller.LoadMemory(model, domain)) { }
            return new ControllerBytes(model, domain, domain == null ? null : domainPath);
        }

        /// <summary>Writes model bytes as folder/fileName and the domain beside it under the name the model
        /// gives it, so that Controller.LoadFile finds it; returns the model's path.</summary>
        public static string Write(byte[] model, byte[] domain, string folder, string fileName)
        {
            Directory.CreateDirectory(folder);
            string path = Path.Combine(folder, fileName);
            File.WriteAllBytes(path, model);
            string named = DomainFileName(model);
            if (named != null && domain != null) File.WriteAllBytes(Path.Combine(folder, named), domain);
            return path;
        }
    }
}
