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
    crowd_lod    level of detail for a big school: the camera at its view's centre, bands from the view's size
    crowd_frames a big school's link frames at a few moments (one read of every swimmer's links a frame),
                 with level of detail: members by band and divisor, step rate with LOD and at full rate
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
from swimkit.runtime.render import SchoolLayout, SchoolSteering, body_length, build, school_speed

from . import filmstrip
from .body import Body, frame_contacts, school_pace
from .model import CROSSING_FRAMES_MAX
from .rollout import Record, school_scene
from .scenes import SchoolScene, dense_layout, school_scenes

PACE_SHARE_MIN = 0.7      # the school's pace along its path, at least this share of the commanded speed
LOOP_CHECK_S = 10.0       # how often one_loop measures the progress
LOOP_MAX_S = 900.0        # the longest a loop is run for
CROWD_MEMBERS = 1000
CROWD_LOD_BANDS = ((0.4, 2), (0.7, 4), (1.0, 8))   # the crowd's LOD bands: share of half the view's width, divisor
CROWD_TIMING_FROM_S = 2.0  # the crowd's step rate is timed from here (past a new swimmer's 1.5 s at full rate)
CROWD_TIMING_S = 10.0      # for this long, with LOD and at full rate in turn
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
    every ``every_steps`` steps) has gone once round the layout's looped path: its angle about the
    path's centroid, unwrapped, has turned a whole turn the way the path runs. Not by its progress along
    the path (``body.path_progress``): a centre that cuts a corner of a narrow loop through its inside
    never comes nearer the corner's short side than the long one it left, so its cursor stays behind."""
    path = layout.path_m(length)
    nxt = np.roll(path, -1, 0)
    way = np.sign(float(np.sum(path[:, 0] * nxt[:, 1] - nxt[:, 0] * path[:, 1])))   # +1: anticlockwise
    hub = path.mean(0)
    track: list = []
    check = max(1, int(round(LOOP_CHECK_S * 30 / every_steps)))

    def stop(world: World, t: int) -> bool:
        if t % every_steps:
            return False
        c = world.roots()[:, :2].mean(0) - hub
        track.append(np.arctan2(c[1], c[0]))
        if len(track) < 2 or len(track) % check:
            return False
        turned = np.unwrap(np.array(track))
        return bool(way * (turned[-1] - turned[0]) >= 2.0 * np.pi)

    return stop


def run_scene(model: str, scene: SchoolScene, seconds: Optional[float] = None, members: Optional[int] = None,
              seed: int = 3, stop: Optional[Callable[[World, int], bool]] = None,
              steering: SchoolSteering = SchoolSteering()) -> tuple[Record, Body, dict[str, Any]]:
    """``scene`` in the runtime (its members and seconds unless given; steered as ``steering`` says): the
    record, the body, and one JSON-able line of its quality and of what contact resolution moved
    (``resolved_*``: the share of member-ticks corrected, the mean and largest correction)."""
    t0 = time.time()
    members = members or scene.members
    rec, info = school_scene(model, seconds or scene.seconds, members, seed=seed, layout=scene.layout, stop=stop,
                             steering=steering)
    body, length, speed, _ = controller_body(model)
    r = info["resolution"]
    line = {"model": model, "scene": scene.name, "members": members, "seconds": round(rec.steps * rec.dt, 2),
            **quality(rec.links, rec.dt, body, scene.layout, length, speed),
            "resolved_share": round(r["moved"] / max(1, r["swimmer_ticks"]), 4),
            "resolved_mean_mm": round(1e3 * r["total_move_m"] / max(1, r["moved"]), 2),
            "resolved_max_mm": round(1e3 * r["max_move_m"], 1), "wall_s": round(time.time() - t0, 1)}
    return rec, body, line


def crowd_lod(world: World, layout: SchoolLayout, length: float) -> tuple[float, float, list]:
    """Level of detail for a big school as one camera sees it: the camera at the centre of ``layout``'s
    view, bands at ``CROWD_LOD_BANDS`` (fractions of half the view's width: divisor) set on ``world``;
    returns the camera's x, y and the bands in metres."""
    x0, x1, y0, y1 = layout.view_m(length)
    half = 0.5 * (x1 - x0)
    bands = [(f * half, k) for f, k in CROWD_LOD_BANDS]
    world.set_lod_bands(bands)
    world.set_camera(0.5 * (x0 + x1), 0.5 * (y0 + y1))
    return 0.5 * (x0 + x1), 0.5 * (y0 + y1), bands


def _close(built: tuple) -> None:
    """Closes what ``render.build`` returned: its world, then its controller."""
    built[1].close()
    built[0].close()


