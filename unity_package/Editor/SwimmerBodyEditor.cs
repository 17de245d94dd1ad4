// Inspector of SwimmerBody: the default fields plus "Guess bones from chain", which walks the chain
// from Chain Root (at each bone, the child with the most descendants), then lets BoneChainGuess spread
// the controller's links over it and pick each bone's axis.
using System.Collections.Generic;
using UnityEditor;
using UnityEngine;
using Swimkit.Components;

namespace Swimkit.Editor
{
    [CustomEditor(typeof(SwimmerBody))]
    public sealed class SwimmerBodyEditor : UnityEditor.Editor
    {
        public override void OnInspectorGUI()
        {
            DrawDefaultInspector();
            var body = (SwimmerBody)target;
            if (!GUILayout.Button("Guess bones from chain")) return;
            if (body.ChainRoot == null || body.ControllerAsset == null || !body.ControllerAsset.HasModel)
            {
                EditorUtility.DisplayDialog("swimkit", "Set Chain Root and a controller asset with a model first.", "OK");
                return;
            }
            List<Transform> chain = Walk(body.ChainRoot);
            int links = body.ControllerAsset.Controller.LinkCount;
            try
            {
                int[] idx = BoneChainGuess.Indices(links, chain.Count);
                var childLocal = new float[3 * (chain.Count - 1)];
                for (int i = 0; i + 1 < chain.Count; i++)
                {
                    Vector3 p = chain[i + 1].localPosition;
                    childLocal[3 * i] = p.x;
                    childLocal[3 * i + 1] = p.y;
                    childLocal[3 * i + 2] = p.z;
                }
                BoneAxis[] axes = BoneChainGuess.Axes(idx, childLocal);
                var bindings = new BoneBinding[links];
                for (int k = 0; k < links; k++) bindings[k] = new BoneBinding { bone = chain[idx[k]], axis = axes[k] };
                Undo.RecordObject(body, "Guess swimkit bones");
                body.Bones = bindings;
                EditorUtility.SetDirty(body);
            }
            catch (System.ArgumentException e)
            {
                EditorUtility.DisplayDialog("swimkit", e.Message, "OK");
            }
        }

        static int Descendants(Transform t)
        {
            int n = t.childCount;
            for (int i = 0; i < t.childCount; i++) n += Descendants(t.GetChild(i));
            return n;
        }

        static List<Transform> Walk(Transform root)
        {
            var chain = new List<Transform> { root };
            Transform t = root;
            while (t.childCount > 0)
            {
                Transform next = t.GetChild(0);
                for (int i = 1; i < t.childCount; i++)
                    if (Descendants(t.GetChild(i)) > Descendants(next)) next = t.GetChild(i);
                chain.Add(next);
                t = next;
            }
            return chain;
        }
    }
}
