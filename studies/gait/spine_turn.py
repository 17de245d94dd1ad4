"""Would a spine turn four_legged round in time? Its rigid body (the shipped ``four_legged_rigid``) split
in two at the middle, joined by a midline joint (the spine), the back legs hung on the rear half;
prescribed strokes from rest at 80², one JSON line each with the heading turned by the evaluation's
deadline (4 s) and the mean turn rate.

    .venv/bin/python studies/gait/spine_turn.py --legs-right-amp -1 0 --spine-bias -1 0 1 --spine-amp 0 1 \
        --spine-phase 0 1.57 3.14 4.71 --threads 1

The legs stroke as ``open_loop_wave.py --pattern stroke`` strokes them (``stroke_prior.stroke_actions``,
hips and knees in phase, pairs in phase, at ``--hz``; ``--legs-right-amp`` as its ``--right-amp``, and
``--legs-left-amp`` the same for the left legs; ``--legs-amp 0`` holds them mid-range). ``--start-phase``
starts the stroke, spine and legs, that far into its cycle (rad): a policy that begins a turn mid-stroke
begins it there. The spine's action is 0.5 + 0.5 (bias + amp sin(2 pi hz t +
phase)), clipped to [0, 1]: a bias bends the body and holds it, an amplitude flaps it at the stroke rate.
The spine's range, torque and gains (``--spine-limit``, ``--spine-torque``) are set here, since no config
has one; the changed body passes the config checker as a file would. The heading is the root's, which is
now the front half: it is what the evaluation reads; ``axis_turned_deg_by_deadline`` is the whole body's
axis (rear tip to front tip) turned by then.

Given several ``--start-phase`` values, it ends with a ``by_start`` line per stroke (its turn from each
start, worst and best) and a ``sweep`` line (the best worst-case turn; how many strokes turn 137.5 deg, what
15 of 16 goals need, from some start and from every start; the median stroke's best-minus-worst).

``--midline tail`` keeps the body rigid and hangs a tail on its rear tip instead (``--tail-length`` m, a
capsule as thick as a thigh): the other midline mechanism a body can turn with. The ``--spine-*`` options
then drive the tail (its range, torque, bias, flap), and the axis is the body capsule's own.
``--midline both`` has the spine and, on the rear half's tip, the tail: both joints get the same range,
torque and command, so the whole midline bends as one; the axis is the spined body's.

``--write-config YAML`` writes the changed body as a swimmer config (named ``four_legged_spine`` or
``four_legged_tail``, ``four_legged_spine_tail``) that ``train-gait --swimmer YAML`` takes, and stops.

Takes the options above; hands on JSON lines (the stroke, ``turned_deg_by_deadline``, ``turn_rate_deg_s``,
the cruise speed and cost of transport as ``gait-eval`` measures them).
"""
import argparse
import itertools
import json

import numpy as np
from open_loop_wave import turn_measures

from swimkit.evaluate.assess import AssessSettings, measure, rollouts, window_steps
from swimkit.gait.stroke_prior import limb_layout, stroke_actions
from swimkit.simulate.simulation import SimSettings
from swimkit.simulate.swimmer_config import (SwimmerConfigError, SwimmerSpec, config_path, load_swimmer,
                                             parse_swimmer, read_config_file)

SPINE = "spine"
TAIL = "tail"
BOTH = "both"          # the spine and a tail on the rear half, bent and flapped as one
# The rigid body the study changes: four_legged as shipped until configs/swimmers/four_legged.yaml became
# this study's spined, tailed body (--midline both --tail-length 0.35 --spine-limit 1.0).
RIGID = config_path("four_legged_rigid")
BASE = "four_legged"


