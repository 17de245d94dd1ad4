"""Swimmer descriptions (configs/swimmers/*.yaml): reading, physical bounds and strict validation.

Takes a YAML file (or its parsed data) and hands on a SwimmerSpec that the C++ core can simulate.
A config that is wrong in any way raises SwimmerConfigError naming the file and the field (and for
numbers the allowed range), so a designer finds the typo instead of a simulation that silently does
something else. Every field's unit, range and rule for 0 and negative values is stated once, in
FIELDS below; docs/swimmer_config.md carries the same table (rendered by reference_table()) and
explains where each bound comes from.
"""
from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from yaml.events import (AliasEvent, CollectionEndEvent, CollectionStartEvent, DocumentStartEvent,
                         MappingStartEvent, ScalarEvent, SequenceStartEvent)

_PACKAGED_CONFIGS = Path(__file__).resolve().parents[1] / "configs" / "swimmers"   # an installed wheel's copy
_REPO_CONFIGS = Path(__file__).resolve().parents[3] / "configs" / "swimmers"       # a checkout's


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

    @property
    def rest_reach(self) -> float:
        """Farthest capsule point from the centre of mass at rest (m): what the fluid window must hold."""
        poses = rest_link_poses(self)
        masses = [link.density * link.area for link in self.links]
        centres = [_apply(p, ((l.a[0] + l.b[0]) / 2, (l.a[1] + l.b[1]) / 2)) for p, l in zip(poses, self.links)]
        total = sum(masses)
        cx = sum(m * c[0] for m, c in zip(masses, centres)) / total
        cy = sum(m * c[1] for m, c in zip(masses, centres)) / total
        return max(math.hypot(x - cx, y - cy) + link.radius
                   for pose, link in zip(poses, self.links) for x, y in (_apply(pose, link.a), _apply(pose, link.b)))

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


def limb_roots(spec: SwimmerSpec) -> list[tuple[int, int]]:
    """Per joint of ``spec``: (the index of the joint that hangs its chain on the root link, how many
    joints below that one it is). A joint on the root link is its own root at depth 0. Joints come
    depth-first (the schema's rule), so one pass down the list is enough."""
    root = spec.links[0].name
    by_child = {j.child: i for i, j in enumerate(spec.joints)}
    out: list[tuple[int, int]] = []
    for j in spec.joints:
        if j.parent == root:
            out.append((len(out), 0))
        else:
            k, d = out[by_child[j.parent]]
            out.append((k, d + 1))
    return out


# ---------------------------------------------------------------------------------------------
# The schema: every field, its unit, its allowed range and its rule for 0 and negative values.
# docs/swimmer_config.md explains where the bounds come from (grid, time step, body solver).

@dataclass(frozen=True)
class Field:
    path: str                 # as error messages name it, with [i] for a list index
    unit: str                 # "" for names and lists
    low: float | None         # inclusive numeric range (None: not a number)
    high: float | None
    default: str              # "required" or the value used when the field is absent
    zero: str                 # the rule for 0 and negative values
    meaning: str


