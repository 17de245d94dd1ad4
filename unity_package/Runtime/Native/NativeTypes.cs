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
        // Limits every call checks (beyond them: InvalidArgument, Capacity for counts, IoError for files).
        public const uint MaxModelBytes = 268435456u;     // SWK_MAX_MODEL_BYTES
        public const int MaxIntraOpThreads = 256;         // SWK_MAX_INTRA_OP_THREADS
        public const uint MaxSwimmers = 1048575u;         // SWK_MAX_SWIMMERS (schools likewise)
        public const uint MaxObstacles = 4096u;           // SWK_MAX_OBSTACLES
        public const uint MaxPathPoints = 65536u;         // SWK_MAX_PATH_POINTS
        public const float MaxSpeed = 100.0f;             // SWK_MAX_SPEED, m/s
        public const float MaxArrivalRadius = 100.0f;     // SWK_MAX_ARRIVAL_RADIUS, m
        public const float MaxStepDt = 1.0f;              // SWK_MAX_STEP_DT, s
        public const float MaxAvoidWeight = 1000.0f;      // SWK_MAX_AVOID_WEIGHT
        public const float MaxAvoidDistance = 1000.0f;    // SWK_MAX_AVOID_DISTANCE, m
        public const float MinDistance = 1.0e-3f;         // SWK_MIN_DISTANCE, m
        public const float MinDirectionLength = 1.0e-6f;  // SWK_MIN_DIRECTION_LENGTH
        public const float MaxLookahead = 10.0f;          // SWK_MAX_LOOKAHEAD, s
        public const float MaxCatchUp = 2.0f;             // SWK_MAX_CATCH_UP
        public const int MaxLodBands = 4;                 // SWK_MAX_LOD_BANDS
        public const int MaxLodDivisor = 8;               // SWK_MAX_LOD_DIVISOR
        public const float MaxLodDistance = 1.0e7f;       // SWK_MAX_LOD_DISTANCE, m
    }

    /// <summary>A level-of-detail band (swk_lod_band): swimmers at least `distance` m from the camera run
    /// their controller every `divisor`-th tick.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct SwkLodBand
    {
        public float distance;
        public uint divisor;
        public SwkLodBand(float distance, uint divisor) { this.distance = distance; this.divisor = divisor; }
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

    /// <summary>swk_body_steering: body-aware steering of a school, or of a single swimmer's obstacle
    /// avoidance (defaults: swk_body_steering_default).</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct SwkBodySteering
    {
        public int enabled;
        public float clearance;
        public float lookahead;
        public float turn_limit;
        public int resolve;
    }

    /// <summary>swk_path_following: how a school follows its path (defaults: swk_path_following_default).</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct SwkPathFollowing
    {
        public int enabled;
        public float lookahead;
        public float lane;
        public float catch_up;
    }

    /// <summary>swk_contact_stats: contact resolution since the world began.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct SwkContactStats
    {
        public ulong member_pairs;
        public ulong obstacle_contacts;
        public ulong moved;
        public ulong swimmer_ticks;
        public double total_move_m;
        public double max_move_m;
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
