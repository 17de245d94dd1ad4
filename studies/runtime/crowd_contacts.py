"""The demo's 1,000-member crowd (``make demo``'s second panel: ``dense_layout(1000)``, seed 3, 89 s,
sampled every second) with and without level of detail: its crossing frames and pace, as
``render_demo`` measures them on the drawn frames.

    .venv/bin/python studies/runtime/crowd_contacts.py [MODEL.onnx]   (default: five_link's DD)
    SWIMKIT_RUNTIME_LIB=<a build with a patch>/libswimkit.so  (the same command)
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "training"))

from swimkit.evaluate.scenes import dense_layout  # noqa: E402
from swimkit.evaluate.school import controller_body, crowd_frames, quality  # noqa: E402

MEMBERS, SECONDS, FRAMES = 1000, 89.0, 90


def main() -> None:
    model = sys.argv[1] if len(sys.argv) > 1 else "models/five_link/direct_distillation.onnx"
    body, length, speed, _ = controller_body(model)
    box = dense_layout(MEMBERS)
    for lod in (True, False):
        links, every, _ = crowd_frames(model, box, MEMBERS, FRAMES, SECONDS / (FRAMES - 1), seed=3, lod=lod, timing_s=0)
        q = quality(links, every, body, box, length, speed)
        print(json.dumps({"model": model, "lod": lod, "crossing_frames_share": q["crossing_frames_share"],
                          "crossing_pairs_per_frame": q["crossing_pairs_per_frame"],
                          "inside_obstacle_frames": q["inside_obstacle_frames"], "pace_share": q["pace_share"]}),
              flush=True)


if __name__ == "__main__":
    main()
