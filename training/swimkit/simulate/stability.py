"""Stability of the coupled fluid-body solve under the motion swimmers actually make.

Takes swimmer names, grid sizes and, optionally, gait policies (a callable observation -> action
with the TaskSettings it was trained with). Hands on one JSON-able row per (swimmer, grid, check):
divergences, the largest CFL number a sub-step reached, the largest relative residual the pressure
solve stopped at (and how often it stopped above its tolerance) and the energy growth.

Checks:
    policy   the gait policy from rest toward evenly spaced world directions
    random   smooth random actuation: a clamped random walk on the actions, fresh episodes
    passive  no actuation (zero PD gains) from a random kick: body + fluid kinetic energy must not grow

Every divergence carries a replay record (initial body state, target, action seed) that
``replay`` steps again on one simulation with per-sub-step traces, deterministically.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any, Callable

import numpy as np

from swimkit import layouts as L
from swimkit.simulate.simulation import SimSettings, Simulation
from swimkit.simulate.swimmer_config import SwimmerSpec, load_swimmer
from swimkit.simulate.task import SwimTask, TaskSettings

Policy = Callable[[np.ndarray], np.ndarray]

#: random-walk step of each action per control step, and its initial spread (actions are in [0, 1])
RANDOM_WALK_STEP = 0.08


def _rowwise(policy: Policy) -> Policy:
    """The policy one observation at a time: a batched matrix product may round a row differently
    with another batch size, and a chaotic flow amplifies that, so replays evaluate alike."""
    return lambda obs: np.concatenate([policy(o[None]) for o in np.atleast_2d(obs)], axis=0)


def _trace_summary(acc: dict[str, float], traces: list[list[dict]]) -> None:
    for sim_trace in traces:
        for t in sim_trace:
            acc["max_cfl"] = max(acc["max_cfl"], t["cfl"])
            acc["max_residual"] = max(acc["max_residual"], t["solver_residual"])
            acc["unconverged_substeps"] += 0 if t["solver_converged"] else 1
            acc["max_substep_iters"] = max(acc["max_substep_iters"], t["solver_iters"])
            acc["substeps"] += 1


def _new_acc() -> dict[str, float]:
    return {"max_cfl": 0.0, "max_residual": 0.0, "unconverged_substeps": 0, "max_substep_iters": 0, "substeps": 0}


def _task(swimmer: SwimmerSpec, n: int, grid: int, hydro: str, task: TaskSettings, threads: int, seed: int,
          overrides: dict | None = None) -> SwimTask:
    settings = SimSettings(**{**(overrides or {}), "trace": True})
    return SwimTask(n, swimmer, hydro=hydro, grid=grid, threads=threads, seed=seed, task=task, sim_settings=settings)


def _run(t: SwimTask, steps: int, actions: Callable[[np.ndarray, int], np.ndarray], acc: dict, starts: list[dict],
         check: str, swimmer: str, grid: int, hydro: str, extra: dict) -> list[dict]:
    """Steps every simulation ``steps`` times; returns one replay record per diverged simulation."""
    obs = t.observe()
    alive = np.ones(t.num_envs, bool)
    failures = []
    for k in range(steps):
        a = actions(obs, k)
        obs, _, term, _, info = t.step(a)
        _trace_summary(acc, [tr for i, tr in enumerate(t.batch.core.traces()) if alive[i]])
        for i in np.nonzero(alive & np.asarray(term, bool))[0]:
            failures.append({"check": check, "swimmer": swimmer, "grid": grid, "hydro": hydro, "sim": int(i),
                             "control_step": k, "reason": info["diverged"][i], **starts[i], **extra})
        alive &= ~np.asarray(term, bool)
        if not alive.any():
            break
    return failures


def _start_records(t: SwimTask) -> list[dict]:
    return [{"q": t.q[i].tolist(), "v": t.v[i].tolist(), "last_action": t.last_action[i].tolist(),
             "target": t.target[i].tolist()} for i in range(t.num_envs)]


def random_actuation(swimmer: str, grid: int, sims: int = 16, steps: int = 300, episodes: int = 1, seed: int = 0,
                     hydro: str = "cfd", threads: int = 2, overrides: dict | None = None) -> dict[str, Any]:
    """``episodes`` rounds of ``sims`` simulations x ``steps`` control steps of smooth random actuation.
    ``overrides``: SimSettings fields to change (kept in the replay records)."""
    spec = load_swimmer(swimmer)
    acc, failures = _new_acc(), []
    t = _task(spec, sims, grid, hydro, TaskSettings(max_episode_steps=steps + 1), threads, seed, overrides)
    for ep in range(episodes):
        for i in range(sims):
            t.reset_one(i)
        starts = _start_records(t)
        rngs = [np.random.default_rng([seed, ep, i]) for i in range(sims)]
        for i in range(sims):
            starts[i]["action_seed"] = [seed, ep, i]
        state = {"a": t.last_action.copy()}

        def actions(_obs, _k):
            step = np.stack([r.normal(0.0, RANDOM_WALK_STEP, t.n_joints) for r in rngs])
            state["a"] = np.clip(state["a"] + step, 0.0, 1.0)
            return state["a"]
        failures += _run(t, steps, actions, acc, starts, "random", swimmer, grid, hydro,
                         {"steps": steps, "overrides": dict(overrides or {})})
    return {"check": "random", "swimmer": swimmer, "grid": grid, "hydro": hydro,
            "control_steps": sims * steps * episodes, "divergences": len(failures), **acc, "failures": failures}


def policy_rollouts(swimmer: str, grid: int, policy: Policy, task: TaskSettings, directions: int = 16,
                    seconds: float = 10.0, hydro: str = "cfd", threads: int = 2, seed: int = 0,
                    overrides: dict | None = None) -> dict[str, Any]:
    """The gait policy from rest (heading 0, joints at mid-range) toward ``directions`` world directions."""
    spec = load_swimmer(swimmer)
    steps = int(round(seconds * 30.0))
    t = _task(spec, directions, grid, hydro, dataclasses.replace(task, max_episode_steps=steps + 1), threads, seed,
              overrides)
    mid = 0.5 * (np.array(spec.joint_lower) + np.array(spec.joint_upper))
    for i in range(directions):
        a = 2 * math.pi * i / directions
        t.reset_one(i, {"heading": 0.0, "target_direction": [math.cos(a), math.sin(a)], "joint_angles": mid,
                        "velocity": np.zeros(t.sims[i].core.nv)})
    starts = _start_records(t)
    acc = _new_acc()
    act = _rowwise(policy)
    failures = _run(t, steps, lambda obs, _k: act(obs), acc, starts, "policy", swimmer, grid, hydro,
                    {"steps": steps, "overrides": dict(overrides or {})})
    return {"check": "policy", "swimmer": swimmer, "grid": grid, "hydro": hydro, "control_steps": directions * steps,
            "divergences": len(failures), **acc, "failures": failures}


def passive_energy(swimmer: str, grid: int, seconds: float = 2.0, seed: int = 0, hydro: str = "cfd",
                   joint_speed: float = 3.0, root_speed: float = 0.3, tolerance: float = 1e-9) -> dict[str, Any]:
    """Zero PD gains, a random kick, no actuation: body + fluid kinetic energy may only fall.

    ``energy_growth`` is the largest change of the total over any control step relative to the
    initial energy (negative: it fell every step); ``passed`` when it stays at or below
    ``tolerance`` (the validation table's energy check uses the same 1e-9)."""
    base = load_swimmer(swimmer)
    spec = dataclasses.replace(base, joints=tuple(dataclasses.replace(j, kp=0.0, kd=0.0) for j in base.joints))
    rng = np.random.default_rng(seed)
    sim = Simulation(spec, SimSettings(hydro=hydro, grid=grid, trace=True))
    n = spec.num_joints
    lo, hi = np.array(spec.joint_lower), np.array(spec.joint_upper)
    angles = 0.5 * (lo + hi) + rng.uniform(-0.25, 0.25, n) * (hi - lo)
    V = sim.v_layout
    vel = np.zeros(V.total)
    d = rng.uniform(-math.pi, math.pi)
    V.set(vel, L.ROOT_LINEAR_VELOCITY, (root_speed * math.cos(d), root_speed * math.sin(d)))
    V.set(vel, L.JOINT_VELOCITIES, rng.uniform(-joint_speed, joint_speed, n))
    sim.reset(heading=float(rng.uniform(-math.pi, math.pi)), joint_angles=angles, velocity=vel)
    e0 = sum(sim.kinetic_energy().values())
    acc = _new_acc()
    prev, growth, diverged = e0, -math.inf, ""
    for _ in range(int(round(seconds * 30.0))):
        rep = sim.step(angles)
        _trace_summary(acc, [rep.get("trace", [])])
        if rep["diverged"]:
            diverged = rep["reason"]
            break
        e = sum(sim.kinetic_energy().values())
        growth = max(growth, (e - prev) / e0)
        prev = e
    return {"check": "passive", "swimmer": swimmer, "grid": grid, "hydro": hydro, "initial_energy": e0,
            "final_energy": prev, "energy_growth": growth, "divergences": int(bool(diverged)), "reason": diverged,
            "passed": growth <= tolerance and not diverged, **acc}


def replay(record: dict, policy: Policy | None = None, task: TaskSettings | None = None) -> list[dict]:
    """Steps one diverged run again from its record with per-sub-step traces: one dict per sub-step
    (control step, sub-step, the trace fields), ending where it diverges."""
    spec = load_swimmer(record["swimmer"])
    t = _task(spec, 1, int(record["grid"]), record.get("hydro", "cfd"),
              dataclasses.replace(task or TaskSettings(), max_episode_steps=int(record["steps"]) + 1), 1, 0,
              record.get("overrides"))
    t.reset_one(0, {"target_direction": record["target"],
                    "body_state": {"q": np.array(record["q"]), "v": np.array(record["v"]),
                                   "last_action": np.array(record["last_action"])}})
    if record["check"] == "random":
        rng = np.random.default_rng(record["action_seed"])
        state = {"a": t.last_action.copy()}

        def actions(_obs):
            state["a"] = np.clip(state["a"] + rng.normal(0.0, RANDOM_WALK_STEP, t.n_joints), 0.0, 1.0)
            return state["a"]
    elif policy is None:
        raise ValueError(f"record of check {record['check']!r} needs the gait policy to replay")
    else:
        actions = _rowwise(policy)
    rows = []
    obs = t.observe()
    for k in range(int(record["steps"])):
        obs, _, term, _, info = t.step(actions(obs))
        for s, tr in enumerate(t.batch.core.traces()[0]):
            rows.append({"control_step": k, "substep": s, **tr})
        if term[0]:
            rows[-1]["diverged"] = info["diverged"][0]
            break
    return rows
