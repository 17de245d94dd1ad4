// A controller as a project asset: the ONNX model and its feasible domain, loaded into one shared
// runtime Controller the first time a swimmer asks for it. Either two TextAssets (an .onnx renamed
// .bytes and its domain as .bytes: what the package's shipped assets, five_link_mm.asset and
// five_link_dd.asset in Resources/Swimkit/Controllers, hold), or bytes stored in the asset itself
// (Assets > Create > swimkit > Controller from ONNX file, which reads any conforming .onnx and the domain
// it names; or FromBytes at run time). The TextAssets win when set.
using UnityEngine;

namespace Swimkit.Components
{
    [CreateAssetMenu(menuName = "swimkit/Controller asset (from .bytes files)", fileName = "Controller")]
    public sealed class ControllerAsset : ScriptableObject
    {
        [Tooltip("The ONNX model, imported as a TextAsset (rename model.onnx to model.onnx.bytes), or none when the bytes are stored in this asset")]
        [SerializeField] TextAsset modelFile;
        [Tooltip("Its feasible-domain file as a TextAsset (.domain renamed .domain.bytes)")]
        [SerializeField] TextAsset domainFile;
        [SerializeField, HideInInspector] byte[] model;
        [SerializeField, HideInInspector] byte[] domain;
        [Tooltip("ONNX Runtime intra-op threads (0: one)")]
        [SerializeField] int intraOpThreads;
        [Tooltip("Load a model whose domain is missing without projection instead of failing")]
        [SerializeField] bool allowMissingDomain;

        /// <summary>five_link's motion-matching network, steered by the designer's desired trajectory (goal,
        /// path or direction at a pace).</summary>
        public const string ShippedMotionMatching = "five_link_mm";
        /// <summary>five_link's direct-distillation controller (an LSTM that knows only a target direction).</summary>
        public const string ShippedDirectDistillation = "five_link_dd";
        /// <summary>Resources/Swimkit/Controllers/default.txt: the name of the default shipped controller,
        /// the one of the two that scores best in swimkit's body evaluation (written by make unity-plugin).</summary>
        public const string DefaultNameResource = "Swimkit/Controllers/default";

        Controller loaded;

        byte[] ModelBytes { get { return modelFile != null ? modelFile.bytes : model; } }
        byte[] DomainBytes { get { return domainFile != null ? domainFile.bytes : domain; } }

        public bool HasModel { get { byte[] m = ModelBytes; return m != null && m.Length > 0; } }
        public int ModelSize { get { byte[] m = ModelBytes; return m == null ? 0 : m.Length; } }
        public int DomainSize { get { byte[] d = DomainBytes; return d == null ? 0 : d.Length; } }

        /// <summary>Sets the bytes (editor import or run-time creation); a loaded controller is dropped.</summary>
        public void SetBytes(byte[] modelBytes, byte[] domainBytes)
        {
            modelFile = null;
            domainFile = null;
            model = modelBytes;
            domain = domainBytes != null && domainBytes.Length > 0 ? domainBytes : null;
            Release();
        }

        public static ControllerAsset FromBytes(byte[] modelBytes, byte[] domainBytes)
        {
            var asset = CreateInstance<ControllerAsset>();
            asset.SetBytes(modelBytes, domainBytes);
            return asset;
        }

        /// <summary>The name of the default shipped controller (ShippedMotionMatching or ShippedDirectDistillation).</summary>
        public static string ShippedDefault()
        {
            var t = Resources.Load<TextAsset>(DefaultNameResource);
            if (t == null) throw new System.IO.FileNotFoundException("no Resources/" + DefaultNameResource + ".txt");
            return t.text.Trim();
        }

        /// <summary>A shipped controller asset in Resources/Swimkit/Controllers (five_link_mm.asset,
        /// five_link_dd.asset): ShippedMotionMatching or ShippedDirectDistillation; the default
        /// (ShippedDefault) when name is null. The same asset the components' fields default to.</summary>
        public static ControllerAsset Shipped(string name = null)
        {
            if (string.IsNullOrEmpty(name)) name = ShippedDefault();
            var asset = Resources.Load<ControllerAsset>("Swimkit/Controllers/" + name);
            if (asset != null && asset.HasModel) return asset;
            // no .asset (a project that deleted it): the same bytes through Core's reader
            string path = "Swimkit/Controllers/" + name;
            var m = Resources.Load<TextAsset>(path + ".onnx");
            if (m == null) throw new System.IO.FileNotFoundException("no shipped controller at Resources/" + path + ".onnx.bytes");
            return FromBytes(m.bytes, ShippedSet.DomainBytes(name));
        }

        static ShippedControllers shipped;

        /// <summary>The package's shipped controllers, read from Resources and loaded once (Core's
        /// ShippedControllers).</summary>
        public static ShippedControllers ShippedSet
        {
            get
            {
                if (shipped == null)
                    shipped = new ShippedControllers(resource =>
                    {
                        var t = Resources.Load<TextAsset>("Swimkit/Controllers/" + resource);
                        return t != null ? t.bytes : null;
                    });
                return shipped;
            }
        }

        /// <summary>What a component with this asset field runs: the asset's controller, or (no asset, or
        /// one holding no model) the shipped default, with a warning once per owner; a clear
        /// InvalidOperationException when the package's controllers are missing.</summary>
        public static Controller ControllerFor(ControllerAsset asset, Object owner)
        {
            Controller assigned = asset != null && asset.HasModel ? asset.Controller : null;
            string who = owner == null ? "a swimkit component" : owner.name + " (" + owner.GetType().Name + ")";
            return ShippedSet.Resolve(assigned, who, Debug.LogWarning);
        }

        /// <summary>The runtime controller, loaded once and shared by every world.</summary>
        public Controller Controller
        {
            get
            {
                if (loaded == null)
                {
                    if (!HasModel) throw new System.InvalidOperationException("controller asset '" + name + "' holds no model");
                    var o = new ControllerLoadOptions { IntraOpThreads = intraOpThreads, AllowMissingDomain = allowMissingDomain };
                    loaded = Controller.LoadMemory(ModelBytes, DomainBytes, o);
                }
                return loaded;
            }
        }

        void Release()
        {
            if (loaded != null) loaded.Dispose();
            loaded = null;
        }

        void OnDisable() { Release(); }
    }
}
