"""The scenes a game puts a swimmer in, as data both sides of an evaluation run identically.

Takes a controller's or policy's pace (its nominal speed, m/s) and whether it takes a speed command;
hands on ``Scene`` values: a name, a length in seconds, and the commands that start at given times.

    straight_050 / straight_100 / straight_125   straight ahead (+x) at ½, 1 and 1¼ of the pace
    directions                                   16 goal directions from rest at the pace, 10 s each
    commands                                     60 s of a seeded sequence: a new direction (and, for a
                                                 swimmer that takes speed, a new speed in ½–1¼ of the
                                                 pace) at random every 0.5–3 s
    path                                         the designer path (curves and a U-turn) at the pace
    school                                       the demo's school scene (``swimkit.runtime.render``):
                                                 16 members along the looped path around the obstacles,
                                                 120 s; runtime only
    dense_school                                 100 members in a 10 x 10 body-length box (four walls)
                                                 around two rocks, on a looped path around them, 120 s;
                                                 runtime only (``school_scenes``)

A command is ``Command(time_s, kind, args)``: ``direction`` (dx, dy, speed) or ``path`` (points (k, 2),
speed). The runtime takes them through its API (``set_direction``, ``set_path``); the teacher in the
fluid, which has no path follower, steers toward the path with ``path_direction`` (the same look-ahead
the search baseline uses).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

STRAIGHT_FACTORS = (0.5, 1.0, 1.25)
STRAIGHT_SECONDS = 20.0
DIRECTIONS = 16
DIRECTION_SECONDS = 10.0
COMMAND_SECONDS = 60.0
COMMAND_GAP_S = (0.5, 3.0)      # the time between two changes of command
COMMAND_SPEED = (0.5, 1.25)     # the speed asked, as a share of the pace, of a swimmer that takes speed
COMMAND_SEED = 11
PATH_LOOKAHEAD_M = 0.4          # how far ahead on the path the teacher steers
PATH_SLACK = 1.5                # time on the path: this times what its length takes at the pace ...
PATH_FLOOR_S = 60.0             # ... and at least this
SCHOOL_SECONDS = 120.0
SCHOOL_MEMBERS = 16
DENSE_MEMBERS = 100
DENSE_BOX_BL = 10.0             # the dense school's box side, body lengths, for DENSE_MEMBERS members
STARTUP_S = 2.0                 # the first seconds of every scene, not measured: the start from rest


@dataclass(frozen=True)
class Command:
    time_s: float
    kind: str                   # "direction" | "path"
    args: tuple


@dataclass(frozen=True)
class Scene:
    name: str
    seconds: float
    commands: tuple[Command, ...] = ()
    runs: tuple[tuple[Command, ...], ...] = ()   # several runs side by side (directions), else one
    meta: dict[str, Any] = field(default_factory=dict)

    def steps(self, dt: float) -> int:
        """Control steps of the scene at a side's control period ``dt`` (the controller's, the task's)."""
        return int(round(self.seconds / dt))

    def run_commands(self) -> tuple[tuple[Command, ...], ...]:
        """The command list of every run of the scene."""
        return self.runs or (self.commands,)


@dataclass(frozen=True)
class SchoolScene:
    """A school scene: ``members`` of one controller for ``seconds`` in ``layout`` (a
    ``swimkit.runtime.render.SchoolLayout``: obstacles, looped path, start rows, in scene units)."""
    name: str
    members: int
    seconds: float
    layout: Any


def dense_layout(members: int = DENSE_MEMBERS) -> Any:
    """The dense school's box, in body lengths: four walls around a square of ``DENSE_BOX_BL`` body lengths
    for ``DENSE_MEMBERS`` members (its side grows as the square root of ``members``, so the density stays),
    two rocks side by side in the middle and a looped path around them 2/10 of the side in from the walls;
    members start in staggered rows filling the box, 1.2 body lengths nose to tail and 0.56 across, all
    heading +x, each body (bent as its start state has it) kept 0.05 body lengths clear of the rocks, the walls
    and the others."""
    from swimkit.runtime.render import SchoolLayout   # the evaluation imports the runtime, not the reverse

    b = DENSE_BOX_BL * math.sqrt(members / DENSE_MEMBERS)
    u = b / DENSE_BOX_BL                 # the 10-body-length box's unit: rocks and path scale with the box
    walls = ((1.0, 0.0, 0.0), (-1.0, 0.0, -b), (0.0, 1.0, 0.0), (0.0, -1.0, -b))
    path = ((0.8 * b, 0.2 * b), (0.8 * b, 0.8 * b), (0.2 * b, 0.8 * b), (0.2 * b, 0.2 * b))
    return SchoolLayout(circles=((0.38 * b, 0.5 * b, 0.8 * u), (0.62 * b, 0.5 * b, 0.8 * u)), half_planes=walls,
                        path=path, view=(-0.3 * u, b + 0.3 * u, -0.3 * u, b + 0.3 * u), origin=(0.0, 0.0), unit="body",
                        columns=max(1, int((b - 1.3) / 1.2)), offset_bl=(1.15, 0.35), along_bl=1.2, across_bl=0.56,
                        jitter_bl=0.03, heading_jitter=0.1, clearance_bl=0.05)


