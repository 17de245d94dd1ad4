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

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "training"))

from swimkit.evaluate.scenes import SCHOOL_SECONDS, school_scenes  # noqa: E402
from swimkit.evaluate.school import run_scene  # noqa: E402
from swimkit.runtime.render import SchoolSteering  # noqa: E402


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
                line = run_scene(m, scenes[name], seconds=a.seconds, members=a.members or None, seed=seed,
                                 steering=steering)[2]
                print(json.dumps({**line, "seed": seed, "steering": steering.label()}), flush=True)


if __name__ == "__main__":
    main()
