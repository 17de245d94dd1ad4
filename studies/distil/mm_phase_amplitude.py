"""Whether a motion-matching run's phase holds up in closed loop: straight ahead at ½, 1 and 1¼ of its pace
for 20 s in the runtime, per phase channel the mean amplitude the runtime fed the network (rebuilt as
closed-loop-mm does: ``visited_mm_controls``, ``replay_phase``) and its frequency, and the joint angles'
spread, after the first 2 s. One line per run and speed (docs/results/2026-12-21-closed-loop-mm.md).

    .venv/bin/python studies/distil/mm_phase_amplitude.py runs/mm/five_link_mix runs/clmm/five_link_mix
"""
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

from swimkit import layouts as L
from swimkit.closed_loop.mm_dagger import replay_phase, rollout_mm, visited_mm_controls
from swimkit.distil.run_folder import run_dataset
from swimkit.distil.train_mm import load_mm
from swimkit.evaluate.scenes import Command, Scene
from swimkit.simulate.swimmer_config import load_swimmer

FACTORS = (0.5, 1.0, 1.25)
SKIP = 60        # steps: the start from rest


def rounded(a, digits: int) -> list:
    return [round(float(x), digits) for x in a]


for run in sys.argv[1:]:
    meta = json.loads((Path(run) / "config.json").read_text())
    ds = run_dataset(meta)
    model = load_mm(run)
    pace = model.nominal_speed
    scene = Scene("s", 20.0, runs=tuple((Command(0.0, "direction", (1.0, 0.0, f * pace)),) for f in FACTORS))
    with tempfile.TemporaryDirectory() as tmp:
        rec = rollout_mm(model, load_swimmer(meta["swimmer"]), ds, scene, Path(tmp))
    u = visited_mm_controls(scene, rec, model.control_layout)
    r = replay_phase(model, rec.states, u)["recurrent"][SKIP:]
    R = model.recurrent
    amp = np.hypot(R.get(r, L.PHASE_SIN), R.get(r, L.PHASE_COS)).mean(0)
    fr = R.get(r, L.PHASE_FREQUENCY).mean(0)
    jstd = rec.joints[SKIP:].std(0)
    for m, f in enumerate(FACTORS):
        print(json.dumps({"run": run, "factor": f, "amplitude": rounded(amp[m], 3),
                          "frequency_hz": rounded(fr[m], 2), "joint_std_rad": rounded(jstd[m], 3),
                          "projection_share": round(float(rec.projected[SKIP:, m].mean()), 3)}))
