// Sample: add to an empty GameObject in an empty scene and press Play, then click: the fish swims to
// the clicked point of the floor plane (y = 0). Reads the mouse through the Input System package when
// the project uses it (ENABLE_INPUT_SYSTEM: "Active Input Handling" is "Input System Package" or
// "Both"), else through the legacy Input class, which throws under the Input System alone.
using UnityEngine;
#if ENABLE_INPUT_SYSTEM
using UnityEngine.InputSystem;
#endif
using Swimkit.Components;

namespace Swimkit.Samples
{
    public sealed class ClickGoalSample : MonoBehaviour
    {
        [Tooltip("None: the package's shipped default controller asset")]
        public ControllerAsset controller;
        SwimmerBody fish;
        Camera cam;

        void Start()
        {
            if (!NativeSupport.Available()) return;   // no plugin for this platform: said once
            SwimWorld.FindOrCreate();
            ControllerAsset asset = controller != null ? controller : ControllerAsset.Shipped();
            fish = ProceduralFish.Build(asset, ProceduralFish.DefaultMaterial(new Color(0.9f, 0.3f, 0.4f))).GetComponent<SwimmerBody>();
            cam = SwimWorld.TopDownCamera(8f);
        }

        // The pointer's screen position when the left button went down this frame.
        static bool Clicked(out Vector3 screen)
        {
#if ENABLE_INPUT_SYSTEM
            Mouse mouse = Mouse.current;
            screen = mouse != null ? (Vector3)mouse.position.ReadValue() : default(Vector3);
            return mouse != null && mouse.leftButton.wasPressedThisFrame;
#else
            screen = Input.mousePosition;
            return Input.GetMouseButtonDown(0);
#endif
        }

        void Update()
        {
            Vector3 screen;
            if (fish == null || fish.Swimmer == null || !Clicked(out screen)) return;
            Ray ray = cam.ScreenPointToRay(screen);
            float enter;
            if (new Plane(Vector3.up, Vector3.zero).Raycast(ray, out enter)) fish.SetGoal(ray.GetPoint(enter));
        }
    }
}