def school_scenes() -> dict[str, SchoolScene]:
    """The school scenes by name: ``school`` (the demo's, ``swimkit.runtime.render.DEMO``) and
    ``dense_school``; both run in the runtime only, for ``SCHOOL_SECONDS``."""
    from swimkit.runtime.render import DEMO

    return {"school": SchoolScene("school", SCHOOL_MEMBERS, SCHOOL_SECONDS, DEMO),
            "dense_school": SchoolScene("dense_school", DENSE_MEMBERS, SCHOOL_SECONDS, dense_layout())}


def unit(angle: float) -> tuple[float, float]:
    return (math.cos(angle), math.sin(angle))


def designer_path(scale: float = 1.0) -> np.ndarray:
    """Waypoints (every ~10 cm) of the designer path from the origin along +x: an S-curve, a U-turn of
    radius 1.5 m and a straight way back; ``scale`` stretches it."""
    s = np.linspace(0, 4.0, 41)
    s_curve = np.stack([s, 0.6 * np.sin(s * math.pi / 2.0)], 1)
    a = np.linspace(-math.pi / 2, math.pi / 2, 48)
    u = np.stack([4.0 + 1.5 * np.cos(a), 1.5 + 1.5 * np.sin(a)], 1)
    back = np.stack([np.linspace(4.0, 0.0, 41), np.full(41, 3.0)], 1)
    return np.concatenate([s_curve[1:], u[1:], back[1:]]) * scale


def path_seconds(points: np.ndarray, pace: float) -> float:
    """Seconds a scene allows on ``points`` from the origin at ``pace``."""
    legs = np.diff(np.concatenate([[[0.0, 0.0]], points]), axis=0)
    return max(PATH_FLOOR_S, PATH_SLACK * float(np.linalg.norm(legs, axis=1).sum()) / max(pace, 1e-3))


def command_sequence(pace: float, takes_speed: bool, seconds: float = COMMAND_SECONDS,
                     seed: int = COMMAND_SEED) -> tuple[Command, ...]:
    """The seeded sequence of the ``commands`` scene: a uniform direction and gap per change; a speed
    uniform in ``COMMAND_SPEED`` × pace when the swimmer takes speed, else the pace."""
    rng = np.random.default_rng(seed)
    out, t = [], 0.0
    while t < seconds:
        angle = float(rng.uniform(-math.pi, math.pi))
        factor = float(rng.uniform(*COMMAND_SPEED))   # drawn either way: the directions do not depend on it
        out.append(Command(round(t, 4), "direction", (*unit(angle), pace * factor if takes_speed else pace)))
        t += float(rng.uniform(*COMMAND_GAP_S))
    return tuple(out)


def solo_scenes(pace: float, takes_speed: bool, path_scale: float = 1.0) -> list[Scene]:
    """Every scene of one swimmer alone, in the order the evaluation runs them."""
    scenes = [Scene(f"straight_{int(round(f * 100)):03d}", STRAIGHT_SECONDS,
                    (Command(0.0, "direction", (1.0, 0.0, f * pace)),), meta={"factor": f})
              for f in STRAIGHT_FACTORS]
    angles = [2 * math.pi * k / DIRECTIONS for k in range(DIRECTIONS)]
    scenes.append(Scene("directions", DIRECTION_SECONDS,
                        runs=tuple((Command(0.0, "direction", (*unit(a), pace)),) for a in angles),
                        meta={"angles_deg": [round(math.degrees(a), 2) for a in angles]}))
    scenes.append(Scene("commands", COMMAND_SECONDS, command_sequence(pace, takes_speed)))
    points = designer_path(path_scale)
    scenes.append(Scene("path", path_seconds(points, pace), (Command(0.0, "path", (points, pace)),)))
    return scenes


def path_direction(points: np.ndarray, cursor: int, xy: np.ndarray, lookahead: float = PATH_LOOKAHEAD_M
                   ) -> tuple[np.ndarray, int]:
    """The unit direction from ``xy`` toward the path's look-ahead point, and the advanced cursor (the
    first waypoint farther than ``lookahead``; it never goes back)."""
    while cursor + 1 < len(points) and np.linalg.norm(points[cursor] - xy) < lookahead:
        cursor += 1
    d = points[cursor] - xy
    n = float(np.linalg.norm(d))
    return (d / n if n > 1e-9 else np.array([1.0, 0.0])), cursor