_NAME_RULE = "1-64 characters from A-Z a-z 0-9 _ . -"
_LENGTH_ZERO = "0 and negative allowed (a coordinate)"
FIELDS: dict[str, Field] = {f.path: f for f in (
    Field("name", "", None, None, "required", "-", f"swimmer name ({_NAME_RULE})"),
    Field("description", "", None, None, '""', "-", "free text, at most 1000 characters"),
    Field("density", "kg/m²", 10.0, 30000.0, "1000", "rejected: a body needs positive mass",
          "default mass per unit area of every link (2D; water is 1000)"),
    Field("links", "", None, None, "required", "-", "2 to 64 links, one capsule each; links[0] is the root, "
          "its frame the swimmer's (+x forward)"),
    Field("links[i].name", "", None, None, "required", "-", f"unique link name ({_NAME_RULE})"),
    Field("links[i].capsule.from", "m", -10.0, 10.0, "required", _LENGTH_ZERO,
          "[x, y] of one end of the capsule's segment, in the link frame (from = to makes a disc)"),
    Field("links[i].capsule.to", "m", -10.0, 10.0, "required", _LENGTH_ZERO, "[x, y] of the other end"),
    Field("links[i].capsule.radius", "m", 1e-4, 5.0, "required",
          "rejected: a capsule without width has no area, hence no mass",
          "capsule radius; thinner than a fluid cell still simulates (see below)"),
    Field("links[i].density", "kg/m²", 10.0, 30000.0, "top-level density", "rejected: a link needs positive mass",
          "this link's mass per unit area"),
    Field("joints", "", None, None, "required", "-",
          "one hinge per non-root link (len(links) - 1), listed from the root outwards, depth-first"),
    Field("joints[i].name", "", None, None, "required", "-", f"unique joint name ({_NAME_RULE})"),
    Field("joints[i].parent", "", None, None, "required", "-",
          "link the hinge sits on (attached by an earlier joint; joints listed depth-first)"),
    Field("joints[i].child", "", None, None, "required", "-", "link the hinge moves (not the root, one parent only)"),
    Field("joints[i].anchor", "m", -10.0, 10.0, "required", _LENGTH_ZERO,
          "[x, y] of the hinge in the parent's frame; the child's frame origin"),
    Field("joints[i].rest_angle", "rad", -math.pi, math.pi, "0",
          "0: the child continues the parent's direction; negative: turned clockwise",
          "child's orientation relative to the parent at joint angle 0"),
    Field("joints[i].limits", "rad", -math.pi, math.pi, "required",
          "0 and negative allowed; lower = upper locks the hinge at that angle (its action does nothing)",
          "[lower, upper] joint angle range, lower ≤ upper; actions 0..1 map onto it"),
    Field("joints[i].torque_limit", "N·m", 1e-4, 1e7, "required",
          "rejected (a hinge that can never push); for a passive hinge set kp: 0",
          "largest servo spring torque (per metre of depth, 2D)"),
    Field("joints[i].kp", "N·m/rad", 0.0, 1e7, "required",
          "0: passive hinge (no position servo; the action has no effect); negative rejected (pushes away "
          "from the target)", "stable-PD stiffness towards the action's target angle"),
    Field("joints[i].kd", "N·m·s/rad", 0.0, 1e6, "required",
          "0: no servo damping (stable PD stays stable); negative rejected (would add energy)",
          "stable-PD damping of the joint velocity"),
    Field("gait_priors.mirror", "", None, None, "none", "-",
          "groups of ≥ 2 distinct joint names whose angles the gait learner ties with opposite signs"),
    Field("gait_priors.sync", "", None, None, "none", "-", "groups of ≥ 2 distinct joint names tied with equal angles"),
)}

# Limits on the whole body (derived in docs/swimmer_config.md) and on the file.
MIN_LENGTH, MAX_LENGTH = 0.02, 10.0  # total length h (m): viscosity sub-steps / divergence speed
MAX_REACH = 1.0                      # rest reach from the centre of mass, in units of h (window: ±1.5 h)
MIN_LINKS, MAX_LINKS = 2, 64
MAX_FILE_BYTES = 64 * 1024
MAX_DEPTH = 16                       # nested lists/mappings (the schema needs 5)
MAX_NAME, MAX_DESCRIPTION = 64, 1000
_NAME = re.compile(r"[A-Za-z0-9_.-]{1,%d}" % MAX_NAME)
_KEY = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")  # keys shown bare in field paths; others as repr()


def _fmt(x: float) -> str:
    if abs(x) == math.pi:
        return "π" if x > 0 else "-π"
    return f"{x:g}"


