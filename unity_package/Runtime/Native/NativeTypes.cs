// Blittable mirrors of the structs and enums of runtime_cpp/include/swimkit/swimkit.h (SWK_API_VERSION 2),
// field for field and in the header's order. tests/unity/HeaderConsistency.cs parses the header and checks
// every struct, enum value and constant here against it.
using System;
using System.Runtime.InteropServices;

namespace Swimkit.Native
{
    /// <summary>swk_status: what every call returns.</summary>
    public enum SwkStatus : int
    {
        Ok = 0,
        InvalidArgument = 1,
        NotFound = 2,
        IoError = 3,
        ModelError = 4,
        Unsupported = 5,
        RuntimeError = 6,
        Capacity = 7,
        Internal = 8,
    }

    /// <summary>swk_controller_kind.</summary>
    public enum SwkControllerKind : int
    {
        DirectDistillation = 0,
        MotionMatching = 1,
        GaitPolicy = 2,
    }

    /// <summary>SWK_CAP_* bits of swk_controller_info.capabilities.</summary>
    [Flags]
    public enum SwkCapabilities : uint
    {
        None = 0,
        Direction = 1,
        Goal = 2,
        Path = 4,
        Speed = 8,
    }

    /// <summary>SWK_STATUS_* bits of swk_swimmer_status.flags.</summary>
    [Flags]
    public enum SwkSwimmerFlags : uint
    {
        None = 0,
        Arrived = 1,
        PathFinished = 2,
        Idle = 4,
        Projected = 8,
        SpeedIgnored = 16,
    }

    /// <summary>swk_event_type.</summary>
    public enum SwkEventType : int
    {
        Arrived = 1,
        PathFinished = 2,
        PathLooped = 3,
        Projected = 4,
        Reset = 5,
    }

    /// <summary>The header's #define constants.</summary>
    public static class SwkConstants
    {
        public const uint ApiVersion = 2;             // SWK_API_VERSION
        public const uint ContractVersion = 4;        // SWK_CONTRACT_VERSION
        public const uint ContractVersionMin = 1;     // SWK_CONTRACT_VERSION_MIN
        public const float PositionLimit = 1.0e6f;    // SWK_POSITION_LIMIT
        public const float StateLimit = 1.0e4f;       // SWK_STATE_LIMIT
        public const int MaxTicksPerStep = 8;         // SWK_MAX_TICKS_PER_STEP
        public const int MaxEvents = 65536;           // SWK_MAX_EVENTS
    }

    [StructLayout(LayoutKind.Sequential)]
    public struct SwkPose2
    {
        public float x, y, heading;
        public SwkPose2(float x, float y, float heading) { this.x = x; this.y = y; this.heading = heading; }
    }

    [StructLayout(LayoutKind.Sequential)]
    public struct SwkTransform2
    {
        public float x, y, angle;
    }

    [StructLayout(LayoutKind.Sequential)]
    public struct SwkControllerInfo
    {
        public uint contract_version;
        public SwkControllerKind kind;
        public uint state_dim, control_dim, recurrent_dim;
        public uint link_count, joint_count;
        public uint past_samples, future_samples;
        public float control_rate_hz;
        public float nominal_speed;
        public int has_domain;
        public SwkCapabilities capabilities;
    }

    [StructLayout(LayoutKind.Sequential)]
    public struct SwkLinkShape
    {
        public float p0x, p0y, p1x, p1y, radius;
    }

    [StructLayout(LayoutKind.Sequential)]
    public struct SwkJointDesc
    {
        public int parent, child;
        public float anchor_x, anchor_y;
        public float lower, upper;
    }

    [StructLayout(LayoutKind.Sequential)]
    public struct SwkControllerOptions
    {
        public int intra_op_threads;
        public int allow_missing_domain;
        public IntPtr domain_data;
        public UIntPtr domain_size;
    }

    [StructLayout(LayoutKind.Sequential)]
    public struct SwkSwimmerDesc
    {
        public SwkPose2 pose;
        public IntPtr initial_state;
        public UIntPtr initial_state_count;
        public IntPtr initial_recurrent;
        public UIntPtr initial_recurrent_count;
    }

    [StructLayout(LayoutKind.Sequential)]
    public struct SwkSchoolParams
    {
        public float neighbor_radius;
        public float separation_radius;
        public float avoid_distance;
        public float speed;
        public float w_separation, w_alignment, w_cohesion, w_goal, w_avoid;
    }

    [StructLayout(LayoutKind.Sequential)]
    public struct SwkWorldStats
    {
        public ulong steps;
        public ulong ticks;
        public ulong dropped_ticks;
        public ulong bound_resets;
        public ulong projected_states;
        public ulong nonfinite_resets;
        public double last_step_ms, last_inference_ms, last_projection_ms;
        public double last_steering_ms;
        public double mean_projection_distance;
        public ulong events_dropped;
    }

    [StructLayout(LayoutKind.Sequential)]
    public struct SwkSwimmerStatus
    {
        public SwkSwimmerFlags flags;
        public uint path_next;
        public float goal_distance;
        public float interpolation;
    }

    [StructLayout(LayoutKind.Sequential)]
    public struct SwkEvent
    {
        public ulong swimmer;
        public SwkEventType type;
        public uint tick;
    }
}
