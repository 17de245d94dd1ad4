"""Is a restarted teacher left-right symmetric? Its windows from recorded states beside those from the states' mirror images.

The closed loop's teacher windows (``closed_loop.teacher_labels.teacher_windows``) restart the dataset's
gait policy in the fluid from a state. A symmetric body in an isotropic fluid under a symmetric policy
would swim, from the mirror image of a state under the mirrored command, the mirror image of what it
swims from the state. This study draws ``--starts`` recorded frames (seeded), runs the teacher from each
and from its mirror image (``gait.symmetry.observation_mirror`` on the state and the control), reflects
the second run back, and prints one JSON line:

    joint_gap_per_spread    RMS joint-angle gap between the two after 1, 5, 10, 20 and ``--steps`` steps, over
                            the data's joint-angle spread
    heading_bias_rad        per start, the run's heading change less the mirrored run's reflected one, after
                            ``--steps`` steps (0 for a symmetric teacher; its mean and the count above 0 beside)
    restart_obs_gap         the observation of a mirrored start against the reflected observation of its
                            start (max abs; 0: the restart is symmetric)
    policy_action_gap_per_spread  the policy's action on reflected observations against its reflected action
                            (RMS over the actions' spread; 0: the policy is symmetric)

    .venv/bin/python studies/distil/teacher_mirror.py datasets/five_link_mix --starts 16 [--hydro simplified]
"""
from __future__ import annotations

import argparse
import json
from typing import Any, Dict, List, Optional

import numpy as np

from swimkit import layouts as L
from swimkit.closed_loop.teacher_labels import place, set_clock_to_beat, teacher_windows
from swimkit.dataset import schema as DS
from swimkit.distil.direct import control_layout, dataset_controls
from swimkit.body_mirror import observation_mirror
from swimkit.gait.teacher import Teacher
from swimkit.simulate.swimmer_config import load_swimmer


def mirror_gap(ds: DS.Dataset, starts: int, steps: int, seed: int = 0, grid: Optional[int] = None,
               threads: int = 2, hydro: Optional[str] = None) -> Dict[str, Any]:
    """The module docstring's numbers for ``starts`` frames of ``ds`` drawn with ``seed``, in the
    dataset's fluid or ``grid`` and ``hydro`` ("simplified": the same policy without the grid fluid)."""
    teacher = Teacher.load(ds.manifest["settings"]["policy"])
    spec = load_swimmer(teacher.swimmer)
    grid = int(ds.manifest["settings"]["grid"]) if grid is None else grid
    hydro = str(ds.manifest["settings"]["hydro"]) if hydro is None else hydro
    x, u = ds.frames[DS.STATE], dataset_controls(ds)
    idx = np.random.default_rng(seed).choice(len(x), starts, replace=False)
    S, C = L.body_state_layout(spec), control_layout(ds.speed_range is not None)
    (si, ss, sh), (ci, cs, ch) = observation_mirror(spec, S), observation_mirror(spec, C)
    a, _, pa = teacher_windows(teacher, x[idx], u[idx], steps, grid=grid, hydro=hydro, threads=threads)
    b, _, pb = teacher_windows(teacher, sh + ss * x[idx][:, si], ch + cs * u[idx][:, ci], steps, grid=grid,
                               hydro=hydro, threads=threads)
    policy = policy_gap(teacher, x[idx], u[idx], sh + ss * x[idx][:, si], ch + cs * u[idx][:, ci], C, grid, hydro)
    ja, jb = S.get(a, L.JOINT_ANGLES), S.get(sh + ss * b[..., si], L.JOINT_ANGLES)
    spread = float(S.get(x, L.JOINT_ANGLES).std())
    at = sorted({k for k in (1, 5, 10, 20, steps) if k <= steps})
    bias = pa[:, -1, 2] + pb[:, -1, 2]          # the run's heading change less the mirrored run's, reflected
    return {"starts": starts, "steps": steps, "grid": grid, "hydro": hydro, "seed": seed,
            "joint_gap_per_spread": {str(k): round(float(np.sqrt(((ja[:, k] - jb[:, k]) ** 2).mean())) / spread, 3)
                                     for k in at},
            "heading_bias_rad": [round(float(v), 4) for v in bias],
            "heading_bias_mean_rad": round(float(bias.mean()), 4), "heading_bias_above_0": int((bias > 0).sum()),
            **policy}


def policy_gap(teacher: Teacher, states: np.ndarray, controls: np.ndarray, mirrored: np.ndarray,
               mirrored_controls: np.ndarray, cl: L.Layout, grid: int, hydro: str) -> Dict[str, float]:
    """At the first step of the windows: how far the observation of each mirrored start is from the
    reflection of its start's (``restart_obs_gap``, max abs: the restart's symmetry), and how far the
    policy's action on the reflected observation is from the reflection of its action
    (``policy_action_gap_per_spread``, RMS over the actions' spread: the policy's symmetry)."""
    obs = []
    for st, uc in ((states, controls), (mirrored, mirrored_controls)):
        task = teacher.make_task(len(st), grid=grid, hydro=hydro, threads=1)
        easing = teacher.make_easing(len(st))
        place(task, easing, teacher, st, uc, cl)
        set_clock_to_beat(task)
        task.target[:] = easing.step()                     # as ``Teacher.drive`` observes
        obs.append(task.observe())
    oi, osc, osh = observation_mirror(task.spec, task.obs_layout)
    reflect_obs = lambda o: osh + osc * o[..., oi]  # noqa: E731
    # the policy's action is the joints' targets in [0, 1], reflected as the last action is
    ai, asc, ash = observation_mirror(task.spec, L.Layout.of((L.LAST_ACTION, task.spec.num_joints)))
    act, act_m = teacher.act(obs[0]), teacher.act(reflect_obs(obs[0]))
    spread = float(np.sqrt(((act - act.mean(0)) ** 2).mean()))
    return {"restart_obs_gap": round(float(np.abs(obs[1] - reflect_obs(obs[0])).max()), 4),
            "policy_action_gap_per_spread": round(float(np.sqrt(((ash + asc * act[..., ai] - act_m) ** 2).mean()))
                                                  / max(spread, 1e-12), 3)}


def main(argv: Optional[List[str]] = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dataset")
    ap.add_argument("--starts", type=int, default=16)
    ap.add_argument("--steps", type=int, default=30, help="control steps of each window (30: 1 s)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--grid", type=int, help="the fluid's grid (default the dataset's)")
    ap.add_argument("--hydro", choices=("cfd", "simplified"), help="the fluid model (default the dataset's)")
    a = ap.parse_args(argv)
    print(json.dumps({"dataset": a.dataset, **mirror_gap(DS.load_dataset(a.dataset), a.starts, a.steps, a.seed, a.grid,
                                                         hydro=a.hydro)}))


if __name__ == "__main__":
    main()