def reference_table() -> str:
    """FIELDS as the markdown table of docs/swimmer_config.md (a test keeps the two equal)."""
    rows = ["| field | unit | range | default | 0 and negative | meaning |", "| --- | --- | --- | --- | --- | --- |"]
    for f in FIELDS.values():
        rng = f"[{_fmt(f.low)}, {_fmt(f.high)}]" if f.low is not None else "-"
        rows.append(f"| `{f.path}` | {f.unit or '-'} | {rng} | {f.default} | {f.zero} | {f.meaning} |")
    return "\n".join(rows) + "\n"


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
            self.fail(where or "(file)", f"expected a mapping, got {type(value).__name__}")
        for key in value:
            if key not in allowed:
                shown = _key_text(key)
                self.fail(f"{where}.{shown}" if where else shown, f"unknown key (allowed: {', '.join(sorted(allowed))})")
        for key in required:
            if key not in value:
                self.fail(f"{where}.{key}" if where else key, "missing required field")
        return value

    def sequence(self, where, value, low, high, what):
        if not isinstance(value, list):
            self.fail(where, f"expected a list of {what}, got {type(value).__name__}")
        if not low <= len(value) <= high:
            self.fail(where, f"{len(value)} {what}: allowed {low} to {high}")
        return value

    def number(self, where, value, key):
        """A finite number inside FIELDS[key]'s range."""
        f = FIELDS[key]
        try:
            ok = not isinstance(value, bool) and isinstance(value, (int, float)) and math.isfinite(value)
        except OverflowError:  # an integer too large for a float
            ok = False
        if not ok:
            self.fail(where, f"expected a finite number in {f.unit}, got {_short(value)}")
        x = float(value)
        if not f.low <= x <= f.high:
            self.fail(where, f"{x:g} {f.unit} is outside the allowed range [{_fmt(f.low)}, {_fmt(f.high)}] {f.unit}"
                             + (f" (0 and negative: {f.zero})" if x <= 0 <= f.low else ""))
        return x

    def point(self, where, value, key):
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            self.fail(where, f"expected [x, y], got {_short(value)}")
        return (self.number(f"{where}[0]", value[0], key), self.number(f"{where}[1]", value[1], key))

    def name(self, where, value):
        if not isinstance(value, str) or not _NAME.fullmatch(value):
            self.fail(where, f"expected a name of {_NAME_RULE}, got {_short(value)}")
        return value


