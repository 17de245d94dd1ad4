// Sample: add to an empty GameObject in an empty scene and press Play. Builds a procedural fish from
// the package's shipped controller and moves its goal around a circle every few seconds.
using UnityEngine;
using Swimkit.Components;

namespace Swimkit.Samples
{
    public sealed class ProceduralFishSample : MonoBehaviour
    {
        [SerializeField] float goalRadius = 2f;
        [SerializeField] float secondsPerGoal = 4f;

        SwimmerBody fish;
        float nextGoal;
        int goalIndex;

        void Start()
        {
            if (!NativeSupport.Available()) return;   // no plugin for this platform: said once
            SwimWorld.FindOrCreate();
            fish = ProceduralFish.Build(ControllerAsset.Shipped(), ProceduralFish.DefaultMaterial(new Color(1f, 0.55f, 0.1f))).GetComponent<SwimmerBody>();
            SwimWorld.TopDownCamera(goalRadius * 3f);
        }

        void Update()
        {
            if (fish == null || fish.Swimmer == null || Time.time < nextGoal) return;
            float a = goalIndex++ * 2.4f;
            fish.SetGoal(new Vector3(goalRadius * Mathf.Cos(a), 0f, goalRadius * Mathf.Sin(a)));
            nextGoal = Time.time + secondsPerGoal;
        }
    }
}
