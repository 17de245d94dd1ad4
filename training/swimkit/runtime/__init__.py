"""Python binding (ctypes) of the real-time runtime library (runtime_cpp/, libswimkit.so).

Stage 6, the last. Takes ONNX controllers that obey the contract (from ``swimkit.export``) and a
world's swimmers, schools, obstacles and goals; hands on each step's root poses, link transforms and
states.

    from swimkit.runtime import Controller, World
    ctrl = Controller.load("models/eel/mm.onnx")
    world = World()
    fish = world.add_swimmer(ctrl, x=0, y=0, heading=0)
    world.set_goal(fish, 3.0, 2.0, speed=0.5)
    world.step(1 / 30)       # any dt: controllers tick at their own rate, read-backs interpolate
    world.roots()            # [n, 3] x, y, heading
    world.events()           # [(swimmer, "arrived"), ...] raised by the last step

The library is found at `lib_path`, $SWIMKIT_RUNTIME_LIB, or build/runtime/libswimkit.so.
"""
from __future__ import annotations

import atexit
import ctypes as ct
import operator
import weakref
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _native as N

__all__ = ["Controller", "World", "SwimkitError", "library"]

_LIB: Optional[ct.CDLL] = None
# Every open handle, so that exit releases them all: the library's ONNX Runtime environment lives
# until the last controller is released and must be gone before ONNX Runtime's static destructors.
_OPEN: "weakref.WeakSet" = weakref.WeakSet()


@atexit.register
def _close_all() -> None:
    for obj in list(_OPEN):
        obj.close()


class SwimkitError(Exception):
    def __init__(self, status: int, message: str):
        super().__init__(message)
        self.status = status


def library(lib_path=None) -> ct.CDLL:
    global _LIB
    if _LIB is None or lib_path is not None:
        _LIB = N.load_library(lib_path)
    return _LIB


def _check(status: int) -> None:
    if status != N.OK:
        raise SwimkitError(status, library().swk_last_error_message().decode("utf-8", "replace"))


def _floats(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float32)


def _fp(a: np.ndarray):
    return a.ctypes.data_as(ct.POINTER(ct.c_float))


def _id(value) -> int:
    """An id as the library takes it (swk_id, 64 bits): an integer in [1, 2**64), never wrapped."""
    try:
        v = operator.index(value)
    except TypeError:
        raise TypeError(f"an id is an integer, not {type(value).__name__}") from None
    if not 0 < v < 2 ** 64:
        raise ValueError(f"id {v} is outside [1, 2**64)")
    return v


def _read(fn, ctype, *args):
    """Calls a size-query read-back twice (NULL buffer for the count, then the buffer): a ctypes array."""
    n = ct.c_size_t()
    _check(fn(*args, None, 0, ct.byref(n)))
    arr = (ctype * n.value)()
    _check(fn(*args, arr, n.value, ct.byref(n)))
    return arr


def _options(threads: int, allow_missing_domain: bool, domain: Optional[bytes] = None) -> N.ControllerOptions:
    o = N.ControllerOptions(threads, int(allow_missing_domain), None, 0)
    if domain is not None:
        o.domain_data = ct.cast(ct.c_char_p(domain), ct.c_void_p)
        o.domain_size = len(domain)
    return o


