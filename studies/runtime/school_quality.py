"""The school scenes judged by their bodies, fast: what ``swimkit evaluate`` prints for the school without
the teacher's fluid runs, plus the pace along the path, for the demo's scene and the dense one.

Takes controller files; prints one JSON line per file and scene (``swimkit.evaluate.school.run_scene``):
the contacts of ``swimkit.evaluate.body.school_contacts`` (crossing frames and pairs, bodies inside
obstacles, lost members, exactly as ``swimkit/evaluate/model.py`` computes them), the pace and the targets
met, and

    resolved_*   what contact resolution moved (swk_world_get_contact_stats): the share of member-ticks
                 corrected, the mean and largest correction
    pace_share   the members' mean progress along the looped path (arc length walked by each body's
                 centre, from ``scenes.STARTUP_S`` to the end: ``body.path_progress``) per second, over
                 the school's commanded speed
    travel_share the members' centres' mean speed over the commanded speed, and progress_per_travel the
                 share of that distance that is progress along the path (their product is about pace_share)
    lost_ahead_bl per lost member, how far ahead of the members' median progress along the path it was
                 when it first stood alone (body lengths; negative: behind)

    .venv/bin/python studies/runtime/school_quality.py models/five_link/direct_distillation.onnx ...
    options: --scene school dense_school (both by default: scenes.school_scenes); --seconds 120,
             --members (the scene's: 16, 100); --root-steering (the runtime's root-point steering) or
             --no-resolve (body steering alone, no contact resolution), --no-path-following (the
             school's centre walks the waypoints), for comparisons in one build; --seeds 3 4 5 (the
             start jitter's seeds, one line each; default 3, the evaluation's): a school's course is
             chaotic, so one start tells little about a change in the steering
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "training"))

from swimkit.evaluate.body import lost_from, path_progress  # noqa: E402
from swimkit.evaluate.scenes import SCHOOL_SECONDS, STARTUP_S, school_scenes  # noqa: E402
from swimkit.evaluate.school import controller_body  # noqa: E402
from swimkit.evaluate.school import run_scene  # noqa: E402
from swimkit.runtime.render import SchoolSteering  # noqa: E402


def travel(rec, body, scene, line: dict) -> dict:
    """travel_share, progress_per_travel and lost_ahead_bl (module docstring) of a run's record."""
    first = int(round(STARTUP_S / rec.dt))
    centre = body.centre(body.segments(rec.links[first:]))                      # (T, M, 2)
    speed = float(np.linalg.norm(np.diff(centre, axis=0), axis=-1).mean()) / rec.dt
    progress = np.stack([path_progress(scene.layout.path_m(controller_body(line["model"])[1]), centre[:, m])
                         for m in range(centre.shape[1])], 1)                  # (T, M)
    ahead = [round(float(progress[t, m] - np.median(progress[t])) / body.length, 1)
             for m, t in enumerate(lost_from(centre, rec.dt, body.length)) if t >= 0]
    return {"travel_share": round(speed / line["speed_m_s"], 3),
            "progress_per_travel": round(line["pace_m_s"] / max(speed, 1e-9), 3), "lost_ahead_bl": ahead}


def scene_parser(doc: str, scenes: dict) -> argparse.ArgumentParser:
    """The arguments the school studies share: models, the scenes to run and their length."""
    p = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("models", nargs="+")
    p.add_argument("--scene", nargs="+", choices=sorted(scenes), default=list(scenes))
    p.add_argument("--seconds", type=float, default=SCHOOL_SECONDS)
    return p


def main() -> None:
    scenes = school_scenes()
    p = scene_parser(__doc__, scenes)
    p.add_argument("--members", type=int, default=0, help="members (0: the scene's)")
    p.add_argument("--root-steering", action="store_true",
                   help="steer by root points only (the runtime before body-aware steering)")
    p.add_argument("--no-resolve", action="store_true", help="body steering without contact resolution")
    p.add_argument("--no-path-following", action="store_true",
                   help="the school's centre walks the waypoints (the runtime before path following)")
    p.add_argument("--seeds", type=int, nargs="+", default=[3], help="start jitter seeds, one run each")
    a = p.parse_args()
    steering = SchoolSteering(body=not a.root_steering, resolve=not a.no_resolve,
                              path_following=not a.no_path_following)
    for m in a.models:
        for name in a.scene:
            for seed in a.seeds:
                rec, body, line = run_scene(m, scenes[name], seconds=a.seconds, members=a.members or None, seed=seed,
                                            steering=steering)
                print(json.dumps({**line, **travel(rec, body, scenes[name], line), "seed": seed,
                                  "steering": steering.label()}), flush=True)


if __name__ == "__main__":
    main()