def spined_config(limit: float, torque: float) -> dict:
    """four_legged with its body split at x = 0 into the root (front half) and ``body_rear``, joined by a
    midline joint ``spine`` of range +-``limit`` rad and torque ``torque`` N m (kp = torque, kd = torque / 20,
    as most shipped joints have it); the back hips keep their anchors, now on the rear half, whose frame
    sits at the spine (the root's origin), so the numbers do not change. The spine comes just before the
    back legs' joints, so the legs keep their order around it."""
    data = read_config_file(RIGID)
    body = data["links"][0]
    (x0, _), (x1, _) = body["capsule"]["from"], body["capsule"]["to"]
    r = body["capsule"]["radius"]
    body["capsule"] = {"from": [x0, 0.0], "to": [0.0, 0.0], "radius": r}
    data["links"].insert(1, {"name": "body_rear", "capsule": {"from": [0.0, 0.0], "to": [x1, 0.0], "radius": r}})
    for joint in data["joints"]:
        if joint["parent"] == body["name"] and joint["anchor"][0] < 0:
            joint["parent"] = "body_rear"
    # Depth-first (the schema's rule): the spine just before the first joint hung on the rear half.
    first_rear = next(i for i, j in enumerate(data["joints"]) if j["parent"] == "body_rear")
    data["joints"].insert(first_rear, {"name": SPINE, "parent": body["name"], "child": "body_rear", "anchor": [0.0, 0.0],
                              "limits": [-limit, limit], "torque_limit": torque, "kp": torque, "kd": torque / 20})
    data["name"] = f"{BASE}_spine"
    data["description"] = f"{data['description']} Body split by a spine of +-{limit:g} rad, {torque:g} N m."
    return data


def tail_on(data: dict, link: str, limit: float, torque: float, length: float) -> None:
    """Hang the ``tail`` link and joint (see ``tailed_config``) on the rear tip of ``data``'s link ``link``."""
    parent = next(l for l in data["links"] if l["name"] == link)
    thigh = next(l for l in data["links"] if l["name"].endswith("_upper"))["capsule"]["radius"]
    data["links"].append({"name": TAIL, "capsule": {"from": [0.0, 0.0], "to": [-length, 0.0], "radius": thigh}})
    data["joints"].append({"name": TAIL, "parent": link, "child": TAIL, "anchor": list(parent["capsule"]["to"]),
                           "limits": [-limit, limit], "torque_limit": torque, "kp": torque, "kd": torque / 20})


def tailed_config(limit: float, torque: float, length: float) -> dict:
    """four_legged, body rigid, with a link ``tail`` of ``length`` m hung on the body capsule's rear tip by a
    midline joint ``tail`` of range +-``limit`` rad and torque ``torque`` N m (gains as ``spined_config``'s).
    The tail is as thick as the upper legs, so it adds little mass; it comes last among the joints, as a
    branch of the root may (depth-first)."""
    data = read_config_file(RIGID)
    tail_on(data, data["links"][0]["name"], limit, torque, length)
    data["name"] = f"{BASE}_tail"
    data["description"] = f"{data['description']} A {length:g} m tail on the rear tip, +-{limit:g} rad, {torque:g} N m."
    return data


def spined_and_tailed_config(limit: float, torque: float, length: float) -> dict:
    """``spined_config`` with a tail (``tailed_config``'s, same range and torque) on the rear half's tip:
    the whole midline bends, as a newt's or a crocodile's does."""
    data = spined_config(limit, torque)
    tail_on(data, "body_rear", limit, torque, length)
    data["name"] = f"{data['name']}_tail"
    data["description"] = f"{data['description']} A {length:g} m tail on the rear half's tip."
    return data


def midline_config(kind: str, limit: float, torque: float, tail_length: float) -> dict:
    """The changed body ``kind`` (``spine``, ``tail`` or ``both``) as a config dict."""
    if kind == BOTH:
        return spined_and_tailed_config(limit, torque, tail_length)
    return spined_config(limit, torque) if kind == SPINE else tailed_config(limit, torque, tail_length)