class Controller:
    """A loaded ONNX controller (and its feasible-domain data when the model names a sidecar)."""

    def __init__(self, handle: ct.c_void_p):
        self._h = handle
        self._lib = library()
        _OPEN.add(self)

    @staticmethod
    def load(path: str, intra_op_threads: int = 1, lib_path=None, allow_missing_domain: bool = False) -> "Controller":
        """A model that names a domain file needs it next to it unless allow_missing_domain."""
        lib = library(lib_path)
        h = ct.c_void_p()
        opt = _options(intra_op_threads, allow_missing_domain)
        _check(lib.swk_controller_load_file(str(path).encode(), ct.byref(opt), ct.byref(h)))
        return Controller(h)

    @staticmethod
    def from_bytes(data: bytes, intra_op_threads: int = 1, domain: Optional[bytes] = None,
                   allow_missing_domain: bool = False) -> "Controller":
        """domain: the bytes of the domain file the model names (required unless allow_missing_domain)."""
        lib = library()
        h = ct.c_void_p()
        opt = _options(intra_op_threads, allow_missing_domain, domain)
        _check(lib.swk_controller_load_memory(data, len(data), ct.byref(opt), ct.byref(h)))
        return Controller(h)

    def load_domain(self, path: Optional[str] = None, data: Optional[bytes] = None) -> None:
        if data is not None:
            _check(self._lib.swk_controller_load_domain_memory(self._h, data, len(data)))
        else:
            _check(self._lib.swk_controller_load_domain_file(self._h, str(path).encode()))

    @property
    def info(self) -> Dict[str, object]:
        i = N.ControllerInfo()
        _check(self._lib.swk_controller_get_info(self._h, ct.byref(i)))
        out = {name: getattr(i, name) for name, _ in N.ControllerInfo._fields_}
        out["kind"] = N.KINDS[i.kind]
        out["has_domain"] = bool(i.has_domain)
        out["capabilities"] = {name for bit, name in N.CAPABILITIES.items() if i.capabilities & bit}
        return out

    def metadata(self, key: str) -> str:
        need = ct.c_size_t(0)
        status = self._lib.swk_controller_get_metadata(self._h, key.encode(), None, 0, ct.byref(need))
        if status == N.NOT_FOUND:
            raise KeyError(key)
        buf = ct.create_string_buffer(need.value)
        _check(self._lib.swk_controller_get_metadata(self._h, key.encode(), buf, need.value, ct.byref(need)))
        return buf.value.decode()

    def links(self) -> np.ndarray:
        """[links, 5]: capsule p0x, p0y, p1x, p1y, radius in each link's frame."""
        arr = _read(self._lib.swk_controller_get_links, N.LinkShape, self._h)
        return np.array([[l.p0x, l.p0y, l.p1x, l.p1y, l.radius] for l in arr], dtype=np.float32).reshape(-1, 5)

    def joints(self) -> np.ndarray:
        """[joints, 6]: parent, child, anchor_x, anchor_y, lower, upper (anchor: the child frame's origin,
        the joint pivot, in the parent frame)."""
        arr = _read(self._lib.swk_controller_get_joints, N.JointDesc, self._h)
        return np.array([[j.parent, j.child, j.anchor_x, j.anchor_y, j.lower, j.upper] for j in arr],
                        dtype=np.float32).reshape(-1, 6)

    def close(self) -> None:
        if self._h:
            self._lib.swk_controller_release(self._h)
            self._h = None

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass


