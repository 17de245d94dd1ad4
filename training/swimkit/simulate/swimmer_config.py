"""Swimmer descriptions (configs/swimmers/*.yaml): loading and strict validation.

A config that is wrong in any way raises SwimmerConfigError naming the file and the field, so a
designer finds the typo instead of a simulation that silently does something else.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import yaml

_REPO_CONFIGS = Path(__file__).resolve().parents[3] / "configs" / "swimmers"


class SwimmerConfigError(ValueError):
    """A swimmer config is malformed; the message names the file and the field."""


@dataclass(frozen=True)
class LinkSpec:
    name: str
    a: tuple[float, float]  # capsule segment end points in the link frame (m)
    b: tuple[float, float]
    radius: float
    density: float

    @property
    def length(self) -> float:
        return math.dist(self.a, self.b)

    @property
    def area(self) -> float:
        return 2.0 * self.radius * self.length + math.pi * self.radius**2


@dataclass(frozen=True)
class JointSpec:
    name: str
    parent: str
    child: str
    anchor: tuple[float, float]
    rest_angle: float
    lower: float
    upper: float
    torque_limit: float
    kp: float
    kd: float


@dataclass(frozen=True)
class SwimmerSpec:
    name: str
    description: str
    links: tuple[LinkSpec, ...]
    joints: tuple[JointSpec, ...]
    gait_priors: dict = field(default_factory=dict)
    source: str = ""

    @property
    def link_names(self) -> list[str]:
        return [link.name for link in self.links]

    @property
    def joint_names(self) -> list[str]:
        return [j.name for j in self.joints]

    @property
    def num_joints(self) -> int:
        return len(self.joints)

    @property
    def joint_lower(self) -> list[float]:
        return [j.lower for j in self.joints]

    @property
    def joint_upper(self) -> list[float]:
        return [j.upper for j in self.joints]

    @property
    def total_length(self) -> float:
        """Head-to-tail extent h along the forward axis at rest (the curriculum's v_eps = h / 5)."""
        xs = []
        for pose, link in zip(rest_link_poses(self), self.links):
            for p in (link.a, link.b):
                x, _ = _apply(pose, p)
                xs += [x - link.radius, x + link.radius]
        return max(xs) - min(xs)

    def to_core(self):
        """The C++ core's spec (links and joints by index)."""
        from swimkit import _sim

        index = {n: i for i, n in enumerate(self.link_names)}
        links = [(l.name, *l.a, *l.b, l.radius, l.density) for l in self.links]
        joints = [
            (j.name, index[j.parent], index[j.child], *j.anchor, j.rest_angle, j.lower, j.upper, j.torque_limit, j.kp, j.kd)
            for j in self.joints
        ]
        return _sim.SwimmerSpec(links, joints)


def _apply(pose, p):
    x, y, th = pose
    c, s = math.cos(th), math.sin(th)
    return x + c * p[0] - s * p[1], y + s * p[0] + c * p[1]


def rest_link_poses(spec: SwimmerSpec) -> list[tuple[float, float, float]]:
    """World poses of the links with the root at the origin and all joints at 0."""
    poses = {spec.links[0].name: (0.0, 0.0, 0.0)}
    for j in spec.joints:
        px, py = _apply(poses[j.parent], j.anchor)
        poses[j.child] = (px, py, poses[j.parent][2] + j.rest_angle)
    return [poses[l.name] for l in spec.links]


# ---------------------------------------------------------------------------------------------
# Validation

_TOP_KEYS = {"name", "description", "density", "links", "joints", "gait_priors"}
_LINK_KEYS = {"name", "capsule", "density"}
_CAPSULE_KEYS = {"from", "to", "radius"}
_JOINT_KEYS = {"name", "parent", "child", "anchor", "rest_angle", "limits", "torque_limit", "kp", "kd"}
_PRIOR_KEYS = {"mirror", "sync"}


class _Checker:
    def __init__(self, source: str):
        self.source = source

    def fail(self, where: str, msg: str):
        raise SwimmerConfigError(f"{self.source}: {where}: {msg}")

    def mapping(self, where, value, allowed, required):
        if not isinstance(value, dict):
            self.fail(where, f"expected a mapping, got {type(value).__name__}")
        for key in value:
            if key not in allowed:
                self.fail(f"{where}.{key}" if where else str(key), f"unknown key (allowed: {', '.join(sorted(allowed))})")
        for key in required:
            if key not in value:
                self.fail(f"{where}.{key}" if where else key, "missing required field")
        return value

    def number(self, where, value, positive=False, non_negative=False):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            self.fail(where, f"expected a finite number, got {value!r}")
        if positive and value <= 0:
            self.fail(where, f"must be positive, got {value}")
        if non_negative and value < 0:
            self.fail(where, f"must be >= 0, got {value}")
        return float(value)

    def point(self, where, value):
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            self.fail(where, f"expected [x, y], got {value!r}")
        return (self.number(f"{where}[0]", value[0]), self.number(f"{where}[1]", value[1]))

    def name(self, where, value):
        if not isinstance(value, str) or not value:
            self.fail(where, f"expected a non-empty name, got {value!r}")
        return value


def parse_swimmer(data, source: str = "<config>") -> SwimmerSpec:
    c = _Checker(source)
    c.mapping("", data, _TOP_KEYS, ("name", "links", "joints"))
    name = c.name("name", data["name"])
    default_density = c.number("density", data.get("density", 1000.0), positive=True)
    raw_links = data["links"]
    if not isinstance(raw_links, list) or not raw_links:
        c.fail("links", "expected a non-empty list")
    links, seen = [], set()
    for i, raw in enumerate(raw_links):
        w = f"links[{i}]"
        c.mapping(w, raw, _LINK_KEYS, ("name", "capsule"))
        lname = c.name(f"{w}.name", raw["name"])
        if lname in seen:
            c.fail(f"{w}.name", f"duplicate link name {lname!r}")
        seen.add(lname)
        cap = c.mapping(f"{w}.capsule", raw["capsule"], _CAPSULE_KEYS, ("from", "to", "radius"))
        a = c.point(f"{w}.capsule.from", cap["from"])
        b = c.point(f"{w}.capsule.to", cap["to"])
        radius = c.number(f"{w}.capsule.radius", cap["radius"], positive=True)
        density = c.number(f"{w}.density", raw.get("density", default_density), positive=True)
        links.append(LinkSpec(lname, a, b, radius, density))
    raw_joints = data["joints"]
    if not isinstance(raw_joints, list):
        c.fail("joints", "expected a list")
    joints, attached, joint_names = [], {links[0].name}, set()
    for i, raw in enumerate(raw_joints):
        w = f"joints[{i}]"
        c.mapping(w, raw, _JOINT_KEYS, ("name", "parent", "child", "anchor", "limits", "torque_limit", "kp", "kd"))
        jname = c.name(f"{w}.name", raw["name"])
        if jname in joint_names:
            c.fail(f"{w}.name", f"duplicate joint name {jname!r}")
        joint_names.add(jname)
        parent = c.name(f"{w}.parent", raw["parent"])
        child = c.name(f"{w}.child", raw["child"])
        if parent not in seen:
            c.fail(f"{w}.parent", f"no link named {parent!r}")
        if child not in seen:
            c.fail(f"{w}.child", f"no link named {child!r}")
        if child == links[0].name:
            c.fail(f"{w}.child", f"{child!r} is the root link and cannot be a joint's child")
        if parent not in attached:
            c.fail(f"{w}.parent", f"link {parent!r} is not attached yet: list joints from the root outwards")
        if child in attached:
            c.fail(f"{w}.child", f"link {child!r} already has a parent joint")
        attached.add(child)
        limits = raw["limits"]
        if not isinstance(limits, (list, tuple)) or len(limits) != 2:
            c.fail(f"{w}.limits", f"expected [lower, upper], got {limits!r}")
        lower = c.number(f"{w}.limits[0]", limits[0])
        upper = c.number(f"{w}.limits[1]", limits[1])
        if lower > upper:
            c.fail(f"{w}.limits", f"lower ({lower}) > upper ({upper})")
        joints.append(
            JointSpec(
                jname, parent, child, c.point(f"{w}.anchor", raw["anchor"]),
                c.number(f"{w}.rest_angle", raw.get("rest_angle", 0.0)), lower, upper,
                c.number(f"{w}.torque_limit", raw["torque_limit"], positive=True),
                c.number(f"{w}.kp", raw["kp"], non_negative=True),
                c.number(f"{w}.kd", raw["kd"], non_negative=True),
            )
        )
    unattached = [l.name for l in links if l.name not in attached]
    if unattached:
        c.fail("joints", f"links without a parent joint: {', '.join(unattached)}")
    if not joints:
        c.fail("joints", "a swimmer needs at least one joint to swim")
    priors = {"mirror": [], "sync": []}
    if "gait_priors" in data and data["gait_priors"] is not None:
        raw = c.mapping("gait_priors", data["gait_priors"], _PRIOR_KEYS, ())
        for kind in _PRIOR_KEYS:
            groups = raw.get(kind, []) or []
            if not isinstance(groups, list):
                c.fail(f"gait_priors.{kind}", "expected a list of joint-name lists")
            for gi, group in enumerate(groups):
                if not isinstance(group, list) or len(group) < 2:
                    c.fail(f"gait_priors.{kind}[{gi}]", "expected a list of at least two joint names")
                for jn in group:
                    if jn not in joint_names:
                        c.fail(f"gait_priors.{kind}[{gi}]", f"no joint named {jn!r}")
                priors[kind].append(list(group))
    return SwimmerSpec(name, str(data.get("description", "")), tuple(links), tuple(joints), priors, source)


def config_dir() -> Path:
    return Path(os.environ.get("SWIMKIT_SWIMMERS", _REPO_CONFIGS))


def available_swimmers() -> list[str]:
    return sorted(p.stem for p in config_dir().glob("*.yaml"))


def load_swimmer(name_or_path: str | os.PathLike) -> SwimmerSpec:
    """Loads a shipped swimmer by name (``five_link``) or any YAML file by path."""
    path = Path(name_or_path)
    if not path.suffix:
        path = config_dir() / f"{name_or_path}.yaml"
        if not path.exists():
            raise SwimmerConfigError(f"unknown swimmer {str(name_or_path)!r}; shipped: {', '.join(available_swimmers())}")
    try:
        text = path.read_text()
    except OSError as e:
        raise SwimmerConfigError(f"{path}: cannot read: {e}") from e
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise SwimmerConfigError(f"{path}: not valid YAML: {e}") from e
    return parse_swimmer(data, str(path))