def _key_text(key) -> str:
    """A mapping key as a field path shows it: a plain name bare, other text quoted, the rest as text."""
    if isinstance(key, str):
        return key if _KEY.fullmatch(key) and len(key) <= 64 else repr(key if len(key) <= 40 else key[:40] + "...")
    return str(key)


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def parse_swimmer(data, source: str = "<config>") -> SwimmerSpec:
    c = _Checker(source)
    c.mapping("", data, _TOP_KEYS, ("name", "links", "joints"))
    name = c.name("name", data["name"])
    description = data.get("description")
    if description is None:
        description = ""
    if not isinstance(description, str) or len(description) > MAX_DESCRIPTION:
        c.fail("description", f"expected text of at most {MAX_DESCRIPTION} characters, got {_short(description)}")
    default_density = c.number("density", data.get("density", 1000.0), "density")
    raw_links = c.sequence("links", data["links"], MIN_LINKS, MAX_LINKS, "links")
    links, seen = [], set()
    for i, raw in enumerate(raw_links):
        w = f"links[{i}]"
        c.mapping(w, raw, _LINK_KEYS, ("name", "capsule"))
        lname = c.name(f"{w}.name", raw["name"])
        if lname in seen:
            c.fail(f"{w}.name", f"duplicate link name {lname!r}")
        seen.add(lname)
        cap = c.mapping(f"{w}.capsule", raw["capsule"], _CAPSULE_KEYS, ("from", "to", "radius"))
        a = c.point(f"{w}.capsule.from", cap["from"], "links[i].capsule.from")
        b = c.point(f"{w}.capsule.to", cap["to"], "links[i].capsule.to")
        radius = c.number(f"{w}.capsule.radius", cap["radius"], "links[i].capsule.radius")
        density = default_density if "density" not in raw else c.number(f"{w}.density", raw["density"], "links[i].density")
        links.append(LinkSpec(lname, a, b, radius, density))
    raw_joints = data["joints"]
    if not isinstance(raw_joints, list):
        c.fail("joints", f"expected a list, got {type(raw_joints).__name__}")
    if len(raw_joints) > len(links) - 1:
        c.fail("joints", f"{len(raw_joints)} joints for {len(links)} links: every link but the root has exactly one parent joint")
    joints, attached, joint_names = [], {links[0].name}, set()
    # The links from the root to the child of the joint just listed. The body solver (Pinocchio) numbers a
    # joint's descendants right after it, so each joint must hang on a link of this chain (depth-first).
    chain = [links[0].name]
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
        if parent not in chain:
            c.fail(f"{w}.parent", f"link {parent!r} was attached before another branch was listed: list the "
                                  f"joints depth-first, each link's joints right after the joint that attaches it")
        del chain[chain.index(parent) + 1:]
        chain.append(child)
        attached.add(child)
        limits = raw["limits"]
        if not isinstance(limits, (list, tuple)) or len(limits) != 2:
            c.fail(f"{w}.limits", f"expected [lower, upper], got {_short(limits)}")
        lower = c.number(f"{w}.limits[0]", limits[0], "joints[i].limits")
        upper = c.number(f"{w}.limits[1]", limits[1], "joints[i].limits")
        if lower > upper:
            c.fail(f"{w}.limits", f"lower ({lower}) > upper ({upper})")
        joints.append(
            JointSpec(
                jname, parent, child, c.point(f"{w}.anchor", raw["anchor"], "joints[i].anchor"),
                c.number(f"{w}.rest_angle", raw.get("rest_angle", 0.0), "joints[i].rest_angle"), lower, upper,
                c.number(f"{w}.torque_limit", raw["torque_limit"], "joints[i].torque_limit"),
                c.number(f"{w}.kp", raw["kp"], "joints[i].kp"),
                c.number(f"{w}.kd", raw["kd"], "joints[i].kd"),
            )
        )
    unattached = [l.name for l in links if l.name not in attached]
    if unattached:
        c.fail("joints", f"links without a parent joint: {', '.join(unattached)}")
    priors = {"mirror": [], "sync": []}
    if "gait_priors" in data and data["gait_priors"] is not None:
        raw = c.mapping("gait_priors", data["gait_priors"], _PRIOR_KEYS, ())
        for kind in sorted(_PRIOR_KEYS):
            groups = raw.get(kind)
            groups = [] if groups is None else c.sequence(f"gait_priors.{kind}", groups, 0, len(joints), "groups")
            for gi, group in enumerate(groups):
                if not isinstance(group, list) or not 2 <= len(group) <= len(joints):
                    c.fail(f"gait_priors.{kind}[{gi}]", f"expected a list of 2 to {len(joints)} joint names")
                for jn in group:
                    if not isinstance(jn, str) or jn not in joint_names:
                        c.fail(f"gait_priors.{kind}[{gi}]", f"no joint named {_short(jn)}")
                if len(set(group)) != len(group):
                    c.fail(f"gait_priors.{kind}[{gi}]", "a joint is named twice")
                priors[kind].append(list(group))
    spec = SwimmerSpec(name, description, tuple(links), tuple(joints), priors, source)
    _check_body(c, spec)
    return spec


def _check_body(c: _Checker, spec: SwimmerSpec):
    """Whole-body limits: the size the grid and time step handle, and a rest pose the window holds."""
    h = spec.total_length
    if not MIN_LENGTH <= h <= MAX_LENGTH:
        c.fail("links", f"the swimmer's length at rest is {h:.4g} m; allowed {MIN_LENGTH:g} to {MAX_LENGTH:g} m "
                        "(head-to-tail extent along the root's x axis)")
    reach = spec.rest_reach
    if reach > MAX_REACH * h:
        c.fail("joints", f"at rest the body reaches {reach:.4g} m from its centre of mass, more than its length "
                         f"({h:.4g} m): the fluid window (3 lengths wide) could not hold it; check anchors and rest angles")
    _check_limb_sides(c, spec)


