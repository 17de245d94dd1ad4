// P/Invoke declarations of every function in runtime_cpp/include/swimkit/swimkit.h (SWK_API_VERSION 2),
// one for one, in the header's order. Handles travel as SafeHandles, ids as ulong, size_t as UIntPtr,
// caller-owned buffers as blittable arrays (pinned by the marshaller, never copied) and strings as
// NUL-terminated UTF-8 bytes (Utf8.cs). A null array is the header's NULL buffer (a size query).
// tests/unity/HeaderConsistency.cs checks names, parameter counts and types against the header.
using System;
using System.Runtime.InteropServices;

namespace Swimkit.Native
{
    public static class NativeMethods
    {
#if UNITY_IOS && !UNITY_EDITOR
        public const string Library = "__Internal";
#else
        public const string Library = "swimkit";
#endif
        const CallingConvention Cc = CallingConvention.Cdecl;

        // ---- library ----
        [DllImport(Library, CallingConvention = Cc)] public static extern uint swk_api_version();
        [DllImport(Library, CallingConvention = Cc)] public static extern IntPtr swk_last_error_message();
        [DllImport(Library, CallingConvention = Cc)] public static extern IntPtr swk_status_string(SwkStatus status);
        [DllImport(Library, CallingConvention = Cc)] public static extern SwkStatus swk_noop(int value);
        [DllImport(Library, CallingConvention = Cc)] public static extern SwkSchoolParams swk_school_params_default();
        [DllImport(Library, CallingConvention = Cc)] public static extern SwkBodySteering swk_body_steering_default();
        [DllImport(Library, CallingConvention = Cc)] public static extern SwkPathFollowing swk_path_following_default();

        // ---- controllers ----
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_controller_load_file(byte[] path, ref SwkControllerOptions options,
                                                                out ControllerHandle controller);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_controller_load_memory(byte[] data, UIntPtr size, ref SwkControllerOptions options,
                                                                  out ControllerHandle controller);
        [DllImport(Library, CallingConvention = Cc)] public static extern void swk_controller_release(IntPtr controller);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_controller_load_domain_file(ControllerHandle controller, byte[] path);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_controller_load_domain_memory(ControllerHandle controller, byte[] data, UIntPtr size);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_controller_get_info(ControllerHandle controller, out SwkControllerInfo info);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_controller_get_metadata(ControllerHandle controller, byte[] key, [Out] byte[] buffer,
                                                                   UIntPtr bufferSize, out UIntPtr needed);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_controller_get_links(ControllerHandle controller, [Out] SwkLinkShape[] links,
                                                                UIntPtr capacity, out UIntPtr count);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_controller_get_joints(ControllerHandle controller, [Out] SwkJointDesc[] joints,
                                                                 UIntPtr capacity, out UIntPtr count);