def midline_body(kind: str, limit: float, torque: float, tail_length: float) -> SwimmerSpec:
    """``midline_config``, checked as a config file is."""
    what = {SPINE: "body split by a spine", TAIL: f"a {tail_length:g} m tail",
            BOTH: f"a spine and a {tail_length:g} m tail"}[kind]
    return parse_swimmer(midline_config(kind, limit, torque, tail_length), f"four_legged ({what}, +-{limit:g} rad)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hz", type=float, nargs="+", default=[0.5])
    ap.add_argument("--legs-amp", type=float, nargs="+", default=[1.0], help="share of each leg joint's range swept")
    ap.add_argument("--legs-right-amp", type=float, nargs="+", default=[-1.0], help="as open_loop_wave's --right-amp")
    ap.add_argument("--legs-left-amp", type=float, nargs="+", default=[1.0], help="the same for the left legs")
    ap.add_argument("--spine-bias", type=float, nargs="+", default=[0.0], help="held bend, share of half the range")
    ap.add_argument("--spine-amp", type=float, nargs="+", default=[0.0], help="flap, share of half the range")
    ap.add_argument("--spine-phase", type=float, nargs="+", default=[0.0], help="flap's phase ahead of the legs (rad)")
    ap.add_argument("--start-phase", type=float, nargs="+", default=[0.0], help="where in its cycle the stroke starts (rad)")
    ap.add_argument("--midline", choices=(SPINE, TAIL, BOTH), default=SPINE,
                    help="split the body by a spine, add a tail, or both (driven alike)")
    ap.add_argument("--tail-length", type=float, default=0.2, help="with --midline tail or both: the tail's length, m")
    ap.add_argument("--spine-limit", type=float, default=0.8)
    ap.add_argument("--spine-torque", type=float, default=60.0)
    ap.add_argument("--grid", type=int, default=80)
    ap.add_argument("--smoothing", type=float, default=0.2, help="actuator filter b (TaskSettings.action_smoothing)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--write-config", metavar="YAML", help="write the changed body (spined or tailed) as a swimmer config and stop")
    a = ap.parse_args()
    for name, values, lo, hi in (("--legs-amp", a.legs_amp, 0, 1), ("--legs-right-amp", a.legs_right_amp, -1, 1),
                                 ("--legs-left-amp", a.legs_left_amp, -1, 1),
                                 ("--spine-bias", a.spine_bias, -1, 1), ("--spine-amp", a.spine_amp, 0, 1)):
        if any(not lo <= v <= hi for v in values):
            raise SystemExit(f"{name}: every value must be in [{lo}, {hi}], got {values}")
    if any(not v > 0 for v in a.hz):
        raise SystemExit(f"--hz: every value must be > 0, got {a.hz}")
    if not a.tail_length > 0:
        raise SystemExit(f"--tail-length: must be > 0, got {a.tail_length}")
    try:
        spec = midline_body(a.midline, a.spine_limit, a.spine_torque, a.tail_length)
    except SwimmerConfigError as e:
        raise SystemExit(f"--spine-limit / --spine-torque / --tail-length: {e}")
    if a.write_config:
        import yaml
        with open(a.write_config, "w") as f:
            yaml.safe_dump(midline_config(a.midline, a.spine_limit, a.spine_torque, a.tail_length), f, sort_keys=False)
        load_swimmer(a.write_config)
        print(json.dumps({"wrote": a.write_config, "name": spec.name, "joints": list(spec.joint_names)}))
        return
    # A flap's phase means nothing without a flap: one row per stroke, not per phase.
    combos = [c for c in itertools.product(a.hz, a.legs_amp, a.legs_right_amp, a.spine_bias, a.spine_amp, a.spine_phase,
                                           a.legs_left_amp, a.start_phase) if c[4] > 0 or c[5] == a.spine_phase[0]]
    hz, legs_amp, right, bias, samp, sphase, left, start = (np.array(c, float) for c in zip(*combos))
    midline = [list(spec.joint_names).index(j) for j in ((SPINE, TAIL) if a.midline == BOTH else (a.midline,))]
    layout = limb_layout(spec)          # the back legs are limbs of the rear half; a spine or tail is on the midline
    zeros = np.zeros(len(combos))
    st = AssessSettings(grid=a.grid, threads=a.threads, directions=len(combos))
    clock = {"t": 0.0, "dt": SimSettings().control_dt}

    def act(_obs: np.ndarray) -> np.ndarray:
        phase = 2.0 * np.pi * hz * clock["t"] + start
        out = stroke_actions(phase, legs_amp, zeros, zeros, layout, left_amp=left, right_amp=right)
        out[:, midline] = np.clip(0.5 + 0.5 * (bias + samp * np.sin(phase + sphase)), 0.0, 1.0)[:, None]
        clock["t"] += clock["dt"]
        return out

    ro = rollouts(act, {"swimmer": spec, "action_smoothing": a.smoothing}, st, "rest", None, zeros)
    w = window_steps(ro, st)
    turned, rate = turn_measures(ro["heading"], ro["dt"], st.heading_deadline_s, w)
    # The whole body's axis, rear tip to front tip: a bent body points its head further round than itself.
    rear_link = spec.link_names[0] if a.midline == TAIL else "body_rear"
    front_tip, rear_tip = 0, 2 * spec.link_names.index(rear_link) + 1     # _capsule_ends: 2 per link, a then b
    axis = ro["ends"][:, :, front_tip] - ro["ends"][:, :, rear_tip]
    axis_turned, _ = turn_measures(np.arctan2(axis[..., 1], axis[..., 0]), ro["dt"], st.heading_deadline_s, w)
    rows = []
    for k, row in enumerate(measure(ro, st)):
        rows.append({"hz": hz[k], "legs_amp": legs_amp[k], "legs_left_amp": left[k], "legs_right_amp": right[k],
                          "start_phase": start[k], "spine_bias": bias[k],
                          "spine_amp": samp[k], "spine_phase": sphase[k], "midline": a.midline,
                          "tail_length": a.tail_length if a.midline != SPINE else None, "spine_limit": a.spine_limit,
                          "spine_torque": a.spine_torque, "grid": a.grid,
                          **{key: row[key] for key in ("cruise_speed_m_s", "cost_of_transport_j_per_m", "diverged")},
                          "turned_deg_by_deadline": round(float(turned[k]), 1),
                          "axis_turned_deg_by_deadline": round(float(axis_turned[k]), 1),
                          "turn_rate_deg_s": round(float(rate[k]), 2)})
        print(json.dumps(rows[-1]), flush=True)
    if len(a.start_phase) > 1:
        print_start_summary(rows, a.start_phase, st.heading_deadline_s, st.heading_tolerance_deg)


