"""Has a limb stroke's thrust converged at 80²? A prescribed limb stroke on each limbed body, on several
grids and with its limbs made thicker, in the grid fluid from rest; one JSON line per body x grid x
limb thickness with the mean thrust and the speed per stroke.

    .venv/bin/python studies/gait/limb_thrust_resolution.py --grids 80 120 160 --thickness 1 1.5 2 \
        > out/limb_thrust/results.jsonl

Bodies (``--bodies``): ``alien``, ``four_legged`` (spined and tailed, as shipped) and ``four_legged_rigid``
(the thesis' rigid body), or any swimmer name or YAML path.
The stroke is ``stroke_prior.stroke_actions``' mirrored limb stroke (the fastest forward one of
docs/results/2026-12-15-limbs-across-the-body.md): every limb's first joint swings over its whole range
(``--amp``) as a sine at ``--hz``, each joint further out lags it by ``--lag`` (alien: -1.6, the elbow
1.6 rad ahead; the four-legged bodies: 0), the right limbs mirror the left ones, pairs in phase, midline
joints (a spine, a tail) held straight; through the actuator filter the policies train with (0.2).

``--thickness K`` multiplies the radius of every limb link (the links below a joint anchored off the
body's midline) by K, in a changed body built at run time (``thickened``; the shipped files are left
alone). The limbs keep their density, so they are heavier too. The fluid window is 3 shipped body lengths
at every thickness, so each grid has one cell size per body (``cell_m``; ``limb_radius_cells``: the
thickest limb's radius in cells). With ``--strength-follows-thickness`` the limb joints' torque limit, kp
and kd grow by K as well, so that the heavier limbs keep the swing the servos gave the thin ones.

Two episodes per setting, each ``--strokes`` strokes long, heading 0, at rest, mid-range joints:

``free``: the body swims. Speed per stroke = the centre of mass's forward displacement over that stroke /
its period; ``speed_m_s`` is the mean over the second half of the strokes, ``body_lengths_per_s`` that /
the body length (as ``gait-eval`` defines it, the shipped body's: a thicker limb does not lengthen it).

``held``: every link off the limbs (body, spine half, tail) is given 1000 x water's density, so the body
barely moves and the limbs stroke against still water, as a tethered swimmer does. The water's net force
on the whole body is the rate of change of its momentum P = M v_com (no other external force acts); the
stroke's mean thrust (N per metre of depth, 2D) is the least-squares slope of P's forward component over
every stroke but the first (the start-up), and ``thrust_per_stroke_n_per_m`` its change over each stroke /
the period (the wake is unsteady: single strokes scatter). ``held_speed_m_s`` says how far from still the
held body got (it must be small beside the free speed).

``limb_swing_*_rad``: the limbs' first joints' peak-to-peak angle over the second half (mean over limbs), what
the servos achieved of the prescribed swing (thicker limbs are heavier and push more water: a torque limit
may cut the swing). Every line also has the thrust per stroke (``thrust_per_stroke_n_per_m``), the free speed per stroke, the
CFL sub-steps per control step and the wall time. Takes the options above; hands on JSON lines.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import time

import numpy as np

from swimkit.gait.drivers import rest_start
from swimkit.gait.stroke_prior import limb_layout, stroke_actions
from swimkit.simulate.swimmer_config import (SwimmerConfigError, SwimmerSpec, config_path, load_swimmer,
                                             parse_swimmer, read_config_file)
from swimkit.simulate.simulation import SimSettings
from swimkit.simulate.task import SwimTask, TaskSettings

LAGS = {"alien": -1.6}                 # the fastest forward alien stroke; the four-legged bodies: 0
HELD_DENSITY = 1.0e6                   # kg/m², 1000 x water: a tether (beyond the config checker's 30,000)
SMOOTHING = 0.2


def limb_links(spec: SwimmerSpec) -> set[str]:
    """Names of the links a limb is made of: the child of every joint whose limb side is not the midline."""
    side = limb_layout(spec)[2]
    return {j.child for j, s in zip(spec.joints, side) if s != 0}


def thickened(body: str, thickness: float, held: bool, strength: float = 1.0) -> SwimmerSpec:
    """``body``'s config with every limb link's radius x ``thickness``, every limb joint's torque limit, kp and
    kd x ``strength`` and, if ``held``, every other link at ``HELD_DENSITY``; built at run time from the
    shipped file, which is left alone."""
    path = config_path(body)
    spec = parse_swimmer(read_config_file(path), str(path))
    limbs = limb_links(spec)
    what = f"limbs x{thickness:g} thick" + (", held" if held else "")
    # Changed on the checked spec, not in its file: the checker's window rule (reach at rest <= the body's
    # length) refuses alien's doubled arms by 1 cm, but the window here is 3 shipped lengths at every
    # thickness (``window``), which holds them (``rest_reach_m`` in each line); and a tether is denser than
    # the checker's bound on link density.
    links = tuple(dataclasses.replace(l, radius=thickness * l.radius) if l.name in limbs
                  else dataclasses.replace(l, density=HELD_DENSITY) if held else l for l in spec.links)
    joints = tuple(dataclasses.replace(j, torque_limit=strength * j.torque_limit, kp=strength * j.kp, kd=strength * j.kd)
                   if j.child in limbs else j for j in spec.joints)
    what += f", limb joints x{strength:g} strong" if strength != 1 else ""
    return dataclasses.replace(spec, links=links, joints=joints, description=f"{spec.description} ({what})")


def window(body: str) -> float:
    """The fluid window's side (m): 3 of the shipped body's lengths, whatever the limbs' thickness, so that a
    grid has one cell size per body."""
    return 3.0 * load_swimmer(config_path(body)).total_length


def total_mass(spec: SwimmerSpec) -> float:
    """kg per metre of depth."""
    return float(sum(link.density * link.area for link in spec.links))


def run_episode(spec: SwimmerSpec, grid: int, extent: float, hz: float, amp: float, lag: float, strokes: int,
                threads: int) -> dict[str, np.ndarray | float]:
    """One stroked episode from rest; per control step the COM position and velocity (world, (T+1, 2))."""
    task = SwimTask(1, spec, hydro="cfd", grid=grid, threads=threads, seed=0,
                    task=TaskSettings(action_smoothing=SMOOTHING, max_episode_steps=2 ** 31 - 1),
                    sim_settings=SimSettings(extent=extent))
    task.reset_one(0, {"heading": 0.0, "target_direction": (1.0, 0.0), **rest_start(spec)})
    layout = limb_layout(spec)
    dt = task.control_dt
    steps = int(round(strokes / hz / dt))
    com = [task.sims[0].com()[0]]
    vel = [task.sims[0].com()[1]]
    substeps, angles = [], []
    one = np.ones(1)
    for t in range(steps):
        a = stroke_actions(np.array([2 * np.pi * hz * t * dt]), amp * one, lag * one, 0 * one, layout)
        _, _, term, _, info = task.step(a)
        if term[0]:
            raise RuntimeError(f"{spec.name} at {grid}²: diverged at step {t} ({info['diverged'][0]})")
        com.append(task.com[0].copy())
        vel.append(task.com_velocity[0].copy())
        substeps.append(float(info["substeps"][0]))
        angles.append(task.joint_angles()[0].copy())
    first = np.flatnonzero((layout[2] != 0) & (layout[0] == 0))      # every limb's first joint
    late = np.asarray(angles)[len(angles) // 2:, first]
    return {"com": np.asarray(com), "vel": np.asarray(vel), "dt": dt, "substeps": float(np.mean(substeps)),
            "swing": float(np.mean(np.ptp(late, axis=0)))}


def per_stroke(ep: dict, hz: float, strokes: int) -> tuple[np.ndarray, np.ndarray]:
    """Per stroke k: the forward (x) COM displacement / period, and the momentum-rate ratio Δv_x / period
    (multiply by the mass for a force)."""
    n = ep["com"].shape[0] - 1
    edges = np.round(np.arange(strokes + 1) * n / strokes).astype(int)
    period = 1.0 / hz
    speed = np.array([(ep["com"][b, 0] - ep["com"][a, 0]) / period for a, b in zip(edges[:-1], edges[1:])])
    accel = np.array([(ep["vel"][b, 0] - ep["vel"][a, 0]) / period for a, b in zip(edges[:-1], edges[1:])])
    return speed, accel


def measure(body: str, grid: int, thickness: float, hz: float, amp: float, lag: float, strokes: int,
            threads: int, strength: float = 1.0) -> dict:
    t0 = time.perf_counter()
    free_spec, held_spec = thickened(body, thickness, False, strength), thickened(body, thickness, True, strength)
    length = load_swimmer(config_path(body)).total_length
    extent = window(body)
    free = run_episode(free_spec, grid, extent, hz, amp, lag, strokes, threads)
    held = run_episode(held_spec, grid, extent, hz, amp, lag, strokes, threads)
    speed, _ = per_stroke(free, hz, strokes)
    held_speed, held_accel = per_stroke(held, hz, strokes)
    mass = total_mass(held_spec)
    thrust = mass * held_accel
    first = int(round((held["vel"].shape[0] - 1) / strokes))      # the end of the first stroke
    late = slice(strokes // 2, strokes)
    return {"body": body, "grid": grid, "thickness": thickness, "strength": strength, "hz": hz, "amp": amp, "lag": lag,
            "strokes": strokes, "body_length_m": round(length, 4),
            "cell_m": round(extent / grid, 5), "limb_radius_cells": round(max(l.radius for l in free_spec.links
                                                                            if l.name in limb_links(free_spec)) * grid / extent, 2),
            "rest_reach_m": round(free_spec.rest_reach, 4),
            "thrust_n_per_m": round(float(mass * np.polyfit(np.arange(first, held["vel"].shape[0]) * held["dt"],
                                                             held["vel"][first:, 0], 1)[0]), 4),
            "thrust_per_stroke_n_per_m": [round(float(x), 4) for x in thrust],
            "speed_m_s": round(float(speed[late].mean()), 4),
            "body_lengths_per_s": round(float(speed[late].mean()) / length, 4),
            "speed_per_stroke_m_s": [round(float(x), 4) for x in speed],
            "held_speed_m_s": round(float(np.abs(held_speed).max()), 4),
            "held_mass_kg_per_m": round(mass, 2), "free_mass_kg_per_m": round(total_mass(free_spec), 2),
            "limb_swing_free_rad": round(free["swing"], 3), "limb_swing_held_rad": round(held["swing"], 3),
            "substeps_free": round(free["substeps"], 2), "substeps_held": round(held["substeps"], 2),
            "wall_s": round(time.perf_counter() - t0, 1)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bodies", nargs="+", default=["alien", "four_legged", "four_legged_rigid"])
    ap.add_argument("--grids", type=int, nargs="+", default=[80, 120, 160])
    ap.add_argument("--thickness", type=float, nargs="+", default=[1.0, 1.5, 2.0])
    ap.add_argument("--hz", type=float, default=0.5)
    ap.add_argument("--amp", type=float, default=1.0, help="share of each limb joint's range swept (0-1]")
    ap.add_argument("--lag", type=float, default=None, help="rad, each joint further out (default: per body)")
    ap.add_argument("--strokes", type=int, default=6)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--strength-follows-thickness", action="store_true",
                    help="scale the limb joints' torque limit, kp and kd by the thickness too (the heavier limbs "
                         "keep their swing)")
    a = ap.parse_args()
    if not (a.hz > 0 and 0 < a.amp <= 1 and a.strokes >= 2):
        raise SystemExit(f"--hz must be > 0, --amp in (0, 1], --strokes >= 2; got {a.hz}, {a.amp}, {a.strokes}")
    if any(not 0.5 <= k <= 4 for k in a.thickness):
        raise SystemExit(f"--thickness: every value must be in [0.5, 4], got {a.thickness}")
    for body in a.bodies:
        try:
            spec = load_swimmer(config_path(body))
        except SwimmerConfigError as e:
            raise SystemExit(str(e))
        if not limb_links(spec):
            raise SystemExit(f"--bodies: {body} has no limbs off its midline")
    for body in a.bodies:
        lag = a.lag if a.lag is not None else LAGS.get(body, 0.0)
        for grid in a.grids:
            for k in a.thickness:
                strength = k if a.strength_follows_thickness else 1.0
                print(json.dumps(measure(body, grid, k, a.hz, a.amp, lag, a.strokes, a.threads, strength)), flush=True)


if __name__ == "__main__":
    main()
