"""A school scene with some school parameters or path-following settings replaced, for probing what limits
the pace (not a tuning tool: the scenes keep their own parameters).

    .venv/bin/python studies/runtime/school_param_probe.py MODEL[,MODEL...] '{"w_goal": 4.0}' '{"lookahead": 8}'
    SC=school (or dense_school; both by default) picks the scenes.

The first JSON replaces ``swk_school_params`` fields the scene builder sets (``render.build``), the second
sets ``swk_path_following`` fields; prints the scene's contacts and pace (``school.run_scene``) per line.
"""
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "training"))

from swimkit.evaluate.scenes import school_scenes  # noqa: E402
from swimkit.evaluate.school import run_scene  # noqa: E402
from swimkit.runtime import World  # noqa: E402

KEYS = ["crossing_frames_share", "inside_obstacle_frames", "lost_members", "pace_share", "resolved_share"]


def main() -> None:
    over = json.loads(sys.argv[2]) if len(sys.argv) > 2 else {}
    follow = json.loads(sys.argv[3]) if len(sys.argv) > 3 else {}
    create = World.create_school

    def create_school(self, **kw):
        kw.update(over)
        school = create(self, **kw)
        if follow:
            self.set_school_path_following(school, **follow)
        return school

    World.create_school = create_school
    scenes = school_scenes()
    for m in sys.argv[1].split(","):
        for name in os.environ.get("SC", "school dense_school").split():
            line = run_scene(m, scenes[name])[2]
            print(json.dumps({"model": m, "scene": name, "school_params": over, "path_following": follow,
                              **{k: line[k] for k in KEYS}}), flush=True)


if __name__ == "__main__":
    main()
