// Assets > Create > swimkit > Controller from ONNX file: reads an .onnx file and the domain sidecar
// beside it (same name, .domain; none if absent) into a new ControllerAsset next to the selection.
// Also loads the native libraries in the order SwimkitLibrary states whenever the editor reloads scripts
// (NativeSupport: never throws where no plugin loads).
using System.IO;
using UnityEditor;
using Swimkit.Components;
using Swimkit.Native;

namespace Swimkit.Editor
{
    public static class ControllerAssetMenu
    {
        // On every script reload; where no plugin loads (an editor platform the package ships none for) it
        // says so once and returns, never throws.
        [InitializeOnLoadMethod]
        static void LoadNativeLibraries() { NativeSupport.Available(); }

        [MenuItem("Assets/Create/swimkit/Controller from ONNX file")]
        static void Create()
        {
            string onnx = EditorUtility.OpenFilePanel("swimkit controller", "", "onnx");
            if (string.IsNullOrEmpty(onnx)) return;
            string domain = Path.ChangeExtension(onnx, ".domain");
            string problem;
            if (!SwimkitLibrary.TryInitialize(out problem))
            {
                EditorUtility.DisplayDialog("swimkit", problem, "OK");
                return;
            }
            ControllerAsset asset = ControllerAsset.FromBytes(File.ReadAllBytes(onnx), File.Exists(domain) ? File.ReadAllBytes(domain) : null);
            try
            {
                var c = asset.Controller;   // load once: a bad model fails here, with the runtime's message
            }
            catch (SwimkitException e)
            {
                EditorUtility.DisplayDialog("swimkit", onnx + ": " + e.Message, "OK");
                return;
            }
            string path = AssetDatabase.GenerateUniqueAssetPath("Assets/" + Path.GetFileNameWithoutExtension(onnx) + ".asset");
            AssetDatabase.CreateAsset(asset, path);
            AssetDatabase.SaveAssets();
        }
    }
}