STROKE_KEYS = ("hz", "legs_amp", "legs_left_amp", "legs_right_amp", "spine_bias", "spine_amp", "spine_phase")


def print_start_summary(rows: list[dict], starts: list[float], deadline_s: float, tolerance_deg: float) -> None:
    """One ``by_start`` line per stroke (its turn by the deadline from each start phase, worst and best),
    then a ``sweep`` line: the best worst-case turn, how many strokes turn far enough for 15 of 16 goals
    (137.5 deg) from some start and from every start, and the median stroke's best-minus-worst."""
    by = {}
    for r in rows:
        by.setdefault(tuple(r[k] for k in STROKE_KEYS), {})[r["start_phase"]] = r["turned_deg_by_deadline"]
    need = 180.0 - 360.0 / 16 - tolerance_deg   # 157.5 deg less the tolerance: what 15 of 16 goals need
    spreads, worsts, some, every = [], [], 0, 0
    for key, turned in by.items():
        t = [turned[p] for p in starts]
        worsts.append(min(t))
        spreads.append(max(t) - min(t))
        some += max(t) >= need
        every += min(t) >= need
        print(json.dumps({"by_start": {**dict(zip(STROKE_KEYS, key)), "start_phase": list(starts),
                                       "turned_deg_by_deadline": t, "worst_deg": min(t), "best_deg": max(t)}}))
    print(json.dumps({"sweep": {"strokes": len(by), "deadline_s": deadline_s, "best_worst_deg": max(worsts),
                                "reach_137_5_from_some_start": int(some), "reach_137_5_from_every_start": int(every),
                                "median_spread_deg": round(float(np.median(spreads)), 1)}}), flush=True)


if __name__ == "__main__":
    main()
