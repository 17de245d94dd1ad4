"""Does a gait policy turn as well to its left as to its right? One JSON line per requested speed x goal.

    .venv/bin/python studies/gait/turn_sides.py models/four_link/gait_policy.pt --goals 157.5 179.5 180.5 202.5

Takes a gait policy (run folder or checkpoint); runs ``gait-eval --full``'s rest-start episodes
(``assess.rollouts``, same settings) toward each ``--goals`` angle (degrees, world, from heading 0) at
each of its slow / cruise / fast requests, and hands on, per episode: the speed toward the goal over
the episode, the turn time, the root heading at every whole second (unwrapped, degrees), and the mean
heading error over the last ``window_seconds`` (signed: + is left of the goal), and where the turn left it:
the COM's displacement along the goal and to its left when it first faced it (within the evaluation's
20°), and its speed toward the goal from then on. A goal behind costs the 10 s speed what the swimmer
loses before facing it (ground swum away) plus what it is slow to gain after. A goal just left of
straight behind (179.5°) is turned to counter-clockwise, one just right (180.5°) clockwise, so a pair of
them shows a lopsided policy; a steady signed error of the same sign on both sides shows it too.
"""
import argparse
import json
import math

import numpy as np

from swimkit.evaluate.assess import AssessSettings, eval_speeds, measure, rollouts, window_steps
from swimkit.gait.export import FrozenPolicy


def ground_at_turn(com: np.ndarray, goal: np.ndarray, turn_step: int | None, dt: float) -> dict:
    """From a (steps, 2) COM track and a unit goal: the displacement along the goal and to its left at step
    ``turn_step`` (m), and the speed toward the goal from that step to the end (m/s); None without a turn."""
    if turn_step is None or turn_step >= com.shape[0] - 1:
        return {"along_at_turn_m": None, "left_at_turn_m": None, "speed_after_turn_m_s": None}
    d = com[turn_step] - com[0]
    left = np.array([-goal[1], goal[0]])
    after = (com[-1] - com[turn_step]) @ goal / (dt * (com.shape[0] - 1 - turn_step))
    return {"along_at_turn_m": round(float(d @ goal), 4), "left_at_turn_m": round(float(d @ left), 4),
            "speed_after_turn_m_s": round(float(after), 4)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("policy")
    ap.add_argument("--goals", type=float, nargs="+", default=[157.5, 179.5, 180.5, 202.5], metavar="DEG")
    ap.add_argument("--grid", type=int, default=80)
    ap.add_argument("--seconds", type=float, default=AssessSettings.seconds)
    a = ap.parse_args()
    pol = FrozenPolicy.load(a.policy)
    rc = pol.run_config
    st = AssessSettings(grid=a.grid, seconds=a.seconds)
    angles = np.radians(a.goals)
    for name, speed in eval_speeds(rc.get("speed_range")):
        ro = rollouts(pol.act, rc, st, "rest", speed, angles)
        heading = np.degrees(np.unwrap(ro["heading"], axis=0))
        per_s = int(round(1.0 / ro["dt"]))
        w = window_steps(ro, st)
        for i, row in enumerate(measure(ro, st)):
            err = (heading[-w:, i] - a.goals[i] + 180.0) % 360.0 - 180.0
            turn = None if row["turn_time_s"] is None else int(round(row["turn_time_s"] / ro["dt"])) - 1
            ground = ground_at_turn(ro["com"][:, i], ro["goals"][i], turn, ro["dt"])
            print(json.dumps({"speed_name": name, "desired_speed_m_s": speed, "goal_deg": a.goals[i],
                              "speed_toward_target_m_s": row["speed_toward_target_m_s"],
                              "turn_time_s": row["turn_time_s"],
                              "heading_each_second_deg": [round(float(h), 1) for h in heading[per_s - 1::per_s, i]],
                              "late_heading_error_deg": round(float(np.degrees(math.atan2(
                                  np.sin(np.radians(err)).mean(), np.cos(np.radians(err)).mean()))), 1),
                              **ground}),
                  flush=True)


if __name__ == "__main__":
    main()
