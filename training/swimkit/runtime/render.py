"""School scenes built in the runtime library: a school of one controller on a looped path among
circles and walls, members spread over the controller's feasible domain.

Takes a controller file (its swimmer's capsules come from the file's geometry) and a ``SchoolLayout``
(the demo's ``DEMO`` by default; ``swimkit.evaluate.scenes`` holds the others); hands on a world with the
school in it (``build``). ``swimkit render-school`` (``swimkit.evaluate.school``) runs and draws it:

    swimkit render-school --out out/demo/school.gif

Members start from different states drawn from the controller's feasible domain (its sidecar), so their
gaits are out of step from the first frame.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from swimkit.export.domain import Domain
from swimkit.export import contract as C

from . import Controller, World

# The scene for a swimmer of REFERENCE_LENGTH metres; it is scaled by the controller's body length.
REFERENCE_LENGTH = 0.8
CIRCLES = [(3.6, 0.3, 0.9), (7.2, -1.0, 0.8), (5.0, 2.6, 0.6)]
FLOOR, CEILING = -3.0, 3.6                      # walls: solid below y = FLOOR and above y = CEILING
PATH = [(10.5, -0.5), (10.5, 2.0), (-1.0, 2.0), (-1.0, -1.5)]
VIEW = (-3.0, 12.5, -3.6, 4.2)
SEPARATION_BL = 0.6                             # school separation_radius: a gap between bodies, body lengths
STATE_TRIES = 4                                 # start states tried at a place of a layout with a clearance


@dataclass(frozen=True)
class SchoolSteering:
    """Which of the runtime's school steering a scene's school uses (``build``); the defaults are the
    runtime's, the others are there for comparisons."""
    body: bool = True              # body-aware separation and avoidance (swk_body_steering); False: root points
    resolve: bool = True           # contact resolution after each tick (needs ``body``)
    path_following: bool = True    # swk_path_following; False: the school's centre walks the waypoints

    def label(self) -> str:
        """How the quality lines name it: root / body / body+resolve, ", centre waypoints" without following."""
        name = "root" if not self.body else ("body+resolve" if self.resolve else "body")
        return name + ("" if self.path_following else ", centre waypoints")


def body_length(ctrl: Controller) -> float:
    """Sum of the capsules' segment lengths plus the widest diameter: the swimmer's length at rest."""
    caps = ctrl.links()
    return float(np.hypot(caps[:, 2] - caps[:, 0], caps[:, 3] - caps[:, 1]).sum() + 2 * caps[:, 4].max())


def domain_states(model: str, count: int, seed: int) -> np.ndarray | None:
    """``count`` states of the controller's feasible-domain sample (None without a sidecar)."""
    side = Controller.load(model, allow_missing_domain=True)
    name = side.metadata(C.META_DOMAIN_FILE)
    side.close()
    path = Path(model).parent / name if name else None
    if path is None or not path.is_file():
        return None
    d = Domain.from_bytes(path.read_bytes())
    pick = np.random.default_rng(seed).choice(d.points.shape[0], count)
    return (d.points[pick] @ d.components) * d.scale + d.mean


@dataclass(frozen=True)
class SchoolLayout:
    """A school scene's geometry in scene units: obstacles, the looped path, the view and where members
    start. ``unit`` says what a scene unit is for a swimmer of body length L: ``"reference"`` is a metre
    for a swimmer of ``REFERENCE_LENGTH`` (scaled by max(1, L / REFERENCE_LENGTH), the demo's),
    ``"body"`` is L. Members start in staggered rows of ``columns`` from ``origin`` (scene units) plus
    ``offset_bl`` (body lengths), nose to tail ``along_bl`` body lengths apart and ``across_bl`` across,
    jittered by ``jitter_bl``, headings ``heading`` ± ``heading_jitter``; ``clearance_bl`` > 0 skips a place
    where the body would come closer than that to an obstacle or another member (0: every place is taken)."""
    circles: tuple            # (cx, cy, r)
    half_planes: tuple        # (nx, ny, offset): solid where n·p < offset
    path: tuple               # looped path points (x, y)
    view: tuple               # x0, x1, y0, y1
    origin: tuple
    columns: int
    unit: str = "reference"
    offset_bl: tuple = (0.0, 0.0)
    along_bl: float = 1.45
    across_bl: float = 0.7
    jitter_bl: float = 0.05
    heading: float = 0.0
    heading_jitter: float = 0.2
    clearance_bl: float = 0.0

    def scale(self, length: float) -> float:
        """Metres per scene unit for a swimmer of body length ``length``."""
        return length if self.unit == "body" else max(1.0, length / REFERENCE_LENGTH)

    def circles_m(self, length: float) -> list:
        s = self.scale(length)
        return [(x * s, y * s, r * s) for x, y, r in self.circles]

    def half_planes_m(self, length: float) -> list:
        s = self.scale(length)
        return [(nx, ny, off * s) for nx, ny, off in self.half_planes]

    def path_m(self, length: float) -> np.ndarray:
        return np.array(self.path, float) * self.scale(length)

    def view_m(self, length: float) -> tuple:
        return tuple(v * self.scale(length) for v in self.view)

    def places(self, length: float, rng: np.random.Generator, count: int):
        """The first ``count`` start places x, y, heading (metres), row by row."""
        s = self.scale(length)
        for place in range(count):
            row, col = divmod(place, self.columns)
            x = self.origin[0] * s + (self.offset_bl[0] + (col + 0.5 * (row % 2)) * self.along_bl) * length \
                + rng.uniform(-self.jitter_bl, self.jitter_bl) * length
            y = self.origin[1] * s + (self.offset_bl[1] + row * self.across_bl) * length \
                + rng.uniform(-self.jitter_bl, self.jitter_bl) * length
            yield x, y, self.heading + rng.uniform(-self.heading_jitter, self.heading_jitter)