def _check_limb_sides(c: _Checker, spec: SwimmerSpec):
    """A limb (the chain below a joint anchored on the root link off its midline) stays on its anchor's
    side of the midline at rest. A leg drawn across the body, through it and its partner, is a rest angle
    off by half a turn (every link hangs from its joint along its own -x axis): the fluid sees limbs
    overlapping the body, and the swimmer strokes the wrong way."""
    poses = dict(zip(spec.link_names, rest_link_poses(spec)))
    links = {l.name: l for l in spec.links}
    roots = limb_roots(spec)
    for i, j in enumerate(spec.joints):
        if roots[i][1] != 0 or abs(j.anchor[1]) <= 1e-9:
            continue
        side = math.copysign(1.0, j.anchor[1])
        for name in (spec.joints[m].child for m, (k, _) in enumerate(roots) if k == i):
            link = links[name]
            for end in (link.a, link.b):
                y = _apply(poses[name], end)[1]
                if side * y < -link.radius:
                    c.fail(f"joints[{i}].rest_angle", f"{j.name}: at rest its limb's link {name} reaches y = {y:.3g} m, across "
                           f"the root's midline from its anchor (y = {j.anchor[1]:g} m); links hang along their -x "
                           "axis from the joint, so check the rest angle (half a turn off?)")


# ---------------------------------------------------------------------------------------------
# Reading files: size cap before parsing, UTF-8, one document built from the YAML event stream
# (no recursion) with a depth limit, no anchors/aliases (they let a small file stand for a huge
# one), no duplicate or complex keys. Scalars resolve as yaml.safe_load resolves them.

_CORE_TAGS = {"tag:yaml.org,2002:" + t for t in ("str", "int", "float", "bool", "null", "seq", "map")}
_RESOLVER = yaml.resolver.Resolver()
_CONSTRUCT = yaml.constructor.SafeConstructor()
_Loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


_STR = "tag:yaml.org,2002:str"
_FLOAT_12 = re.compile(r"[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?")  # YAML 1.2 floats


def _scalar(ev: ScalarEvent):
    tag = ev.tag if ev.tag not in (None, "!") else _RESOLVER.resolve(yaml.ScalarNode, ev.value, ev.implicit)
    if tag == _STR and ev.tag is None and not ev.style and _FLOAT_12.fullmatch(ev.value):
        return float(ev.value)  # plain 1e-3: YAML 1.1 (and so safe_load) would read text
    if tag in _CORE_TAGS or tag == "tag:yaml.org,2002:timestamp":
        return _CONSTRUCT.yaml_constructors[tag](_CONSTRUCT, yaml.ScalarNode(tag, ev.value))
    raise yaml.YAMLError(f"unsupported tag {tag}")


