// A fish body generated from a controller's links, so samples need no art: one bone per link at its
// rest frame (bones parented along the joints), a skinned tube around each link's capsule (wider than
// tall), each ring weighted to its link and the first ring of a child link shared with its parent.
// Hands on a GameObject with a SkinnedMeshRenderer and a SwimmerBody whose bindings map link k to
// bone k along +X (the plane's forward; its Model Forward is +X), for a SwimWorld in TopDown view.
using System.Collections.Generic;
using UnityEngine;
using Swimkit.Native;

namespace Swimkit.Components
{
    public static class ProceduralFish
    {
        const int RingSides = 10;
        const int RingsPerLink = 4;

        public static GameObject Build(ControllerAsset asset, Material material, float metresToUnits = 1f)
        {
            Controller c = asset.Controller;
            SwkLinkShape[] links = c.Links;
            SwkJointDesc[] joints = c.Joints;
            var root = new GameObject("Procedural fish");
            var bones = new Transform[links.Length];
            bones[0] = new GameObject("link0").transform;
            bones[0].SetParent(root.transform, false);
            foreach (SwkJointDesc j in joints)
            {
                bones[j.child] = new GameObject("link" + j.child).transform;
                bones[j.child].SetParent(bones[j.parent], false);
                bones[j.child].localPosition = new Vector3(j.anchor_x, 0f, j.anchor_y) * metresToUnits;
            }

            var vertices = new List<Vector3>();
            var weights = new List<BoneWeight>();
            var triangles = new List<int>();
            var parentOf = new int[links.Length];
            foreach (SwkJointDesc j in joints) parentOf[j.child] = j.parent;
            for (int k = 0; k < links.Length; k++)
            {
                SwkLinkShape s = links[k];
                for (int r = 0; r < RingsPerLink; r++)
                {
                    float t = r / (float)(RingsPerLink - 1);
                    // Round the fish's nose and tail: thinner toward the first and last link's free ends.
                    float taper = (k == 0 && r == 0) || (k == links.Length - 1 && r == RingsPerLink - 1) ? 0.35f : 1f;
                    Vector3 centre = root.transform.InverseTransformPoint(bones[k].TransformPoint(
                        new Vector3(Mathf.Lerp(s.p0x, s.p1x, t), 0f, Mathf.Lerp(s.p0y, s.p1y, t)) * metresToUnits));
                    float radius = s.radius * metresToUnits * taper;
                    int ring = vertices.Count;
                    for (int a = 0; a < RingSides; a++)
                    {
                        float phi = 2f * Mathf.PI * a / RingSides;
                        vertices.Add(centre + new Vector3(0f, 0.8f * radius * Mathf.Sin(phi), radius * Mathf.Cos(phi)));
                        var w = new BoneWeight { boneIndex0 = k, weight0 = 1f };
                        if (k > 0 && r == 0) { w.boneIndex1 = parentOf[k]; w.weight0 = 0.5f; w.weight1 = 0.5f; }
                        weights.Add(w);
                    }
                    if (vertices.Count > RingSides)
                        for (int a = 0; a < RingSides; a++)
                        {
                            int b = (a + 1) % RingSides, prev = ring - RingSides;
                            triangles.AddRange(new[] { prev + a, ring + a, ring + b, prev + a, ring + b, prev + b });
                        }
                }
            }

            var mesh = new Mesh { name = "procedural fish" };
            mesh.SetVertices(vertices);
            mesh.SetTriangles(triangles, 0);
            mesh.boneWeights = weights.ToArray();
            var bind = new Matrix4x4[bones.Length];
            for (int k = 0; k < bones.Length; k++) bind[k] = bones[k].worldToLocalMatrix * root.transform.localToWorldMatrix;
            mesh.bindposes = bind;
            mesh.RecalculateNormals();
            mesh.RecalculateBounds();

            var skin = root.AddComponent<SkinnedMeshRenderer>();
            skin.sharedMesh = mesh;
            skin.bones = bones;
            skin.rootBone = bones[0];
            skin.sharedMaterial = material;
            skin.updateWhenOffscreen = true;

            SwimmerBody body = root.AddComponent<SwimmerBody>();
            body.ControllerAsset = asset;
            body.ModelForward = BoneAxis.PositiveX;   // built along +X
            var bindings = new BoneBinding[bones.Length];
            for (int k = 0; k < bones.Length; k++) bindings[k] = new BoneBinding { bone = bones[k], axis = BoneAxis.PositiveX };
            body.Bones = bindings;
            return root;
        }

        /// <summary>A lit material from the pipeline's default shader, tinted.</summary>
        public static Material DefaultMaterial(Color color)
        {
            Shader shader = Shader.Find("Universal Render Pipeline/Lit");
            if (shader == null) shader = Shader.Find("Standard");
            return new Material(shader) { color = color };
        }
    }
}
