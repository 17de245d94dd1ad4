"""School scenes in the runtime, judged by their bodies and drawn: what `make demo` prints and shows.

Takes a controller file and a ``SchoolScene`` (``scenes.school_scenes``: the demo's ``school``,
``dense_school``); hands on JSON-able quality numbers and the demo's time-lapse GIF.

    quality      per scene: the contacts of ``body.frame_contacts`` (share of frames with crossing
                 bodies, crossing pairs per frame, frames and member-frames with a body inside an
                 obstacle, lost members) and the pace (``body.school_pace``) over the commanded speed,
                 with the targets met (``TARGETS``)
    run_scene    a school scene in the runtime (``rollout.school_scene``): its record, body and quality,
                 with what contact resolution moved
    one_loop     a stop rule: the school's centre has gone once round its looped path
    crowd_frames a big school's link frames at a few moments (one read of every swimmer's links a frame)
    default_model the controller the Unity package leads with (its Resources' ``default.txt``)
    render_demo  ``swimkit render-school``: the demo's scene for one whole loop beside a 1,000-member dense
                 school, bodies at their real thickness (``filmstrip.school_panels_animation``), and their
                 quality lines
"""
from __future__ import annotations

import time
from pathlib import Path
from typing import Any, Callable, Optional

import numpy as np

from swimkit.export import contract as C
from swimkit.runtime import Controller, World
from swimkit.runtime.render import SchoolLayout, body_length, build, school_speed

from . import filmstrip
from .body import Body, frame_contacts, path_progress, school_pace
from .model import CROSSING_FRAMES_MAX
from .rollout import Record, school_scene
from .scenes import SchoolScene, dense_layout, school_scenes

PACE_SHARE_MIN = 0.7      # the school's pace along its path, at least this share of the commanded speed
LOOP_CHECK_S = 10.0       # how often one_loop measures the progress
LOOP_MAX_S = 900.0        # the longest a loop is run for
CROWD_MEMBERS = 1000
ROOT = Path(__file__).resolve().parents[3]
UNITY_DEFAULT = Path("unity_package/Runtime/Resources/Swimkit/Controllers/default.txt")
UNITY_KINDS = {"dd": "direct_distillation", "mm": "motion_matching"}


def default_model(root: Path = ROOT) -> str:
    """The shipped controller the Unity package leads with: its ``default.txt`` names it
    (``<swimmer>_dd`` or ``<swimmer>_mm``), the file is ``models/<swimmer>/<kind>.onnx``."""
    swimmer, kind = (root / UNITY_DEFAULT).read_text().strip().rsplit("_", 1)
    path = root / "models" / swimmer / f"{UNITY_KINDS[kind]}.onnx"
    return str(path.relative_to(Path.cwd())) if path.is_relative_to(Path.cwd()) else str(path)


def targets(q: dict[str, Any]) -> dict[str, bool]:
    """The school targets of issue 60 on a ``quality`` dict."""
    return {"crossings": q["crossing_frames_share"] <= CROSSING_FRAMES_MAX, "no_obstacle": q["inside_obstacle_frames"] == 0,
            "pace": q["pace_share"] >= PACE_SHARE_MIN, "none_lost": q["lost_members"] == 0}


def quality(links: np.ndarray, dt: float, body: Body, layout: SchoolLayout, length: float, speed: float) -> dict[str, Any]:
    """The quality numbers of a school's link frames (T+1, M, links, 3), ``dt`` apart, in ``layout`` for
    swimmers of body length ``length`` (``render.body_length``) commanded at ``speed``."""
    q = frame_contacts(links, dt, body, layout.circles_m(length), layout.half_planes_m(length))
    pace = school_pace(links, dt, body, layout.path_m(length))
    q.update({"pace_m_s": round(pace, 4), "speed_m_s": round(speed, 4), "pace_share": round(pace / speed, 3)})
    q["targets"] = targets(q)
    return q


def controller_body(model: str) -> tuple[Body, float, float, str]:
    """The controller's body, its length as the scene builder scales by, its school speed, its name."""
    ctrl = Controller.load(model)
    try:
        body = Body.from_arrays(ctrl.links(), ctrl.joints()[:, :4])
        name = f"{ctrl.metadata(C.META_SWIMMER)} {str(ctrl.info['kind']).replace('_', ' ')}"
        return body, body_length(ctrl), school_speed(ctrl), name
    finally:
        ctrl.close()


def one_loop(layout: SchoolLayout, length: float, every_steps: int = 30) -> Callable[[World, int], bool]:
    """A ``stop`` rule for ``rollout.school_scene``: true once the school's centre (its roots' mean, read
    every ``every_steps`` steps) has walked the layout's looped path once (``body.path_progress``)."""
    path = layout.path_m(length)
    lap = float(np.linalg.norm(np.roll(path, -1, 0) - path, axis=1).sum())
    track: list = []
    check = max(1, int(round(LOOP_CHECK_S * 30 / every_steps)))

    def stop(world: World, t: int) -> bool:
        if t % every_steps:
            return False
        track.append(world.roots()[:, :2].mean(0))
        if len(track) < 2 or len(track) % check:
            return False
        walked = path_progress(path, np.array(track))
        return bool(walked[-1] - walked[0] >= lap)

    return stop


