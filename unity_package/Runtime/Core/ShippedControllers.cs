// The controllers the package ships (Runtime/Resources/Swimkit/Controllers): five_link_mm and
// five_link_dd as model bytes, their domains (each its own, five_link_dd.domain, or the swimmer's one
// five_link.domain when both share it), and default.txt naming the default. Reads them through a
// function from a resource name ("default", "five_link_dd.onnx", "five_link_dd.domain") to its bytes
// (Unity: Resources.Load<TextAsset>; tests: the folder's files), loads each once, and resolves what a
// component with no controller asset runs: the shipped default, said once per component, or a clear
// error when the package's controllers are missing.
using System;
using System.Collections.Generic;
using System.Text;

namespace Swimkit
{
    public sealed class ShippedControllers : IDisposable
    {
        /// <summary>five_link's motion-matching controller.</summary>
        public const string MotionMatching = "five_link_mm";
        /// <summary>five_link's direct-distillation controller.</summary>
        public const string DirectDistillation = "five_link_dd";
        /// <summary>The resource (default.txt) that names the default.</summary>
        public const string DefaultResource = "default";
        /// <summary>Where they are, for messages.</summary>
        public const string Folder = "Runtime/Resources/Swimkit/Controllers";

        readonly Func<string, byte[]> read;
        readonly Dictionary<string, Controller> loaded = new Dictionary<string, Controller>();
        readonly HashSet<string> warned = new HashSet<string>();

        /// <param name="read">Resource name to its bytes, or null when there is none.</param>
        public ShippedControllers(Func<string, byte[]> read)
        {
            if (read == null) throw new ArgumentNullException("read");
            this.read = read;
        }

        /// <summary>The default's name (default.txt), or null when the package has none.</summary>
        public string DefaultName
        {
            get
            {
                byte[] t = read(DefaultResource);
                if (t == null) return null;
                string name = Encoding.UTF8.GetString(t).Trim().TrimStart('\uFEFF');
                return name.Length > 0 ? name : null;
            }
        }

        /// <summary>A shipped controller by name (the default when null), loaded once.</summary>
        public Controller Load(string name = null)
        {
            if (string.IsNullOrEmpty(name)) name = DefaultName;
            if (name == null)
                throw new InvalidOperationException("the package's shipped controllers are missing: no " + Folder + "/default.txt");
            Controller c;
            if (loaded.TryGetValue(name, out c)) return c;
            byte[] model = read(name + ".onnx");
            if (model == null)
                throw new InvalidOperationException("no shipped controller '" + name + "': " + Folder + "/" + name + ".onnx.bytes is missing");
            c = Controller.LoadMemory(model, DomainBytes(name));
            loaded[name] = c;
            return c;
        }

        /// <summary>The swimmer a shipped controller drives: its name up to the last '_' (five_link_dd: five_link).</summary>
        public static string SwimmerOf(string name)
        {
            int cut = name.LastIndexOf('_');
            return cut > 0 ? name.Substring(0, cut) : name;
        }

        /// <summary>A shipped controller's domain: its own (name.domain) when it has one, else the one its
        /// swimmer's controllers share (SwimmerOf(name).domain: one file per swimmer, not per controller).</summary>
        public byte[] DomainBytes(string name)
        {
            return read(name + ".domain") ?? read(SwimmerOf(name) + ".domain");
        }

        /// <summary>What a component runs: assigned when it has one; otherwise the shipped default, with
        /// warn told once per owner that it uses it. Without shipped controllers: InvalidOperationException
        /// naming the owner and what to set, never a NullReferenceException.</summary>
        public Controller Resolve(Controller assigned, string owner, Action<string> warn)
        {
            if (assigned != null) return assigned;
            string name;
            Controller c;
            try
            {
                name = DefaultName;
                c = Load(name);
            }
            catch (InvalidOperationException e)
            {
                throw new InvalidOperationException(owner + " has no controller asset, and " + e.Message +
                                                    ": set its Controller to a controller asset");
            }
            if (warned.Add(owner ?? "") && warn != null)
                warn(owner + " has no controller asset: it runs the shipped default, " + name + " (" + Folder + ")");
            return c;
        }

        /// <summary>Releases every controller loaded here.</summary>
        public void Dispose()
        {
            foreach (Controller c in loaded.Values) c.Dispose();
            loaded.Clear();
        }
    }
}