        // ---- worlds and swimmers ----
        [DllImport(Library, CallingConvention = Cc)] public static extern SwkStatus swk_world_create(out WorldHandle world);
        [DllImport(Library, CallingConvention = Cc)] public static extern void swk_world_release(IntPtr world);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_world_add_swimmer(WorldHandle world, ControllerHandle controller,
                                                             ref SwkSwimmerDesc desc, out ulong id);
        [DllImport(Library, CallingConvention = Cc)] public static extern SwkStatus swk_world_remove_swimmer(WorldHandle world, ulong swimmer);
        [DllImport(Library, CallingConvention = Cc)] public static extern SwkStatus swk_world_swimmer_count(WorldHandle world, out UIntPtr count);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_world_get_ids(WorldHandle world, [Out] ulong[] ids, UIntPtr capacity, out UIntPtr count);
        [DllImport(Library, CallingConvention = Cc)] public static extern SwkStatus swk_world_set_projection(WorldHandle world, int enabled);
        [DllImport(Library, CallingConvention = Cc)] public static extern SwkStatus swk_world_set_interpolation(WorldHandle world, int enabled);
        [DllImport(Library, CallingConvention = Cc)] public static extern SwkStatus swk_world_step(WorldHandle world, float dt);
        [DllImport(Library, CallingConvention = Cc)] public static extern SwkStatus swk_world_set_camera(WorldHandle world, float x, float y);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_world_set_lod_bands(WorldHandle world, [In] SwkLodBand[] bands, UIntPtr count);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_world_get_lod_bands(WorldHandle world, [Out] SwkLodBand[] bands, UIntPtr capacity, out UIntPtr count);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_swimmer_get_lod(WorldHandle world, ulong swimmer, out uint divisor);
        [DllImport(Library, CallingConvention = Cc)] public static extern SwkStatus swk_world_get_stats(WorldHandle world, out SwkWorldStats stats);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_world_get_contact_stats(WorldHandle world, out SwkContactStats stats);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_world_get_events(WorldHandle world, [Out] SwkEvent[] events, UIntPtr capacity, out UIntPtr count);

        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_swimmer_set_direction(WorldHandle world, ulong swimmer, float dirX, float dirY, float speed);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_swimmer_set_goal(WorldHandle world, ulong swimmer, float x, float y, float speed,
                                                            float arrivalRadius);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_swimmer_set_path(WorldHandle world, ulong swimmer, float[] xy, UIntPtr pointCount,
                                                            float speed, int loop, float arrivalRadius);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_swimmer_set_avoidance(WorldHandle world, ulong swimmer, float weight, float distance);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_swimmer_set_body_steering(WorldHandle world, ulong swimmer, ref SwkBodySteering body);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_swimmer_get_status(WorldHandle world, ulong swimmer, out SwkSwimmerStatus status);

        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_swimmer_get_root(WorldHandle world, ulong swimmer, out SwkPose2 pose);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_world_get_roots(WorldHandle world, [Out] SwkPose2[] poses, UIntPtr capacity, out UIntPtr count);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_swimmer_get_links(WorldHandle world, ulong swimmer, [Out] SwkTransform2[] links,
                                                             UIntPtr capacity, out UIntPtr count);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_world_get_links(WorldHandle world, [Out] SwkTransform2[] links, UIntPtr capacity,
                                                           out UIntPtr count);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_swimmer_get_state(WorldHandle world, ulong swimmer, [Out] float[] state, UIntPtr capacity,
                                                             out UIntPtr count);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_swimmer_get_trajectory(WorldHandle world, ulong swimmer, [Out] float[] trajectory,
                                                                  UIntPtr capacity, out UIntPtr count);

        // ---- schools and obstacles ----
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_school_create(WorldHandle world, ref SwkSchoolParams parameters, out ulong id);
        [DllImport(Library, CallingConvention = Cc)] public static extern SwkStatus swk_school_remove(WorldHandle world, ulong school);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_school_set_params(WorldHandle world, ulong school, ref SwkSchoolParams parameters);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_school_set_body_steering(WorldHandle world, ulong school, ref SwkBodySteering body);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_school_set_path_following(WorldHandle world, ulong school, ref SwkPathFollowing follow);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_school_add_member(WorldHandle world, ulong school, ulong swimmer);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_school_remove_member(WorldHandle world, ulong school, ulong swimmer);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_school_set_goal(WorldHandle world, ulong school, float x, float y);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_school_set_path(WorldHandle world, ulong school, float[] xy, UIntPtr pointCount, int loop);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_world_add_circle(WorldHandle world, float cx, float cy, float radius, out ulong id);
        [DllImport(Library, CallingConvention = Cc)]
        public static extern SwkStatus swk_world_add_half_plane(WorldHandle world, float nx, float ny, float offset, out ulong id);
        [DllImport(Library, CallingConvention = Cc)] public static extern SwkStatus swk_world_remove_obstacle(WorldHandle world, ulong obstacle);
    }
}