def run_scene(model: str, scene: SchoolScene, seconds: Optional[float] = None, members: Optional[int] = None,
              seed: int = 3, stop: Optional[Callable[[World, int], bool]] = None) -> tuple[Record, Body, dict[str, Any]]:
    """``scene`` in the runtime (its members and seconds unless given): the record, the body, and one
    JSON-able line of its quality and of what contact resolution moved (``resolved_*``: the share of
    member-ticks corrected, the mean and largest correction)."""
    t0 = time.time()
    members = members or scene.members
    rec, info = school_scene(model, seconds or scene.seconds, members, seed=seed, layout=scene.layout, stop=stop)
    body, length, speed, _ = controller_body(model)
    r = info["resolution"]
    line = {"model": model, "scene": scene.name, "members": members, "seconds": round(rec.steps * rec.dt, 2),
            **quality(rec.links, rec.dt, body, scene.layout, length, speed),
            "resolved_share": round(r["moved"] / max(1, r["swimmer_ticks"]), 4),
            "resolved_mean_mm": round(1e3 * r["total_move_m"] / max(1, r["moved"]), 2),
            "resolved_max_mm": round(1e3 * r["max_move_m"], 1), "wall_s": round(time.time() - t0, 1)}
    return rec, body, line


def crowd_frames(model: str, layout: SchoolLayout, members: int, frames: int, every_s: float,
                 seed: int = 3) -> tuple[np.ndarray, float]:
    """Link frames (frames, members, links, 3) of a school of ``members`` in ``layout``, about ``every_s``
    seconds apart from the start (``World.all_links``: one read a frame; nothing else is recorded), and
    the seconds between them (a whole number of control ticks)."""
    ctrl, world, ids, _ = build(model, members, seed=seed, layout=layout)
    rate = float(ctrl.info["control_rate_hz"])
    per = max(1, int(round(every_s * rate)))
    links = len(ctrl.links())
    out = []
    try:
        for f in range(frames):
            if f:
                for _ in range(per):
                    world.step(1.0 / rate)
            out.append(world.all_links().reshape(members, links, 3))
    finally:
        world.close()
        ctrl.close()
    return np.stack(out), per / rate


def view_around(view: tuple, links: np.ndarray, margin: float) -> tuple:
    """``view`` (x0, x1, y0, y1) grown to hold every link frame of ``links`` (..., 3) with ``margin`` around:
    no member leaves the picture."""
    xy = links[..., :2].reshape(-1, 2)
    lo, hi = xy.min(0) - margin, xy.max(0) + margin
    return (min(view[0], lo[0]), max(view[1], hi[0]), min(view[2], lo[1]), max(view[3], hi[1]))


def render_demo(model: str, out: str, members: int = 0, seconds: float = 0.0, crowd: int = CROWD_MEMBERS,
                crowd_seconds: float = 90.0, frames: int = 90, fps: int = 10, seed: int = 3) -> list[dict[str, Any]]:
    """The demo's GIF and quality lines: the ``school`` scene for one whole loop (``one_loop``; or
    ``seconds``) beside ``crowd`` members in ``dense_layout(crowd)`` for ``crowd_seconds`` (0 members: no
    second panel), each time-lapsed into ``frames`` frames. Returns the school's quality line, the
    crowd's (its contacts and pace measured on the drawn frames: ``sampled_every_s``) and the GIF's."""
    t0 = time.time()
    scene = school_scenes()["school"]
    body, length, speed, name = controller_body(model)
    stop = None if seconds else one_loop(scene.layout, length)
    rec, body, line = run_scene(model, scene, seconds=seconds or LOOP_MAX_S, members=members or None, seed=seed,
                                stop=stop)
    lines = [{**line, "whole_loop": stop is not None}]
    shown = np.unique(np.linspace(0, rec.steps, frames).round().astype(int))
    lay = scene.layout
    panels = [filmstrip.SchoolPanel(f"{line['members']} {name}, one loop of the demo's path", body, rec.links[shown],
                                    shown * rec.dt, lay.circles_m(length), lay.half_planes_m(length),
                                    view_around(lay.view_m(length), rec.links[shown], length), lay.path_m(length))]
    if crowd:
        big = dense_layout(crowd)
        links, every = crowd_frames(model, big, crowd, len(shown), crowd_seconds / (len(shown) - 1), seed=seed)
        lines.append({"model": model, "scene": f"dense_school_{crowd}", "members": crowd,
                      "seconds": round((len(links) - 1) * every, 2),
                      "sampled_every_s": round(every, 3), **quality(links, every, body, big, length, speed)})
        panels.append(filmstrip.SchoolPanel(f"{crowd} in the dense box", body, links, np.arange(len(links)) * every,
                                            big.circles_m(length), big.half_planes_m(length), big.view_m(length),
                                            big.path_m(length)))
    filmstrip.school_panels_animation(out, panels, fps=fps)
    lines.append({"school_render": str(out), "model": model, "frames": len(shown), "fps": fps,
                  "school_seconds": round(rec.steps * rec.dt, 1),
                  "wall_s": round(time.time() - t0, 1)})
    return lines

