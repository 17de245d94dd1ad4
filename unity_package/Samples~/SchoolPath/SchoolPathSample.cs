// Sample: add to an empty GameObject in an empty scene and press Play. Spawns a school of procedural
// fish that follows a looping path around two circle obstacles between two walls. The fish run the
// package's lead controller (five_link motion matching); tick Direct Distillation to compare.
using UnityEngine;
using Swimkit.Components;

namespace Swimkit.Samples
{
    public sealed class SchoolPathSample : MonoBehaviour
    {
        [SerializeField, Range(1, 1000)] int count = 60;
        [Tooltip("Run five_link's direct-distillation controller instead of its motion-matching one")]
        [SerializeField] bool directDistillation;

        void Start()
        {
            if (!NativeSupport.Available()) return;   // no plugin for this platform: said once
            SwimWorld world = SwimWorld.FindOrCreate();
            ControllerAsset controller = ControllerAsset.Shipped(
                directDistillation ? ControllerAsset.ShippedDirectDistillation : ControllerAsset.ShippedMotionMatching);
            var path = new GameObject("Path").AddComponent<SwimPath>();
            path.SetWaypoints(new[] { new Vector3(-6f, 0f, -3f), new Vector3(6f, 0f, -3f), new Vector3(6f, 0f, 3f), new Vector3(-6f, 0f, 3f) }, true);
            foreach (Vector3 c in new[] { new Vector3(0f, 0f, -3f), new Vector3(0f, 0f, 3f) })
            {
                var o = new GameObject("Circle");
                o.transform.position = c;
                o.AddComponent<CircleObstacle>();
            }
            foreach (float z in new[] { -6f, 6f })
            {
                var w = new GameObject("Wall");
                w.transform.SetPositionAndRotation(new Vector3(0f, 0f, z), Quaternion.LookRotation(new Vector3(0f, 0f, -Mathf.Sign(z))));
                w.AddComponent<WallObstacle>();
            }
            GameObject prefab = ProceduralFish.Build(controller, ProceduralFish.DefaultMaterial(new Color(0.3f, 0.6f, 1f)));
            prefab.SetActive(false);
            var schoolObject = new GameObject("School");
            schoolObject.SetActive(false);
            SwimSchool school = schoolObject.AddComponent<SwimSchool>();
            school.Configure(world, controller, prefab, count, path);
            schoolObject.SetActive(true);
            SwimWorld.TopDownCamera(14f);
        }
    }
}
