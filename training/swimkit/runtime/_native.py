"""ctypes declarations of runtime_cpp/include/swimkit/swimkit.h (SWK_API_VERSION 2).

Struct layouts mirror the header field for field; `load_library` checks the library's API version so a
stale build fails loudly instead of reading misaligned structs.
"""
from __future__ import annotations

import ctypes as ct
import os
from pathlib import Path

# The header's #define constants, SWK_ dropped (tests/runtime/test_limits.py checks them against it).
API_VERSION = 2
CONTRACT_VERSION = 4
CONTRACT_VERSION_MIN = 1
POSITION_LIMIT = 1.0e6
STATE_LIMIT = 1.0e4
MAX_TICKS_PER_STEP = 8
MAX_MODEL_BYTES = 268435456
MAX_INTRA_OP_THREADS = 256
MAX_SWIMMERS = 1048575
MAX_OBSTACLES = 4096
MAX_PATH_POINTS = 65536
MAX_SPEED = 100.0
MAX_ARRIVAL_RADIUS = 100.0
MAX_STEP_DT = 1.0
MAX_AVOID_WEIGHT = 1000.0
MAX_AVOID_DISTANCE = 1000.0
MIN_DISTANCE = 1.0e-3
MIN_DIRECTION_LENGTH = 1.0e-6
MAX_LOOKAHEAD = 10.0
MAX_CATCH_UP = 2.0
MAX_LOD_BANDS = 4
MAX_LOD_DIVISOR = 8
MAX_LOD_DISTANCE = 1.0e7
MAX_EVENTS = 65536

OK, INVALID_ARGUMENT, NOT_FOUND, IO_ERROR, MODEL_ERROR, UNSUPPORTED, RUNTIME_ERROR, CAPACITY, INTERNAL = range(9)
KINDS = {0: "direct_distillation", 1: "motion_matching", 2: "gait_policy"}
CAPABILITIES = {1: "direction", 2: "goal", 4: "path", 8: "speed"}
STATUS_FLAGS = {1: "arrived", 2: "path_finished", 4: "idle", 8: "projected", 16: "speed_ignored"}
EVENTS = {1: "arrived", 2: "path_finished", 3: "path_looped", 4: "projected", 5: "reset"}


class Pose2(ct.Structure):
    _fields_ = [("x", ct.c_float), ("y", ct.c_float), ("heading", ct.c_float)]


class Transform2(ct.Structure):
    _fields_ = [("x", ct.c_float), ("y", ct.c_float), ("angle", ct.c_float)]


class ControllerInfo(ct.Structure):
    _fields_ = [("contract_version", ct.c_uint32), ("kind", ct.c_int), ("state_dim", ct.c_uint32),
                ("control_dim", ct.c_uint32), ("recurrent_dim", ct.c_uint32), ("link_count", ct.c_uint32),
                ("joint_count", ct.c_uint32), ("past_samples", ct.c_uint32), ("future_samples", ct.c_uint32),
                ("control_rate_hz", ct.c_float), ("nominal_speed", ct.c_float), ("has_domain", ct.c_int32),
                ("capabilities", ct.c_uint32)]


class LinkShape(ct.Structure):
    _fields_ = [("p0x", ct.c_float), ("p0y", ct.c_float), ("p1x", ct.c_float), ("p1y", ct.c_float),
                ("radius", ct.c_float)]


class JointDesc(ct.Structure):
    _fields_ = [("parent", ct.c_int32), ("child", ct.c_int32), ("anchor_x", ct.c_float), ("anchor_y", ct.c_float),
                ("lower", ct.c_float), ("upper", ct.c_float)]


class ControllerOptions(ct.Structure):
    _fields_ = [("intra_op_threads", ct.c_int32), ("allow_missing_domain", ct.c_int32), ("domain_data", ct.c_void_p),
                ("domain_size", ct.c_size_t)]


class SwimmerDesc(ct.Structure):
    _fields_ = [("pose", Pose2), ("initial_state", ct.POINTER(ct.c_float)), ("initial_state_count", ct.c_size_t),
                ("initial_recurrent", ct.POINTER(ct.c_float)), ("initial_recurrent_count", ct.c_size_t)]