def _compose(text: str, source: str):
    """The document's data from the event stream; raises SwimmerConfigError on what configs may not use."""
    def fail(ev, msg):
        line = f"line {ev.start_mark.line + 1}: " if ev.start_mark else ""
        raise SwimmerConfigError(f"{source}: (file): {line}{msg}")

    root, stack, documents = None, [], 0  # stack entries: [container, key or _KEY (awaiting a key), seen keys]
    _KEY = object()
    for ev in yaml.parse(text, Loader=_Loader):
        if isinstance(ev, DocumentStartEvent):
            documents += 1
            if documents > 1:
                fail(ev, "more than one YAML document")
            continue
        if isinstance(ev, AliasEvent) or getattr(ev, "anchor", None):
            fail(ev, "YAML anchors and aliases are not supported in swimmer configs")
        if isinstance(ev, (ScalarEvent, CollectionStartEvent)):
            if isinstance(ev, CollectionStartEvent) and ev.tag not in (None, "!") and ev.tag not in _CORE_TAGS:
                fail(ev, f"unsupported tag {ev.tag}")
            if isinstance(ev, ScalarEvent):
                try:
                    value = _scalar(ev)
                except (yaml.YAMLError, ValueError, OverflowError) as e:
                    fail(ev, f"cannot read {_short(ev.value)}: {e}")
            else:
                value = {} if isinstance(ev, MappingStartEvent) else []
            if stack:
                top = stack[-1]
                if isinstance(top[0], list):
                    top[0].append(value)
                elif top[1] is _KEY:
                    if not isinstance(ev, ScalarEvent):
                        fail(ev, "mapping keys must be plain names")
                    if value in top[2]:
                        fail(ev, f"duplicate key {_short(value)}")
                    top[2].add(value)
                    top[1] = value
                else:
                    top[0][top[1]] = value
                    top[1] = _KEY
            else:
                root = value
            if isinstance(ev, (SequenceStartEvent, MappingStartEvent)):
                if len(stack) >= MAX_DEPTH:
                    fail(ev, f"nested deeper than {MAX_DEPTH} levels")
                stack.append([value, _KEY, set()])
        elif isinstance(ev, CollectionEndEvent):
            stack.pop()
    return root


def read_config_file(path: Path):
    """The parsed YAML of one config file; every failure is a SwimmerConfigError naming the file."""
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise SwimmerConfigError(f"{path}: (file): {size} bytes; a swimmer config may have at most {MAX_FILE_BYTES}")
        with path.open("rb") as f:
            raw = f.read(MAX_FILE_BYTES + 1)  # bounded even where stat lies (pipes, devices)
    except OSError as e:
        raise SwimmerConfigError(f"{path}: (file): cannot read: {e}") from e
    if len(raw) > MAX_FILE_BYTES:
        raise SwimmerConfigError(f"{path}: (file): more than {MAX_FILE_BYTES} bytes")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise SwimmerConfigError(f"{path}: (file): not UTF-8 text (byte 0x{raw[e.start]:02x} at offset {e.start})") from e
    try:
        return _compose(text, str(path))
    except yaml.YAMLError as e:
        raise SwimmerConfigError(f"{path}: (file): not valid YAML: {e}") from e
    except (RecursionError, MemoryError, ValueError) as e:
        if isinstance(e, SwimmerConfigError):
            raise
        raise SwimmerConfigError(f"{path}: (file): cannot read: {type(e).__name__}: {e}") from e


def config_dir() -> Path:
    """Where shipped swimmers are found: $SWIMKIT_SWIMMERS, else the installed package's copy
    (swimkit/configs/swimmers, installed by the top-level CMakeLists.txt), else the checkout's configs/."""
    if os.environ.get("SWIMKIT_SWIMMERS"):
        return Path(os.environ["SWIMKIT_SWIMMERS"])
    return _PACKAGED_CONFIGS if _PACKAGED_CONFIGS.is_dir() else _REPO_CONFIGS


def available_swimmers() -> list[str]:
    return sorted(p.stem for p in config_dir().glob("*.yaml"))


def config_path(name_or_path: str | os.PathLike) -> Path:
    """The config file of a shipped swimmer's name (``five_link``) or a YAML path as given."""
    path = Path(name_or_path)
    if not path.suffix:
        path = config_dir() / f"{name_or_path}.yaml"
        if not path.exists():
            raise SwimmerConfigError(f"unknown swimmer {str(name_or_path)!r}; shipped: {', '.join(available_swimmers())}")
    return path


def load_swimmer(name_or_path: str | os.PathLike) -> SwimmerSpec:
    """Loads a shipped swimmer by name (``five_link``) or any YAML file by path."""
    path = config_path(name_or_path)
    return parse_swimmer(read_config_file(path), str(path))
