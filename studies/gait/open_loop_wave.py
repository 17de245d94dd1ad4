"""What stride a swimmer's body can reach in the grid fluid at all: a prescribed travelling wave on its
joints (no policy), straight ahead from rest, on one or more grids; its cruise speed, stroke, Strouhal
number and cost of transport (one JSON line per grid x frequency x amplitude x lag).

    .venv/bin/python studies/gait/open_loop_wave.py five_link --hz 1 2 3 --amp 0.5 1 --lag 0.8 1.6 --grids 80 160

Joint j (head to tail) is sent the action 0.5 + amp/2 * sin(2 pi hz t - j lag), i.e. the PD target
swings over ``amp`` of its range about the middle, through the same actuator filter the shipped policy
trained with (``--smoothing``, default 0.2; 1 = none). ``lag`` is the phase lag between neighbouring
joints (rad): a wave travelling tailward. Measured exactly as the fluid evaluation measures a policy
(``swimkit.evaluate.assess.rollouts`` / ``measure``: 10 s, the last 5 s), so the St of a policy and of a
prescribed wave compare directly; the joint amplitude that came through the filter is reported as the
tail joint's peak-to-peak angle (rad).

``--pattern stroke`` is for the limbed shapes (four_legged, alien): every limb (a chain of joints whose
first joint hangs on the body off its midline) strokes instead. The limb's first joint swings as above,
each joint further out lags it by ``lag`` (so a knee or elbow folds on the recovery), the right-hand limbs
mirror the left-hand ones (action 1 - a: the same stroke reflected), limb pairs further back lag the
front pair by ``--pair-lag``, and joints on the midline (a tail) are held straight (action 0.5).
``--right-amp`` scales the right-hand limbs' swing (1: the mirror image, 0: held at mid-range, -1: the
left-hand stroke unmirrored), so a lopsided stroke measures how fast the body can turn at all: each row
also gives the heading turned by the evaluation's deadline (4 s) and the mean turn rate (deg/s, left +).
``--skew`` splits each stroke period unevenly: the limbs take that share of the period over the sine's
rising half (0.5: the plain sine; 0.25: a sweep three times faster one way than back), so a stroke whose
power and recovery differ in speed can be measured, lopsided or not. ``--limb-length L`` and
``--limb-strength S`` measure a changed body without a new config: every link but the root is L times as
long (the joints further out move with it), and every joint on the root has S times its torque limit, kp
and kd; the changed description passes the config checker as a file would.

Takes a swimmer name (or a config path); hands on JSON lines.
"""
import argparse
import itertools
import json

import numpy as np

from swimkit.evaluate.assess import AssessSettings, measure, rollouts, window_steps
from swimkit.gait.stroke_prior import limb_layout, stroke_actions
from swimkit.simulate.simulation import SimSettings
from swimkit.simulate.swimmer_config import (SwimmerConfigError, SwimmerSpec, config_path, parse_swimmer,
                                             read_config_file)


def wave_actions(hz: np.ndarray, amp: np.ndarray, lag: np.ndarray, joints: int, t: float) -> np.ndarray:
    """(envs, joints) actions in [0, 1] of each env's travelling wave at time ``t`` (s)."""
    j = np.arange(joints)[None, :]
    return 0.5 + 0.5 * amp[:, None] * np.sin(2.0 * np.pi * hz[:, None] * t - j * lag[:, None])


def turn_measures(heading: np.ndarray, dt: float, deadline_s: float, window: int) -> tuple[np.ndarray, np.ndarray]:
    """Per env of a (steps, envs) heading record (rad): the heading turned by ``deadline_s`` (deg, unwrapped,
    left +) and the mean turn rate over the last ``window`` steps (deg/s)."""
    h = np.degrees(np.unwrap(heading, axis=0))
    k = min(h.shape[0] - 1, int(round(deadline_s / dt)))
    return h[k] - h[0], (h[-1] - h[-1 - window]) / (window * dt)


def scaled_limbs(swimmer: str, length: float, strength: float) -> SwimmerSpec:
    """The swimmer (name or YAML path) with its limbs ``length`` times as long and the joints on its root
    ``strength`` times as strong, checked as a config file is."""
    path = config_path(swimmer)
    data = read_config_file(path)
    root = data["links"][0]["name"]
    for link in data["links"][1:]:
        link["capsule"] = {k: ([length * x for x in v] if k in ("from", "to") else v)
                           for k, v in link["capsule"].items()}
    for joint in data["joints"]:
        if joint["parent"] == root:
            for key in ("torque_limit", "kp", "kd"):
                joint[key] = strength * joint[key]
        else:
            joint["anchor"] = [length * x for x in joint["anchor"]]
    return parse_swimmer(data, f"{path} (limbs x{length:g} long, root joints x{strength:g} strong)")


