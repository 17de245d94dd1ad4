// Whether the native plugin loads on this editor or player platform, asked without ever throwing: the
// hooks that run on every script reload and every Play (ControllerAssetMenu, SwimWorld) and the
// components call Available(). Where it cannot load (macOS, Windows ARM64, Linux without a plugin, ...)
// the reason is logged once as a warning: once per process, and in the editor once per editor session.
using UnityEngine;
using Swimkit.Native;

namespace Swimkit.Components
{
    public static class NativeSupport
    {
        const string ReportedKey = "swimkit.native-unavailable-reported";

        /// <summary>True when the native plugin is loaded and checked; otherwise says why, once.</summary>
        public static bool Available()
        {
            string problem;
            if (SwimkitLibrary.TryInitialize(out problem)) return true;
            SwimkitLibrary.ReportOnce(problem, Report);
            return false;
        }

        /// <summary>Logs the reason the plugin cannot load, unless this editor session did already.</summary>
        public static void Report(string problem)
        {
#if UNITY_EDITOR
            if (UnityEditor.SessionState.GetBool(ReportedKey, false)) return;
            UnityEditor.SessionState.SetBool(ReportedKey, true);
#endif
            Debug.LogWarning(problem);
        }
    }
}
