"""The controller contract (docs/controller_contract.md): names, metadata keys and their text formats.

Everything a runtime needs travels inside the ONNX file as metadata properties, written as short
text formats that a C parser (runtime_cpp/src/metadata.cpp) and C# can read without a JSON library.
The vectors' layouts (state, control, action) come from `swimkit.layouts`; this module writes them
and the swimmer's geometry into metadata.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Dict, List, Sequence, Tuple

from swimkit import layouts as L
from swimkit.layouts import KIND_DIRECT_DISTILLATION, KIND_GAIT_POLICY, KIND_MOTION_MATCHING, KINDS  # noqa: F401
from swimkit.layouts import Layout

# 2: the gait_policy kind gained its state/control extras and its swimkit.action_layout,
# swimkit.gait_clock_hz and swimkit.action_smoothing keys. Version-1 files (direct distillation,
# motion matching) mean the same under version 2, so readers accept both.
# 3: gait policies and direct-distillation controllers may take a desired speed (the `desired_speed`
# control slice, m/s) with the swimkit.speed_range it was trained over; a gait clock then runs at
# gait_clock_hz * v_d / mid-range. Files without the slice mean what they meant under version 2.
# 4: a speed-conditioned gait policy's clock may keep a share of its beat at any pace
# (swimkit.gait_clock_base c: rate gait_clock_hz * (c + (1 - c) v_d / mid-range)). Without the key c = 0,
# what version 3 meant.
CONTRACT_VERSION = 4
READABLE_VERSIONS = (1, 2, 3, 4)
GAIT_POLICY_SINCE = 2
DESIRED_SPEED_SINCE = 3
GAIT_CLOCK_BASE_SINCE = 4

# Graph inputs and outputs. Every tensor is float32 and rank 2: [batch, width], batch dynamic.
INPUT_STATE = "state"
INPUT_CONTROL = "control"
INPUT_RECURRENT = "recurrent_in"
OUTPUT_STATE = "next_state"
OUTPUT_RECURRENT = "recurrent_out"
OUTPUT_TRAJECTORY = "future_trajectory"   # motion matching only
OUTPUT_ACTION = "action"                  # gait policy only
BATCH_DIM = "batch"

# Metadata property keys.
META_PREFIX = "swimkit."
META_CONTRACT_VERSION = "swimkit.contract_version"
META_KIND = "swimkit.controller_kind"
META_CONTROL_RATE = "swimkit.control_rate_hz"
META_STATE_LAYOUT = "swimkit.state_layout"
META_CONTROL_LAYOUT = "swimkit.control_layout"
META_RECURRENT_LAYOUT = "swimkit.recurrent_layout"
META_PAST_TIMES = "swimkit.past_trajectory_times"
META_FUTURE_TIMES = "swimkit.future_trajectory_times"
META_LINKS = "swimkit.links"
META_JOINTS = "swimkit.joints"
META_SWIMMER = "swimkit.swimmer"
META_DOMAIN_FILE = "swimkit.domain_file"
META_NOMINAL_SPEED = "swimkit.nominal_speed"
META_RECURRENT_INIT = "swimkit.recurrent_init"
META_ACTION_LAYOUT = "swimkit.action_layout"          # gait policy
META_GAIT_CLOCK_HZ = "swimkit.gait_clock_hz"          # gait policy: 0 = no gait_clock in the control
META_ACTION_SMOOTHING = "swimkit.action_smoothing"    # gait policy: b of u += b (action - u)
META_GAIT_CLOCK_BASE = "swimkit.gait_clock_base"      # gait policy with clock and speed: share c in [0, 1); absent = 0
META_HYDRO = "swimkit.hydro"                          # gait policy: the water model it was trained in
META_SPEED_RANGE = "swimkit.speed_range"              # "low,high" m/s: exactly with a desired_speed slice

REQUIRED_META = (META_CONTRACT_VERSION, META_KIND, META_CONTROL_RATE, META_STATE_LAYOUT,
                 META_CONTROL_LAYOUT, META_LINKS, META_JOINTS)
REQUIRED_GAIT_META = (META_ACTION_LAYOUT, META_GAIT_CLOCK_HZ, META_ACTION_SMOOTHING)

TRAJECTORY_SAMPLE_WIDTH = L.TRAJECTORY_SAMPLE.total   # x, y, vx, vy relative to the current root frame


@dataclass
class Link:
    """A capsule in its link frame: segment p0-p1 swept by a radius."""
    name: str
    p0: Tuple[float, float]
    p1: Tuple[float, float]
    radius: float


@dataclass
class Joint:
    """A revolute hinge: the child link's frame sits at `anchor` in the parent's frame, rotated by the angle."""
    name: str
    parent: int
    child: int
    anchor: Tuple[float, float]
    lower: float
    upper: float


@dataclass
class Geometry:
    name: str
    links: List[Link]
    joints: List[Joint] = field(default_factory=list)


def links_format(links: Sequence[Link]) -> str:
    return ";".join(f"{l.name},{l.p0[0]:.9g},{l.p0[1]:.9g},{l.p1[0]:.9g},{l.p1[1]:.9g},{l.radius:.9g}"
                    for l in links)


def joints_format(joints: Sequence[Joint]) -> str:
    return ";".join(f"{j.name},{j.parent},{j.child},{j.anchor[0]:.9g},{j.anchor[1]:.9g},"
                    f"{j.lower:.9g},{j.upper:.9g}" for j in joints)


def geometry_parse(links_text: str, joints_text: str, name: str = "") -> Geometry:
    links = []
    for item in filter(None, links_text.split(";")):
        n, x0, y0, x1, y1, r = item.split(",")
        links.append(Link(n, (float(x0), float(y0)), (float(x1), float(y1)), float(r)))
    joints = []
    for item in filter(None, joints_text.split(";")):
        n, p, c, ax, ay, lo, hi = item.split(",")
        joints.append(Joint(n, int(p), int(c), (float(ax), float(ay)), float(lo), float(hi)))
    return Geometry(name, links, joints)


def times_format(times: Sequence[float]) -> str:
    return ",".join(f"{t:.9g}" for t in times)


def chain_geometry(name: str, link_lengths: Sequence[float], radius: float = 0.04,
                   limit: float = 1.0) -> Geometry:
    """A head-first chain along -x (the head is the root, forward = +x): the shape of the eel-like swimmers."""
    links, joints = [], []
    for i, length in enumerate(link_lengths):
        links.append(Link(f"link{i}", (0.0, 0.0), (-float(length), 0.0), radius * (1.0 - 0.12 * i)))
        if i > 0:
            joints.append(Joint(f"joint{i - 1}", i - 1, i, (-float(link_lengths[i - 1]), 0.0), -limit, limit))
    # Root link drawn from its tip so the head leads: shift it forward by its own length.
    l0 = float(link_lengths[0])
    links[0] = Link("link0", (l0 * 0.5, 0.0), (-l0 * 0.5, 0.0), radius)
    if joints:
        joints[0] = Joint("joint0", 0, 1, (-l0 * 0.5, 0.0), -limit, limit)
    return Geometry(name, links, joints)


def geometry_from_spec(spec: Any) -> Geometry:
    """A swimmer config's (``SwimmerSpec``) links and joints as contract geometry.

    The contract has no rest angles: a joint rotates its child by the joint angle alone. A config's
    rest angles are folded into the link frames instead: each link's contract frame is its config
    frame turned back by the sum of rest angles from the root, so capsules and anchors are rotated by
    that sum and every link lands where the simulator puts it, for any joint angles.
    """
    index = {link.name: i for i, link in enumerate(spec.links)}
    turn = {spec.links[0].name: 0.0}
    for j in spec.joints:
        turn[j.child] = turn[j.parent] + j.rest_angle

    def rotate(p: Tuple[float, float], a: float) -> Tuple[float, float]:
        c, s = math.cos(a), math.sin(a)
        return (c * p[0] - s * p[1], s * p[0] + c * p[1])

    links = [Link(k.name, rotate(k.a, turn[k.name]), rotate(k.b, turn[k.name]), k.radius) for k in spec.links]
    joints = [Joint(j.name, index[j.parent], index[j.child], rotate(j.anchor, turn[j.parent]), j.lower, j.upper)
              for j in spec.joints]
    return Geometry(spec.name, links, joints)


def metadata_for(kind: str, geometry: Geometry, state: Layout, control: Layout,
                 recurrent: Layout = Layout(), control_rate_hz: float = 30.0,
                 past_times: Sequence[float] = (), future_times: Sequence[float] = (),
                 domain_file: str = "", nominal_speed: float = 0.0,
                 recurrent_init: Sequence[float] = (), speed_range: Sequence[float] | None = None) -> Dict[str, str]:
    if kind not in KINDS:
        raise ValueError(f"unknown controller kind {kind!r}")
    if (speed_range is not None) != (L.DESIRED_SPEED in control):
        raise ValueError(f"a speed_range is given exactly when the control has '{L.DESIRED_SPEED}'")
    meta = {
        META_CONTRACT_VERSION: str(CONTRACT_VERSION),
        META_KIND: kind,
        META_CONTROL_RATE: f"{control_rate_hz:.9g}",
        META_STATE_LAYOUT: state.to_metadata(),
        META_CONTROL_LAYOUT: control.to_metadata(),
        META_RECURRENT_LAYOUT: recurrent.to_metadata(),
        META_LINKS: links_format(geometry.links),
        META_JOINTS: joints_format(geometry.joints),
        META_SWIMMER: geometry.name,
    }
    if past_times:
        meta[META_PAST_TIMES] = times_format(past_times)
    if future_times:
        meta[META_FUTURE_TIMES] = times_format(future_times)
    if domain_file:
        meta[META_DOMAIN_FILE] = domain_file
    if len(recurrent_init):
        if len(recurrent_init) != recurrent.total:
            raise ValueError("recurrent_init must have one value per recurrent slot")
        meta[META_RECURRENT_INIT] = times_format(recurrent_init)
    if nominal_speed > 0:
        meta[META_NOMINAL_SPEED] = f"{nominal_speed:.9g}"
    if speed_range is not None:
        lo, hi = (float(x) for x in speed_range)
        if not 0.0 < lo <= hi < math.inf:
            raise ValueError(f"speed_range must be 0 < low <= high m/s, got {speed_range}")
        meta[META_SPEED_RANGE] = times_format((lo, hi))
    return meta


def gait_policy_metadata(spec: Any, control_rate_hz: float, clock_hz: float = 0.0,
                         action_smoothing: float = 1.0, hydro: str = "",
                         speed_range: Sequence[float] | None = None, clock_base: float = 0.0) -> Dict[str, str]:
    """Metadata of a gait policy for swimmer ``spec`` (a ``SwimmerSpec``) trained with a gait clock of
    ``clock_hz`` (0: none), actuator smoothing ``action_smoothing`` and, speed-conditioned, the desired
    speeds of ``speed_range`` with the clock keeping a share ``clock_base`` of its beat at any pace (0:
    the key is left out); layouts from swimkit.layouts."""
    if not (math.isfinite(clock_hz) and clock_hz >= 0):
        raise ValueError(f"clock_hz must be a finite frequency >= 0, got {clock_hz}")
    if not 0.0 <= clock_base < 1.0:
        raise ValueError(f"clock_base must be a share in [0, 1), got {clock_base}")
    if clock_base > 0 and not (clock_hz > 0 and speed_range is not None):
        raise ValueError("clock_base needs a gait clock (clock_hz > 0) and a speed_range")
    if not 0.0 < action_smoothing <= 1.0:
        raise ValueError(f"action_smoothing must be in (0, 1], got {action_smoothing}")
    meta = metadata_for(KIND_GAIT_POLICY, geometry_from_spec(spec),
                        L.controller_state_layout(KIND_GAIT_POLICY, spec),
                        L.controller_control_layout(KIND_GAIT_POLICY, clock=clock_hz > 0,
                                                    speed=speed_range is not None),
                        control_rate_hz=control_rate_hz, speed_range=speed_range)
    meta[META_ACTION_LAYOUT] = L.action_layout(spec).to_metadata()
    meta[META_GAIT_CLOCK_HZ] = f"{clock_hz:.9g}"
    meta[META_ACTION_SMOOTHING] = f"{action_smoothing:.9g}"
    if clock_base > 0:
        meta[META_GAIT_CLOCK_BASE] = f"{clock_base:.9g}"
    if hydro:
        meta[META_HYDRO] = hydro
    return meta