class SchoolParams(ct.Structure):
    _fields_ = [(n, ct.c_float) for n in ("neighbor_radius", "separation_radius", "avoid_distance", "speed",
                                          "w_separation", "w_alignment", "w_cohesion", "w_goal", "w_avoid")]


class BodySteering(ct.Structure):
    _fields_ = [("enabled", ct.c_int32), ("clearance", ct.c_float), ("lookahead", ct.c_float),
                ("turn_limit", ct.c_float), ("resolve", ct.c_int32)]


class PathFollowing(ct.Structure):
    _fields_ = [("enabled", ct.c_int32), ("lookahead", ct.c_float), ("lane", ct.c_float), ("catch_up", ct.c_float)]


class ContactStats(ct.Structure):
    _fields_ = [("member_pairs", ct.c_uint64), ("obstacle_contacts", ct.c_uint64), ("moved", ct.c_uint64),
                ("swimmer_ticks", ct.c_uint64), ("total_move_m", ct.c_double), ("max_move_m", ct.c_double)]


class LodBand(ct.Structure):
    _fields_ = [("distance", ct.c_float), ("divisor", ct.c_uint32)]


class WorldStats(ct.Structure):
    _fields_ = [("steps", ct.c_uint64), ("ticks", ct.c_uint64), ("dropped_ticks", ct.c_uint64),
                ("bound_resets", ct.c_uint64), ("projected_states", ct.c_uint64), ("nonfinite_resets", ct.c_uint64),
                ("last_step_ms", ct.c_double), ("last_inference_ms", ct.c_double),
                ("last_projection_ms", ct.c_double), ("last_steering_ms", ct.c_double),
                ("mean_projection_distance", ct.c_double), ("events_dropped", ct.c_uint64)]


class SwimmerStatus(ct.Structure):
    _fields_ = [("flags", ct.c_uint32), ("path_next", ct.c_uint32), ("goal_distance", ct.c_float),
                ("interpolation", ct.c_float)]


class Event(ct.Structure):
    _fields_ = [("swimmer", ct.c_uint64), ("type", ct.c_int32), ("tick", ct.c_uint32)]


_P = ct.c_void_p
_F = ct.c_float
_U = ct.c_uint64  # swk_id
_S = ct.c_size_t
_FP = ct.POINTER(ct.c_float)
_UP = ct.POINTER(ct.c_uint64)
_SP = ct.POINTER(ct.c_size_t)