def _body_points(links: np.ndarray, caps: np.ndarray) -> np.ndarray:
    """(points, 3): x, y and radius of points every few centimetres along each capsule of a body at link
    frames (links, 3)."""
    out = []
    for (x, y, a), (p0x, p0y, p1x, p1y, r) in zip(links, caps):
        c, s = math.cos(a), math.sin(a)
        for u in np.linspace(0.0, 1.0, max(2, int(math.hypot(p1x - p0x, p1y - p0y) / 0.03) + 1)):
            px, py = p0x + u * (p1x - p0x), p0y + u * (p1y - p0y)
            out.append((x + c * px - s * py, y + s * px + c * py, r))
    return np.array(out)


def _clear(pts: np.ndarray, placed: list, margin: float, circles, planes) -> bool:
    """Whether a body's points keep ``margin`` from every obstacle and every body in ``placed`` (point
    sets near enough to matter)."""
    xy, r = pts[:, :2], pts[:, 2]
    for cx, cy, rad in circles:
        if np.any(np.hypot(xy[:, 0] - cx, xy[:, 1] - cy) - r < rad + margin):
            return False
    for nx, ny, off in planes:
        if np.any(xy @ np.array([nx, ny]) - r < off + margin):
            return False
    for other in placed:
        d = np.linalg.norm(xy[:, None] - other[None, :, :2], axis=-1) - r[:, None] - other[None, :, 2]
        if d.min() < margin:
            return False
    return True


# The demo's scene (swimkit render-school): the path between three rocks and two walls.
DEMO = SchoolLayout(circles=tuple(CIRCLES), half_planes=((0.0, 1.0, FLOOR), (0.0, -1.0, -CEILING)),
                    path=tuple(PATH), view=VIEW, origin=(-3.0, -2.45), offset_bl=(0.2, 0.0), columns=4)


def school_speed(ctrl: Controller, speed: float = 0.0) -> float:
    """The speed a school of ``ctrl`` is commanded: ``speed``, else the controller's nominal speed
    (else 0.4 m/s)."""
    return speed or float(ctrl.info["nominal_speed"]) or 0.4


def build(model: str, members: int, seed: int, speed: float = 0.0, layout: SchoolLayout = DEMO,
          steering: SchoolSteering = SchoolSteering()):
    """A world with a school of ``members`` swimmers of ``model`` in ``layout`` (the demo's by default),
    on its looped path, steered as ``steering`` says; returns (controller, world, member ids, metres per
    scene unit)."""
    ctrl = Controller.load(model)
    world = World(projection=True)
    speed = school_speed(ctrl, speed)
    length = body_length(ctrl)
    k = max(1.0, length / REFERENCE_LENGTH)
    # A learned swimmer turns in seconds, not instantly: strong alignment and a firm pull toward the path
    # keep the school from chasing its members' every sideways push. Separation and avoidance measure
    # gaps between bodies (the runtime's body steering).
    school = world.create_school(speed=speed, neighbor_radius=1.6 * k, separation_radius=SEPARATION_BL * length,
                                 w_separation=0.8, w_alignment=1.6, w_cohesion=0.3, w_goal=1.6,
                                 w_avoid=4.0, avoid_distance=1.3 * k)
    world.set_school_body_steering(school, enabled=steering.body, resolve=steering.body and steering.resolve)
    if not steering.path_following:
        world.set_school_path_following(school, enabled=0)
    rng = np.random.default_rng(seed)
    tries = STATE_TRIES if layout.clearance_bl > 0 else 1
    states = domain_states(model, members * tries, seed)
    ids: list = []
    circles, planes = layout.circles_m(length), layout.half_planes_m(length)
    caps, placed, roots, used = ctrl.links(), [], [], 0
    # Rows of bodies nose to tail with room between them, staggered, all facing the path's first leg. With
    # a clearance, a place where the body (bent as its start state has it) comes too close to an obstacle
    # or another body is tried with the next states, then left empty.
    for x, y, h in layout.places(length, rng, members * (3 if tries > 1 else 1)):
        if len(ids) == members:
            break
        near = [placed[i] for i in np.flatnonzero(np.hypot(*(np.array(roots) - (x, y)).T) < 2.5 * length)] \
            if roots else []
        for _ in range(tries):
            state = None if states is None else states[used % len(states)]
            used += 1
            sid = world.add_swimmer(ctrl, x=x, y=y, heading=h, state=state)
            if tries == 1:
                break
            pts = _body_points(world.links(sid), caps)
            if _clear(pts, near, layout.clearance_bl * length, circles, planes):
                placed.append(pts)
                roots.append((x, y))
                break
            world.remove_swimmer(sid)    # the last one added: the others keep their order
            sid = None
        if sid is not None:
            ids.append(sid)
            world.add_member(school, sid)
    if len(ids) < members:
        world.close()
        ctrl.close()
        raise ValueError(f"the layout holds fewer than {members} members")
    for cx, cy, r in circles:
        world.add_circle(cx, cy, r)
    for nx, ny, off in planes:
        world.add_half_plane(nx, ny, off)
    world.set_school_path(school, layout.path_m(length), loop=True)
    return ctrl, world, ids, layout.scale(length)