def crowd_frames(model: str, layout: SchoolLayout, members: int, frames: int, every_s: float, seed: int = 3,
                 lod: bool = True, timing_s: float = CROWD_TIMING_S) -> tuple[np.ndarray, float, dict[str, Any]]:
    """Link frames (frames, members, links, 3) of a school of ``members`` in ``layout``, about ``every_s``
    seconds apart from the start (``World.all_links``: one read a frame; nothing else is recorded), the
    seconds between them (a whole number of control ticks), and what level of detail did (``lod``: the
    camera at the view's centre, ``crowd_lod``): members by band (by their distance from the camera) and
    by the tick divisor they ran at, averaged over the frames after the first, and the step rate with LOD
    and of the same school at full rate (a second world built alike, stepped in turn with the first for
    ``timing_s`` seconds after the first ``CROWD_TIMING_FROM_S``; 0: not timed)."""
    ctrl, world, ids, _ = build(model, members, seed=seed, layout=layout)
    rate = float(ctrl.info["control_rate_hz"])
    length = body_length(ctrl)
    per = max(1, int(round(every_s * rate)))
    links = len(ctrl.links())
    info: dict[str, Any] = {"lod": lod}
    twin = None
    if lod:
        cx, cy, bands = crowd_lod(world, layout, length)
        info.update(camera_m=[round(cx, 2), round(cy, 2)], bands_m=[[round(d, 2), k] for d, k in bands])
        if timing_s > 0:
            twin = build(model, members, seed=seed, layout=layout)
    lo, hi = int(round(CROWD_TIMING_FROM_S * rate)), int(round((CROWD_TIMING_FROM_S + timing_s) * rate))
    spent = {"lod": 0.0, "full": 0.0}
    by_band = np.zeros(len(CROWD_LOD_BANDS) + 1)
    by_div: dict[int, float] = {}
    out = []
    try:
        step = 0
        for f in range(frames):
            if f:
                for _ in range(per):
                    timed = twin is not None and lo <= step < hi
                    pair = [("lod", world), ("full", twin[1])] if twin is not None else [("lod", world)]
                    for name, w in (pair if step % 2 else pair[::-1]):   # each goes first every other step
                        t0 = time.perf_counter()
                        w.step(1.0 / rate)
                        spent[name] += time.perf_counter() - t0 if timed else 0.0
                    step += 1
                    if twin is not None and step >= hi:
                        twin = _close(twin)
                if lod:
                    d = np.hypot(*(world.roots()[:, :2] - info["camera_m"]).T)
                    by_band += np.bincount(np.searchsorted([b[0] for b in bands], d, side="right"),
                                           minlength=len(by_band))
                    for sid in ids:
                        k = world.lod(sid)
                        by_div[k] = by_div.get(k, 0) + 1
            out.append(world.all_links().reshape(members, links, 3))
    finally:
        if twin is not None:
            _close(twin)
        world.close()
        ctrl.close()
    if lod and frames > 1:
        info["members_by_band"] = {("near" if b == 0 else f"band_{bands[b - 1][1]}"): round(float(c) / (frames - 1), 1)
                                   for b, c in enumerate(by_band)}
        info["members_by_divisor"] = {str(k): round(c / (frames - 1), 1) for k, c in sorted(by_div.items())}
    if spent["full"] > 0:
        n = hi - lo
        info.update(timed_steps=n, steps_per_s_lod=round(n / spent["lod"], 1),
                    steps_per_s_full_rate=round(n / spent["full"], 1),
                    lod_speedup=round(spent["full"] / spent["lod"], 3))
    return np.stack(out), per / rate, info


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
        links, every, lod = crowd_frames(model, big, crowd, len(shown), crowd_seconds / (len(shown) - 1), seed=seed,
                                         timing_s=min(CROWD_TIMING_S, crowd_seconds / 2))
        lines.append({"model": model, "scene": f"dense_school_{crowd}", "members": crowd,
                      "seconds": round((len(links) - 1) * every, 2),
                      "sampled_every_s": round(every, 3), **quality(links, every, body, big, length, speed), **lod})
        panels.append(filmstrip.SchoolPanel(f"{crowd} in the dense box", body, links, np.arange(len(links)) * every,
                                            big.circles_m(length), big.half_planes_m(length), big.view_m(length),
                                            big.path_m(length)))
    filmstrip.school_panels_animation(out, panels, fps=fps)
    lines.append({"school_render": str(out), "model": model, "frames": len(shown), "fps": fps,
                  "school_seconds": round(rec.steps * rec.dt, 1),
                  "wall_s": round(time.time() - t0, 1)})
    return lines

