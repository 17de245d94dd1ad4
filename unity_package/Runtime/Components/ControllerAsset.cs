// A controller as a project asset: the ONNX model's bytes and its feasible-domain bytes, loaded into
// one shared runtime Controller the first time a swimmer asks for it. Created in the editor from an
// .onnx file (Assets > Create > swimkit > Controller from ONNX file) or at run time with FromBytes.
using UnityEngine;

namespace Swimkit.Components
{
    [CreateAssetMenu(menuName = "swimkit/Controller asset (empty)", fileName = "Controller")]
    public sealed class ControllerAsset : ScriptableObject
    {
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

        public bool HasModel { get { return model != null && model.Length > 0; } }
        public int ModelSize { get { return model == null ? 0 : model.Length; } }
        public int DomainSize { get { return domain == null ? 0 : domain.Length; } }

        /// <summary>Sets the bytes (editor import or run-time creation); a loaded controller is dropped.</summary>
        public void SetBytes(byte[] modelBytes, byte[] domainBytes)
        {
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

        /// <summary>A shipped controller in Resources/Swimkit/Controllers: ShippedMotionMatching or
        /// ShippedDirectDistillation; the default (ShippedDefault) when name is null.</summary>
        public static ControllerAsset Shipped(string name = null)
        {
            string path = "Swimkit/Controllers/" + (string.IsNullOrEmpty(name) ? ShippedDefault() : name);
            var m = Resources.Load<TextAsset>(path + ".onnx");
            if (m == null) throw new System.IO.FileNotFoundException("no shipped controller at Resources/" + path + ".onnx.bytes");
            var d = Resources.Load<TextAsset>(path + ".domain");
            return FromBytes(m.bytes, d != null ? d.bytes : null);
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
                    loaded = Controller.LoadMemory(model, domain, o);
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
