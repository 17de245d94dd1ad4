// Sample: add to an empty GameObject in an empty scene and press Play, then click: the fish swims to
// the clicked point of the floor plane (y = 0).
using UnityEngine;
using Swimkit.Components;

namespace Swimkit.Samples
{
    public sealed class ClickGoalSample : MonoBehaviour
    {
        SwimmerBody fish;
        Camera cam;

        void Start()
        {
            if (!NativeSupport.Available()) return;   // no plugin for this platform: said once
            SwimWorld.FindOrCreate();
            fish = ProceduralFish.Build(ControllerAsset.Shipped(), ProceduralFish.DefaultMaterial(new Color(0.9f, 0.3f, 0.4f))).GetComponent<SwimmerBody>();
            cam = SwimWorld.TopDownCamera(8f);
        }

        void Update()
        {
            if (fish == null || fish.Swimmer == null || !Input.GetMouseButtonDown(0)) return;
            Ray ray = cam.ScreenPointToRay(Input.mousePosition);
            float enter;
            if (new Plane(Vector3.up, Vector3.zero).Raycast(ray, out enter)) fish.SetGoal(ray.GetPoint(enter));
        }
    }
}