def skewed_phase(phase: np.ndarray, skew: np.ndarray) -> np.ndarray:
    """Stroke phase (rad) warped so that the sine rises (from -1 at phase -pi/2 to +1 at pi/2) over the first
    ``skew`` share of each period and falls over the rest; ``skew`` = 0.5 leaves it as it is (continuous at
    every period's ends)."""
    psi = phase + 0.5 * np.pi
    frac = np.mod(psi, 2.0 * np.pi) / (2.0 * np.pi)
    warped = np.where(frac < skew, 0.5 * frac / skew, 0.5 + 0.5 * (frac - skew) / (1.0 - skew))
    return psi - 2.0 * np.pi * (frac - warped) - 0.5 * np.pi


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("swimmer")
    ap.add_argument("--hz", type=float, nargs="+", default=[1.0, 2.0])
    ap.add_argument("--amp", type=float, nargs="+", default=[1.0], help="share of each joint's range swept (0-1]")
    ap.add_argument("--lag", type=float, nargs="+", default=[1.0], help="phase lag between neighbouring joints (rad)")
    ap.add_argument("--pattern", choices=("wave", "stroke"), default="wave",
                    help="wave: one travelling wave head to tail; stroke: mirrored limb strokes (see above)")
    ap.add_argument("--pair-lag", type=float, nargs="+", default=[0.0],
                    help="stroke: phase lag of each limb pair behind the one in front (rad)")
    ap.add_argument("--right-amp", type=float, nargs="+", default=[1.0],
                    help="stroke: scale of the right-hand limbs' swing, in [-1, 1] (see above)")
    ap.add_argument("--skew", type=float, nargs="+", default=[0.5],
                    help="stroke: share of each period the limbs take over the sine's rising half, in (0, 1)")
    ap.add_argument("--grids", type=int, nargs="+", default=[80])
    ap.add_argument("--smoothing", type=float, default=0.2, help="actuator filter b (TaskSettings.action_smoothing)")
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--limb-length", type=float, default=1.0, help="scale of every link but the root's length")
    ap.add_argument("--limb-strength", type=float, default=1.0,
                    help="scale of the root joints' torque limit, kp and kd")
    a = ap.parse_args()
    for name, values in (("--hz", a.hz), ("--amp", a.amp)):
        if any(not (v > 0 and np.isfinite(v)) for v in values):
            raise SystemExit(f"{name}: every value must be > 0, got {values}")
    if any(v > 1 for v in a.amp):
        raise SystemExit(f"--amp: a share of the joint range, at most 1, got {a.amp}")
    if any(not -1 <= v <= 1 for v in a.right_amp):
        raise SystemExit(f"--right-amp: every value must be in [-1, 1], got {a.right_amp}")
    if any(not 0 < v < 1 for v in a.skew):
        raise SystemExit(f"--skew: every value must be in (0, 1), got {a.skew}")
    pair_lags = a.pair_lag if a.pattern == "stroke" else [0.0]
    right_amps = a.right_amp if a.pattern == "stroke" else [1.0]
    skews = a.skew if a.pattern == "stroke" else [0.5]
    combos = list(itertools.product(a.hz, a.amp, a.lag, pair_lags, right_amps, skews))
    hz, amp, lag, pair_lag, right_amp, skew = (np.array(c, float) for c in zip(*combos))
    for name, v in (("--limb-length", a.limb_length), ("--limb-strength", a.limb_strength)):
        if not (v > 0 and np.isfinite(v)):
            raise SystemExit(f"{name}: must be > 0, got {v}")
    try:
        config_path(a.swimmer)
    except SwimmerConfigError as e:
        raise SystemExit(str(e))
    try:
        spec = scaled_limbs(a.swimmer, a.limb_length, a.limb_strength)
    except SwimmerConfigError as e:
        raise SystemExit(f"--limb-length / --limb-strength: {e}")
    rc = {"swimmer": spec, "action_smoothing": a.smoothing}
    joints = spec.num_joints
    layout = limb_layout(spec)
    if a.pattern == "stroke" and not (layout[2] != 0).any():
        raise SystemExit(f"--pattern stroke: {a.swimmer} has no limbs off its midline; use --pattern wave")
    for grid in a.grids:
        st = AssessSettings(grid=grid, threads=a.threads, directions=len(combos), seconds=a.seconds)
        clock = {"t": 0.0, "dt": SimSettings().control_dt}

        def act(_obs: np.ndarray) -> np.ndarray:
            if a.pattern == "stroke":
                phase = skewed_phase(2.0 * np.pi * hz * clock["t"], skew)
                out = stroke_actions(phase, amp, lag, pair_lag, layout, right_amp=right_amp)
            else:
                out = wave_actions(hz, amp, lag, joints, clock["t"])
            clock["t"] += clock["dt"]
            return out

        ro = rollouts(act, rc, st, "rest", None, np.zeros(len(combos)))
        w = window_steps(ro, st)
        tail = ro["joints"][-w:, :, -1]
        turned, rate = turn_measures(ro["heading"], ro["dt"], st.heading_deadline_s, w)
        for k, row in enumerate(measure(ro, st)):
            keys = ("cruise_speed_m_s", "body_lengths_per_s", "stroke_hz", "amplitude_m", "strouhal",
                    "cost_of_transport_j_per_m", "diverged")
            u = row["cruise_speed_m_s"]
            stride = u / row["stroke_hz"] / ro["length"] if row["stroke_hz"] > 0 and u > 0 else None
            print(json.dumps({"swimmer": a.swimmer, "grid": grid, "pattern": a.pattern, "hz": hz[k],
                              "amp": amp[k], "lag": lag[k], "pair_lag": pair_lag[k], "right_amp": right_amp[k],
                              "skew": skew[k], "limb_length": a.limb_length, "limb_strength": a.limb_strength,
                              "smoothing": a.smoothing, **{key: row[key] for key in keys},
                              "tail_joint_pp_rad": round(float(np.ptp(tail[:, k])), 3),
                              "stride_bl_per_beat": None if stride is None else round(stride, 3),
                              "turned_deg_by_deadline": round(float(turned[k]), 1),
                              "turn_rate_deg_s": round(float(rate[k]), 2)}), flush=True)


if __name__ == "__main__":
    main()
