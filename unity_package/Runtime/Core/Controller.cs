// A loaded controller (ONNX model + optional feasible-domain data): what it is (info, capabilities,
// links, joints, metadata) and the handle worlds run it with. Takes a file path or the model's bytes;
// hands on a ControllerHandle to World.AddSwimmer. Every failure is a SwimkitException carrying the
// runtime's message.
using System;
using System.Runtime.CompilerServices;
using System.Runtime.InteropServices;
using Swimkit.Native;

namespace Swimkit
{
    /// <summary>How a controller loads (swk_controller_options without its pointers).</summary>
    public struct ControllerLoadOptions
    {
        /// <summary>ONNX Runtime intra-op threads; 0 means 1.</summary>
        public int IntraOpThreads;
        /// <summary>Load a model that names a domain without it (no projection) instead of failing.</summary>
        public bool AllowMissingDomain;
    }

    public sealed class Controller : IDisposable
    {
        readonly ControllerHandle handle;
        readonly SwkControllerInfo info;
        readonly SwkLinkShape[] links;
        readonly SwkJointDesc[] joints;

        public ControllerHandle Handle { get { return handle; } }
        public SwkControllerInfo Info { get { return info; } }
        public SwkControllerKind Kind { get { return info.kind; } }
        public SwkCapabilities Capabilities { get { return info.capabilities; } }
        public int LinkCount { get { return (int)info.link_count; } }
        public int JointCount { get { return (int)info.joint_count; } }
        public int StateDim { get { return (int)info.state_dim; } }
        public int RecurrentDim { get { return (int)info.recurrent_dim; } }
        public float ControlRateHz { get { return info.control_rate_hz; } }
        public float NominalSpeed { get { return info.nominal_speed; } }

        /// <summary>The speed asked of a model that states no nominal speed (m/s).</summary>
        public const float DefaultPace = 0.3f;

        /// <summary>The speed to ask of this controller: requested when above 0, else its nominal speed
        /// (the pace its training data swam at; DefaultPace when the model states none).</summary>
        public float Pace(float requested)
        {
            if (requested > 0f) return requested;
            return NominalSpeed > 0f ? NominalSpeed : DefaultPace;
        }
        public bool HasDomain { get { return info.has_domain != 0; } }
        /// <summary>One capsule per link, in its link frame (copies: the controller's own stay intact).</summary>
        public SwkLinkShape[] Links { get { return (SwkLinkShape[])links.Clone(); } }
        public SwkJointDesc[] Joints { get { return (SwkJointDesc[])joints.Clone(); } }

        public bool Has(SwkCapabilities capability) { return (info.capabilities & capability) == capability; }

        Controller(ControllerHandle handle)
        {
            this.handle = handle;
            SwimkitLibrary.Check(NativeMethods.swk_controller_get_info(handle, out info), "swk_controller_get_info");
            UIntPtr n;
            SwimkitLibrary.Check(NativeMethods.swk_controller_get_links(handle, null, UIntPtr.Zero, out n), "swk_controller_get_links");
            links = new SwkLinkShape[(int)n];
            SwimkitLibrary.Check(NativeMethods.swk_controller_get_links(handle, links, n, out n), "swk_controller_get_links");
            SwimkitLibrary.Check(NativeMethods.swk_controller_get_joints(handle, null, UIntPtr.Zero, out n), "swk_controller_get_joints");
            joints = new SwkJointDesc[(int)n];
            SwimkitLibrary.Check(NativeMethods.swk_controller_get_joints(handle, joints, n, out n), "swk_controller_get_joints");
        }

        static SwkControllerOptions NativeOptions(ControllerLoadOptions options)
        {
            var o = new SwkControllerOptions();
            o.intra_op_threads = options.IntraOpThreads;
            o.allow_missing_domain = options.AllowMissingDomain ? 1 : 0;
            return o;
        }

        /// <summary>Loads a model file; a domain the model names is read from the model's folder.</summary>
        public static Controller LoadFile(string path, ControllerLoadOptions options = default(ControllerLoadOptions))
        {
            if (path == null) throw new ArgumentNullException("path");
            SwimkitLibrary.Initialize();
            return LoadFileLoaded(path, options);
        }

        // Compiled after SwimkitLibrary.Initialize (see there).
        [MethodImpl(MethodImplOptions.NoInlining)]
        static Controller LoadFileLoaded(string path, ControllerLoadOptions options)
        {
            // The runtime finds the domain sidecar by the last '/', which Windows paths also accept.
            var o = NativeOptions(options);
            ControllerHandle h;
            SwimkitLibrary.Check(NativeMethods.swk_controller_load_file(Utf8.Terminated(path.Replace('\\', '/')), ref o, out h),
                                 "swk_controller_load_file");
            return new Controller(h);
        }

        /// <summary>Loads a model from its bytes, with its domain's bytes (or null for none).</summary>
        public static Controller LoadMemory(byte[] model, byte[] domain, ControllerLoadOptions options = default(ControllerLoadOptions))
        {
            if (model == null) throw new ArgumentNullException("model");
            SwimkitLibrary.Initialize();
            return LoadMemoryLoaded(model, domain, options);
        }

        [MethodImpl(MethodImplOptions.NoInlining)]
        static Controller LoadMemoryLoaded(byte[] model, byte[] domain, ControllerLoadOptions options)
        {
            var o = NativeOptions(options);
            GCHandle pin = default(GCHandle);
            ControllerHandle h;
            try
            {
                if (domain != null)
                {
                    pin = GCHandle.Alloc(domain, GCHandleType.Pinned);
                    o.domain_data = pin.AddrOfPinnedObject();
                    o.domain_size = (UIntPtr)domain.Length;
                }
                SwimkitLibrary.Check(NativeMethods.swk_controller_load_memory(model, (UIntPtr)model.Length, ref o, out h),
                                     "swk_controller_load_memory");
            }
            finally
            {
                if (pin.IsAllocated) pin.Free();
            }
            return new Controller(h);
        }

        /// <summary>A metadata value (e.g. "swimkit.swimmer"), or null when the model has no such key.</summary>
        public string GetMetadata(string key)
        {
            if (key == null) throw new ArgumentNullException("key");
            byte[] k = Utf8.Terminated(key);
            UIntPtr needed;
            SwkStatus s = NativeMethods.swk_controller_get_metadata(handle, k, null, UIntPtr.Zero, out needed);
            if (s == SwkStatus.NotFound) return null;
            SwimkitLibrary.Check(s, "swk_controller_get_metadata");
            var buffer = new byte[(int)needed];
            SwimkitLibrary.Check(NativeMethods.swk_controller_get_metadata(handle, k, buffer, needed, out needed),
                                 "swk_controller_get_metadata");
            return Utf8.FromBuffer(buffer);
        }

        /// <summary>Releases the controller; worlds that still run it keep it until they are released.</summary>
        public void Dispose() { handle.Dispose(); }
    }
}