# name: (restype, argtypes); restype None means the function returns a status (c_int).
_SIGNATURES = {
    "swk_noop": [ct.c_int32],
    "swk_controller_load_file": [ct.c_char_p, ct.POINTER(ControllerOptions), ct.POINTER(_P)],
    "swk_controller_load_memory": [ct.c_char_p, _S, ct.POINTER(ControllerOptions), ct.POINTER(_P)],
    "swk_controller_load_domain_file": [_P, ct.c_char_p],
    "swk_controller_load_domain_memory": [_P, ct.c_char_p, _S],
    "swk_controller_get_info": [_P, ct.POINTER(ControllerInfo)],
    "swk_controller_get_metadata": [_P, ct.c_char_p, ct.c_char_p, _S, _SP],
    "swk_controller_get_links": [_P, ct.POINTER(LinkShape), _S, _SP],
    "swk_controller_get_joints": [_P, ct.POINTER(JointDesc), _S, _SP],
    "swk_world_create": [ct.POINTER(_P)],
    "swk_world_add_swimmer": [_P, _P, ct.POINTER(SwimmerDesc), _UP],
    "swk_world_remove_swimmer": [_P, _U],
    "swk_world_swimmer_count": [_P, _SP],
    "swk_world_get_ids": [_P, _UP, _S, _SP],
    "swk_world_set_projection": [_P, ct.c_int32],
    "swk_world_set_interpolation": [_P, ct.c_int32],
    "swk_world_get_events": [_P, ct.POINTER(Event), _S, _SP],
    "swk_world_get_links": [_P, ct.POINTER(Transform2), _S, _SP],
    "swk_swimmer_set_avoidance": [_P, _U, _F, _F],
    "swk_swimmer_set_body_steering": [_P, _U, ct.POINTER(BodySteering)],
    "swk_swimmer_get_status": [_P, _U, ct.POINTER(SwimmerStatus)],
    "swk_world_step": [_P, _F],
    "swk_world_set_camera": [_P, _F, _F],
    "swk_world_set_lod_bands": [_P, ct.POINTER(LodBand), _S],
    "swk_world_get_lod_bands": [_P, ct.POINTER(LodBand), _S, _SP],
    "swk_swimmer_get_lod": [_P, _U, ct.POINTER(ct.c_uint32)],
    "swk_world_get_stats": [_P, ct.POINTER(WorldStats)],
    "swk_world_get_contact_stats": [_P, ct.POINTER(ContactStats)],
    "swk_swimmer_set_direction": [_P, _U, _F, _F, _F],
    "swk_swimmer_set_goal": [_P, _U, _F, _F, _F, _F],
    "swk_swimmer_set_path": [_P, _U, _FP, _S, _F, ct.c_int32, _F],
    "swk_swimmer_get_root": [_P, _U, ct.POINTER(Pose2)],
    "swk_world_get_roots": [_P, ct.POINTER(Pose2), _S, _SP],
    "swk_swimmer_get_links": [_P, _U, ct.POINTER(Transform2), _S, _SP],
    "swk_swimmer_get_state": [_P, _U, _FP, _S, _SP],
    "swk_swimmer_get_trajectory": [_P, _U, _FP, _S, _SP],
    "swk_school_create": [_P, ct.POINTER(SchoolParams), _UP],
    "swk_school_remove": [_P, _U],
    "swk_school_set_params": [_P, _U, ct.POINTER(SchoolParams)],
    "swk_school_set_body_steering": [_P, _U, ct.POINTER(BodySteering)],
    "swk_school_set_path_following": [_P, _U, ct.POINTER(PathFollowing)],
    "swk_school_add_member": [_P, _U, _U],
    "swk_school_remove_member": [_P, _U, _U],
    "swk_school_set_goal": [_P, _U, _F, _F],
    "swk_school_set_path": [_P, _U, _FP, _S, ct.c_int32],
    "swk_world_add_circle": [_P, _F, _F, _F, _UP],
    "swk_world_add_half_plane": [_P, _F, _F, _F, _UP],
    "swk_world_remove_obstacle": [_P, _U],
}


def default_library_path() -> Path:
    """$SWIMKIT_RUNTIME_LIB, else the make build in build/runtime/ of the repository."""
    env = os.environ.get("SWIMKIT_RUNTIME_LIB")
    if env:
        return Path(env)
    here = Path(__file__).resolve()
    for root in here.parents:
        cand = root / "build" / "runtime" / "libswimkit.so"
        if cand.exists():
            return cand
    return Path.cwd() / "build" / "runtime" / "libswimkit.so"


def load_library(path=None) -> ct.CDLL:
    path = Path(path) if path else default_library_path()
    if not path.exists():
        raise FileNotFoundError(f"swimkit runtime library not found at {path}; run `make runtime-build`")
    lib = ct.CDLL(str(path))
    for name, args in _SIGNATURES.items():
        fn = getattr(lib, name)
        fn.argtypes = args
        fn.restype = ct.c_int
    lib.swk_api_version.restype = ct.c_uint32
    lib.swk_api_version.argtypes = []
    lib.swk_last_error_message.restype = ct.c_char_p
    lib.swk_last_error_message.argtypes = []
    lib.swk_school_params_default.restype = SchoolParams
    lib.swk_school_params_default.argtypes = []
    lib.swk_body_steering_default.restype = BodySteering
    lib.swk_body_steering_default.argtypes = []
    lib.swk_path_following_default.restype = PathFollowing
    lib.swk_path_following_default.argtypes = []
    lib.swk_controller_release.argtypes = [_P]
    lib.swk_controller_release.restype = None
    lib.swk_world_release.argtypes = [_P]
    lib.swk_world_release.restype = None
    if lib.swk_api_version() != API_VERSION:
        raise RuntimeError(f"{path} has API version {lib.swk_api_version()}, the binding wants {API_VERSION}")
    return lib
