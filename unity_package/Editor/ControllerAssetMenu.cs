// Assets > Create > swimkit > Controller from ONNX file: reads any .onnx file that conforms to swimkit's
// contract and the domain file it names (Core's ControllerFiles: beside the model, else the user picks
// it), checks that the pair loads, and stores both in a new ControllerAsset in the selected folder.
// Also loads the native libraries in the order SwimkitLibrary states whenever the editor reloads scripts
// (NativeSupport: never throws where no plugin loads).
using System.IO;
using UnityEditor;
using Swimkit.Components;
using Swimkit.Native;
using Swimkit;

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
            string onnx = EditorUtility.OpenFilePanel("swimkit controller (ONNX, swimkit contract)", "", "onnx");
            if (string.IsNullOrEmpty(onnx)) return;
            string problem;
            if (!SwimkitLibrary.TryInitialize(out problem))
            {
                EditorUtility.DisplayDialog("swimkit", problem, "OK");
                return;
            }
            ControllerBytes files;
            try
            {
                try
                {
                    files = ControllerFiles.Read(onnx);   // the domain the model names, beside it
                }
                catch (FileNotFoundException e)
                {
                    // not beside it: the user picks the domain file wherever it is
                    string domain = EditorUtility.OpenFilePanel(e.Message, Path.GetDirectoryName(onnx), "");
                    if (string.IsNullOrEmpty(domain)) return;
                    files = ControllerFiles.Read(onnx, domain);
                }
            }
            catch (SwimkitException e)
            {
                EditorUtility.DisplayDialog("swimkit", onnx + ": " + e.Message, "OK");
                return;
            }
            ControllerAsset asset = ControllerAsset.FromBytes(files.Model, files.Domain);
            string folder = SelectedFolder();
            string path = AssetDatabase.GenerateUniqueAssetPath(folder + "/" + Path.GetFileNameWithoutExtension(onnx) + ".asset");
            AssetDatabase.CreateAsset(asset, path);
            AssetDatabase.SaveAssets();
            Selection.activeObject = asset;
        }

        // The folder selected in the Project window (a selected asset's folder), else Assets.
        static string SelectedFolder()
        {
            string p = Selection.activeObject != null ? AssetDatabase.GetAssetPath(Selection.activeObject) : null;
            if (string.IsNullOrEmpty(p) || !p.StartsWith("Assets")) return "Assets";
            return AssetDatabase.IsValidFolder(p) ? p : Path.GetDirectoryName(p).Replace('\\', '/');
        }
    }
}
