"""The reward's terms, per step, of one gait policy in the grid fluid: which term its return is made of
(one JSON line).

    .venv/bin/python studies/gait/reward_parts.py runs/gait_fluid/four_legged --grid 80

Takes a gait policy (run folder or checkpoint); runs ``--envs`` episodes of ``--steps`` control steps
toward random goals from the task's random starts, with the task settings the policy trained with
(``--speed M/S``: every episode asks that speed instead of a drawn one), and hands on the mean of each
term (``SwimTask`` info: velocity, direction, energy, exploration, facing), the mean joint power, the energy
bound and the fraction of steps the energy term penalised. ``--start-stroke``: act instead with the stroke a
stroke-generator run started from (its ``generator_start_hz``, ``StrokeGenerator.stroke_modulation``), the
same at every step: what that run's training began with.
"""
import argparse
import json

import numpy as np

import swimkit.simulate as sim
from swimkit.gait.drivers import task_settings_for
from swimkit.gait.export import FrozenPolicy

TERMS = ("reward_velocity", "reward_direction", "reward_energy", "reward_exploration", "reward_facing", "power")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("policy")
    ap.add_argument("--grid", type=int, default=80)
    ap.add_argument("--envs", type=int, default=4)
    ap.add_argument("--steps", type=int, default=256)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--speed", type=float, default=None, metavar="M/S",
                    help="ask every episode for this desired speed (a policy trained with --speed-range)")
    ap.add_argument("--start-stroke", action="store_true",
                    help="act with the start stroke of a run trained with --generator-start-hz, not its policy")
    a = ap.parse_args()
    pol = FrozenPolicy.load(a.policy)
    rc = pol.run_config
    if a.speed is not None and rc.get("speed_range") is None:
        ap.error(f"--speed: {a.policy} was trained without a desired-speed input")
    if a.start_stroke and not float(rc.get("generator_start_hz", 0.0)) > 0:
        ap.error(f"--start-stroke: {a.policy} was not started at a stroke (no generator_start_hz recorded)")
    env = sim.SwimVecEnv(a.envs, swimmer=rc["swimmer"], hydro="cfd", grid=a.grid, threads=1, seed=a.seed,
                         max_episode_steps=a.steps + 1, task_settings=task_settings_for(rc))
    obs, _ = env.reset(seed=a.seed)
    if a.speed is not None:
        obs = np.stack([env.reset_env(i, {"desired_speed": a.speed}) for i in range(a.envs)])
    act = pol.act
    if a.start_stroke:
        start = env.stroke_generator.stroke_modulation(float(rc["generator_start_hz"]), float(rc.get("generator_start_lag", 0.0)))
        act = lambda o: np.tile(start, (len(o), 1)).astype(np.float32)  # noqa: E731
    acc: dict[str, list[np.ndarray]] = {k: [] for k in (*TERMS, "reward")}
    for _ in range(a.steps):
        obs, r, _, _, info = env.step(act(obs))
        for k in TERMS:
            acc[k].append(np.asarray(info.get(k, 0.0), float))
        acc["reward"].append(np.asarray(r, float))
    energy = np.asarray(acc["reward_energy"])
    out = {"policy": a.policy, "start_stroke": a.start_stroke, "swimmer": rc["swimmer"], "grid": a.grid, "desired_speed": a.speed,
           "energy_bound_w": float(env._task.energy_bound),
           **{f"mean_{k}": round(float(np.mean(v)), 4) for k, v in acc.items()},
           "fraction_of_steps_energy_penalised": round(float(np.mean(energy < 0)), 4)}
    env.close()
    print(json.dumps(out), flush=True)


if __name__ == "__main__":
    main()
