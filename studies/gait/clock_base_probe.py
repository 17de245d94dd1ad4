"""How would a trained gait policy swim if its clock kept a share of the beat at any pace? One JSON line
per clock base x requested speed, with no retraining.

    .venv/bin/python studies/gait/clock_base_probe.py models/four_link/gait_policy.pt --bases 0 0.2 0.4

Takes a speed-conditioned gait policy with a gait clock (run folder or checkpoint) and, for each
``--bases`` value c, replaces its run config's ``clock_base`` (the clock then runs at
clock_hz * (c + (1 - c) v_d / v_mid), ``swimkit.simulate.task``), runs ``gait-eval --full``'s rest-start
episodes toward 16 directions at each of the slow / cruise / fast requests (``assess.rollouts``,
same settings) and hands on the evaluation's own numbers (``assess.summarise``): worst / best direction
speed, their ratio, the directions turned to in time, and the clock's rate (``task.gait_clock_hz``). The policy was trained on its own clock, so a
base it never saw asks it for a beat it only knows from another request: a cheap way to see whether
a clock change is worth a training stage, not a measurement of one.
"""
import argparse
import json

import numpy as np

from swimkit.evaluate.assess import AssessSettings, eval_speeds, measure, rollouts, summarise
from swimkit.gait.export import FrozenPolicy
from swimkit.simulate.task import gait_clock_hz

KEYS = ("best_direction_speed_m_s", "worst_direction_speed_m_s", "worst_over_best", "turned_in_time")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("policy")
    ap.add_argument("--bases", type=float, nargs="+", default=[0.0, 0.2, 0.4], metavar="C")
    ap.add_argument("--directions", type=int, default=AssessSettings.directions)
    ap.add_argument("--grid", type=int, default=80)
    ap.add_argument("--seconds", type=float, default=AssessSettings.seconds)
    a = ap.parse_args()
    pol = FrozenPolicy.load(a.policy)
    if not (pol.run_config.get("speed_range") and float(pol.run_config.get("clock_hz", 0) or 0) > 0):
        ap.error(f"{a.policy}: the policy needs a gait clock and a speed input (clock_hz > 0, speed_range)")
    st = AssessSettings(grid=a.grid, seconds=a.seconds, directions=a.directions)
    angles = 2.0 * np.pi * np.arange(a.directions) / a.directions
    for base in a.bases:
        rc = {**pol.run_config, "clock_base": base}
        lo, hi = rc["speed_range"]
        for name, speed in eval_speeds(rc["speed_range"]):
            summary = summarise(measure(rollouts(pol.act, rc, st, "rest", speed, angles), st), speed)
            hz = float(gait_clock_hz(float(rc["clock_hz"]), base, speed, 0.5 * (lo + hi)))
            print(json.dumps({"clock_base": base, "speed_name": name, "desired_speed_m_s": speed,
                              "clock_hz": round(hz, 4), **{k: summary[k] for k in KEYS}}), flush=True)


if __name__ == "__main__":
    main()
