"""The controller contract (docs/controller_contract.md): names, metadata keys and their text formats.

Everything a runtime needs travels inside the ONNX file as metadata properties, written as short
text formats that a C parser (runtime_cpp/src/metadata.cpp) and C# can read without a JSON library.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Sequence, Tuple

CONTRACT_VERSION = 1

KIND_DIRECT_DISTILLATION = "direct_distillation"
KIND_MOTION_MATCHING = "motion_matching"
KIND_GAIT_POLICY = "gait_policy"
KINDS = (KIND_DIRECT_DISTILLATION, KIND_MOTION_MATCHING, KIND_GAIT_POLICY)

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

REQUIRED_META = (META_CONTRACT_VERSION, META_KIND, META_CONTROL_RATE, META_STATE_LAYOUT,
                 META_CONTROL_LAYOUT, META_LINKS, META_JOINTS)

# Named slices of the state vector (thesis: the gait policy's observation without the last action).
STATE_ROOT_LINEAR_VELOCITY = "root_linear_velocity"     # 2, root local frame, m/s
STATE_ROOT_ANGULAR_VELOCITY = "root_angular_velocity"   # 1, rad/s
STATE_COM_VELOCITY = "com_velocity"                     # 2, root local frame
STATE_JOINT_ANGLES = "joint_angles"                     # n, rad
STATE_JOINT_VELOCITIES = "joint_velocities"             # n, rad/s
# Named slices of the control vector.
CONTROL_TARGET_DIRECTION = "target_direction"           # 2, unit vector, root local frame
CONTROL_PAST_TRAJECTORY = "past_trajectory"             # 4 per past sample
CONTROL_DESIRED_TRAJECTORY = "desired_trajectory"       # 4 per future sample
TRAJECTORY_SAMPLE_WIDTH = 4                             # x, y, vx, vy relative to the current root frame


Layout = List[Tuple[str, int, int]]   # (name, offset, size)


def layout_format(layout: Layout) -> str:
    """`name:offset:size;...` with contiguous, non-overlapping slices."""
    return ";".join(f"{n}:{o}:{s}" for n, o, s in layout)


def layout_parse(text: str) -> Layout:
    out: Layout = []
    for item in filter(None, text.split(";")):
        name, off, size = item.split(":")
        out.append((name, int(off), int(size)))
    return out


def layout_width(layout: Layout) -> int:
    return max((o + s for _, o, s in layout), default=0)


def layout_from_sizes(sizes: Sequence[Tuple[str, int]]) -> Layout:
    out, off = [], 0
    for name, size in sizes:
        out.append((name, off, size))
        off += size
    return out


def state_layout(joint_count: int) -> Layout:
    return layout_from_sizes([(STATE_ROOT_LINEAR_VELOCITY, 2), (STATE_ROOT_ANGULAR_VELOCITY, 1),
                              (STATE_COM_VELOCITY, 2), (STATE_JOINT_ANGLES, joint_count),
                              (STATE_JOINT_VELOCITIES, joint_count)])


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


def metadata_for(kind: str, geometry: Geometry, state: Layout, control: Layout,
                 recurrent: Layout, control_rate_hz: float = 30.0,
                 past_times: Sequence[float] = (), future_times: Sequence[float] = (),
                 domain_file: str = "", nominal_speed: float = 0.0,
                 recurrent_init: Sequence[float] = ()) -> Dict[str, str]:
    if kind not in KINDS:
        raise ValueError(f"unknown controller kind {kind!r}")
    meta = {
        META_CONTRACT_VERSION: str(CONTRACT_VERSION),
        META_KIND: kind,
        META_CONTROL_RATE: f"{control_rate_hz:.9g}",
        META_STATE_LAYOUT: layout_format(state),
        META_CONTROL_LAYOUT: layout_format(control),
        META_RECURRENT_LAYOUT: layout_format(recurrent),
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
        if len(recurrent_init) != layout_width(recurrent):
            raise ValueError("recurrent_init must have one value per recurrent slot")
        meta[META_RECURRENT_INIT] = times_format(recurrent_init)
    if nominal_speed > 0:
        meta[META_NOMINAL_SPEED] = f"{nominal_speed:.9g}"
    return meta
