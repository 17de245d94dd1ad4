"""One gait policy straight ahead from rest at one requested speed on several fluid grids: its cruise
speed, stroke and Strouhal number per grid (one JSON line each).

    .venv/bin/python studies/gait/strouhal_grids.py models/five_link/gait_policy.pt --speed 0.3 --grids 40 80 160

Takes a gait policy checkpoint; hands on JSON lines. Uses ``swimkit.evaluate.assess`` (``rollouts``,
``measure``) with its defaults (10 s, the last 5 s measured).
"""
import argparse
import json

import numpy as np

from swimkit.evaluate.assess import AssessSettings, measure, rollouts
from swimkit.gait.export import FrozenPolicy


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("policy")
    ap.add_argument("--speed", type=float, default=None, help="requested speed (m/s) for a speed-conditioned policy")
    ap.add_argument("--grids", type=int, nargs="+", default=[40, 80, 160])
    a = ap.parse_args()
    p = FrozenPolicy.load(a.policy)
    for grid in a.grids:
        st = AssessSettings(grid=grid, threads=1, directions=1)
        r = measure(rollouts(p.act, p.run_config, st, "rest", a.speed, np.array([0.0])), st)[0]
        keys = ("cruise_speed_m_s", "stroke_hz", "amplitude_m", "strouhal", "cost_of_transport_j_per_m")
        print(json.dumps({"grid": grid, **{k: r[k] for k in keys}}), flush=True)


if __name__ == "__main__":
    main()