class World:
    """Swimmers, schools and obstacles; `step` runs one batched inference per controller."""

    def __init__(self, projection: bool = True):
        self._lib = library()
        self._h = ct.c_void_p()
        _check(self._lib.swk_world_create(ct.byref(self._h)))
        _OPEN.add(self)
        self._controllers = []  # keep Python wrappers alive as long as the world uses them
        self.set_projection(projection)

    def set_projection(self, enabled: bool) -> None:
        _check(self._lib.swk_world_set_projection(self._h, 1 if enabled else 0))

    def add_swimmer(self, controller: Controller, x: float = 0.0, y: float = 0.0, heading: float = 0.0,
                    state: Optional[Sequence[float]] = None, recurrent: Optional[Sequence[float]] = None) -> int:
        d = N.SwimmerDesc(N.Pose2(x, y, heading), None, 0, None, 0)
        keep = []  # the arrays must outlive the call
        for field, values in (("initial_state", state), ("initial_recurrent", recurrent)):
            if values is None:
                continue
            a = _floats(values).ravel()
            keep.append(a)
            setattr(d, field, _fp(a))
            setattr(d, field + "_count", a.size)  # the library checks it against the controller
        out = ct.c_uint64()
        _check(self._lib.swk_world_add_swimmer(self._h, controller._h, ct.byref(d), ct.byref(out)))
        if controller not in self._controllers:
            self._controllers.append(controller)
        return out.value

    def remove_swimmer(self, swimmer: int) -> None:
        _check(self._lib.swk_world_remove_swimmer(self._h, _id(swimmer)))

    def __len__(self) -> int:
        n = ct.c_size_t()
        _check(self._lib.swk_world_swimmer_count(self._h, ct.byref(n)))
        return n.value

    def ids(self) -> np.ndarray:
        n = len(self)
        out = np.zeros(n, dtype=np.uint64)
        cnt = ct.c_size_t()
        _check(self._lib.swk_world_get_ids(self._h, out.ctypes.data_as(ct.POINTER(ct.c_uint64)), n, ct.byref(cnt)))
        return out

    def step(self, dt: float = 1.0 / 30.0) -> None:
        """Advances dt seconds of game time; each controller runs the control ticks that time needs."""
        _check(self._lib.swk_world_step(self._h, dt))

    def set_interpolation(self, enabled: bool) -> None:
        _check(self._lib.swk_world_set_interpolation(self._h, 1 if enabled else 0))

    def set_camera(self, x: float, y: float) -> None:
        """Turns level of detail on: swimmers far from (x, y) run their controller every few ticks."""
        _check(self._lib.swk_world_set_camera(self._h, x, y))

    def set_lod_bands(self, bands) -> None:
        """bands: (distance m, tick divisor) pairs, each increasing; [] runs every swimmer every tick."""
        arr = (N.LodBand * max(1, len(bands)))(*[N.LodBand(float(d), int(k)) for d, k in bands])
        _check(self._lib.swk_world_set_lod_bands(self._h, arr if bands else None, len(bands)))

    def lod_bands(self) -> List[Tuple[float, int]]:
        return [(b.distance, b.divisor) for b in _read(self._lib.swk_world_get_lod_bands, N.LodBand, self._h)]

    def lod(self, swimmer: int) -> int:
        """The tick divisor the swimmer runs its controller at now (1: every tick)."""
        out = ct.c_uint32()
        _check(self._lib.swk_swimmer_get_lod(self._h, _id(swimmer), ct.byref(out)))
        return out.value

    def events(self) -> List[Tuple[int, str, int]]:
        """(swimmer, kind, tick within the step) raised by the last step; kinds in _native.EVENTS."""
        return [(e.swimmer, N.EVENTS[e.type], e.tick) for e in _read(self._lib.swk_world_get_events, N.Event, self._h)]

    def status(self, swimmer: int) -> Dict[str, object]:
        """flags (a set of _native.STATUS_FLAGS names), path_next, goal_distance, interpolation."""
        s = N.SwimmerStatus()
        _check(self._lib.swk_swimmer_get_status(self._h, _id(swimmer), ct.byref(s)))
        return {"flags": {name for bit, name in N.STATUS_FLAGS.items() if s.flags & bit}, "path_next": s.path_next,
                "goal_distance": s.goal_distance, "interpolation": s.interpolation}

    def stats(self) -> Dict[str, float]:
        s = N.WorldStats()
        _check(self._lib.swk_world_get_stats(self._h, ct.byref(s)))
        return {name: getattr(s, name) for name, _ in N.WorldStats._fields_}

    def contact_stats(self) -> Dict[str, float]:
        """What contact resolution (swk_body_steering.resolve) moved since the world began."""
        s = N.ContactStats()
        _check(self._lib.swk_world_get_contact_stats(self._h, ct.byref(s)))
        return {name: getattr(s, name) for name, _ in N.ContactStats._fields_}

    # controls
    def set_direction(self, swimmer: int, dx: float, dy: float, speed: float) -> None:
        _check(self._lib.swk_swimmer_set_direction(self._h, _id(swimmer), dx, dy, speed))

    def set_goal(self, swimmer: int, x: float, y: float, speed: float, arrival_radius: float = 0.25) -> None:
        _check(self._lib.swk_swimmer_set_goal(self._h, _id(swimmer), x, y, speed, arrival_radius))

    def set_path(self, swimmer: int, points, speed: float, loop: bool = False, arrival_radius: float = 0.25) -> None:
        p = _floats(points).reshape(-1, 2)
        _check(self._lib.swk_swimmer_set_path(self._h, _id(swimmer), _fp(p), p.shape[0], speed, int(loop),
                                              arrival_radius))

    def set_avoidance(self, swimmer: int, weight: float, distance: float = 1.0) -> None:
        _check(self._lib.swk_swimmer_set_avoidance(self._h, _id(swimmer), weight, distance))

    def _body_steering(self, params) -> N.BodySteering:
        """The library's defaults (swk_body_steering_default) with the named fields replaced."""
        b = self._lib.swk_body_steering_default()
        for k, v in params.items():
            if k not in dict(N.BodySteering._fields_):
                raise TypeError(f"unknown body steering parameter {k!r}")
            setattr(b, k, int(v) if k in ("enabled", "resolve") else v)
        return b

    def set_body_steering(self, swimmer: int, **params) -> None:
        """A single swimmer's obstacle avoidance by its body: enabled, clearance (m), lookahead (s)."""
        b = self._body_steering(params)
        _check(self._lib.swk_swimmer_set_body_steering(self._h, _id(swimmer), ct.byref(b)))

    # read back
    def root(self, swimmer: int) -> np.ndarray:
        p = N.Pose2()
        _check(self._lib.swk_swimmer_get_root(self._h, _id(swimmer), ct.byref(p)))
        return np.array([p.x, p.y, p.heading], dtype=np.float32)

    def roots(self) -> np.ndarray:
        """[n, 3] x, y, heading in the order of ids()."""
        n = len(self)
        out = np.zeros((n, 3), dtype=np.float32)
        cnt = ct.c_size_t()
        _check(self._lib.swk_world_get_roots(self._h, out.ctypes.data_as(ct.POINTER(N.Pose2)), n, ct.byref(cnt)))
        return out

    def _floats_of(self, fn, swimmer: int) -> np.ndarray:
        arr = _read(fn, ct.c_float, self._h, _id(swimmer))
        return np.ctypeslib.as_array(arr).copy() if len(arr) else np.zeros(0, np.float32)

    def links(self, swimmer: int) -> np.ndarray:
        """[links, 3] x, y, angle of each link frame (origin: the joint pivot; link 0: the root)."""
        arr = _read(self._lib.swk_swimmer_get_links, N.Transform2, self._h, _id(swimmer))
        return np.array([[t.x, t.y, t.angle] for t in arr], dtype=np.float32).reshape(-1, 3)

    def all_links(self) -> np.ndarray:
        """[sum of link counts, 3]: every swimmer's link frames, swimmers in ids() order."""
        n = ct.c_size_t()
        _check(self._lib.swk_world_get_links(self._h, None, 0, ct.byref(n)))
        out = np.zeros((n.value, 3), dtype=np.float32)
        _check(self._lib.swk_world_get_links(self._h, out.ctypes.data_as(ct.POINTER(N.Transform2)), n.value,
                                             ct.byref(n)))
        return out

    def state(self, swimmer: int) -> np.ndarray:
        return self._floats_of(self._lib.swk_swimmer_get_state, swimmer)

    def trajectory(self, swimmer: int) -> np.ndarray:
        return self._floats_of(self._lib.swk_swimmer_get_trajectory, swimmer).reshape(-1, 4)

    # schools and obstacles
    def _school_params(self, params) -> N.SchoolParams:
        """The library's defaults with the named fields (see swk_school_params) replaced."""
        p = self._lib.swk_school_params_default()
        for k, v in params.items():
            if k not in dict(N.SchoolParams._fields_):
                raise TypeError(f"unknown school parameter {k!r}")
            setattr(p, k, v)
        return p

    def create_school(self, **params) -> int:
        p = self._school_params(params)
        out = ct.c_uint64()
        _check(self._lib.swk_school_create(self._h, ct.byref(p), ct.byref(out)))
        return out.value

    def set_school_params(self, school: int, **params) -> None:
        p = self._school_params(params)
        _check(self._lib.swk_school_set_params(self._h, _id(school), ct.byref(p)))

    def set_school_body_steering(self, school: int, **params) -> None:
        """Body-aware separation and avoidance of a school (swk_body_steering): enabled, clearance, lookahead."""
        b = self._body_steering(params)
        _check(self._lib.swk_school_set_body_steering(self._h, _id(school), ct.byref(b)))

    def set_school_path_following(self, school: int, **params) -> None:
        """How a school follows its path (swk_path_following): enabled, lookahead (s), lane (m), catch_up;
        the library's defaults for the fields not named."""
        f = self._lib.swk_path_following_default()
        for k, v in params.items():
            if k not in dict(N.PathFollowing._fields_):
                raise TypeError(f"unknown path following parameter {k!r}")
            setattr(f, k, int(v) if k == "enabled" else v)
        _check(self._lib.swk_school_set_path_following(self._h, _id(school), ct.byref(f)))

    def add_member(self, school: int, swimmer: int) -> None:
        _check(self._lib.swk_school_add_member(self._h, _id(school), _id(swimmer)))

    def remove_member(self, school: int, swimmer: int) -> None:
        _check(self._lib.swk_school_remove_member(self._h, _id(school), _id(swimmer)))

    def set_school_goal(self, school: int, x: float, y: float) -> None:
        _check(self._lib.swk_school_set_goal(self._h, _id(school), x, y))

    def set_school_path(self, school: int, points, loop: bool = False) -> None:
        p = _floats(points).reshape(-1, 2)
        _check(self._lib.swk_school_set_path(self._h, _id(school), _fp(p), p.shape[0], int(loop)))

    def add_circle(self, cx: float, cy: float, radius: float) -> int:
        out = ct.c_uint64()
        _check(self._lib.swk_world_add_circle(self._h, cx, cy, radius, ct.byref(out)))
        return out.value

    def add_half_plane(self, nx: float, ny: float, offset: float) -> int:
        out = ct.c_uint64()
        _check(self._lib.swk_world_add_half_plane(self._h, nx, ny, offset, ct.byref(out)))
        return out.value

    def remove_obstacle(self, obstacle: int) -> None:
        _check(self._lib.swk_world_remove_obstacle(self._h, _id(obstacle)))

    def close(self) -> None:
        if self._h:
            self._lib.swk_world_release(self._h)
            self._h = None
            self._controllers = []

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass
