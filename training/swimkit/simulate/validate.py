"""Validation of the simulator (`make validate-sim`): four physical checks, printed as one JSON table.

1. Lid-driven cavity, Re = 100: centreline velocities against Ghia, Ghia & Shin (1982).
2. Energy: a passive body gliding in still water; body + fluid kinetic energy never grows.
3. Heading isotropy: the same glide at headings 0, 15, 30, 45 degrees decelerates alike (within 5 %).
4. Self-propulsion: a fixed sinusoidal gait swims forward with both hydrodynamics models, and only
   the CFD one leaves a vortex wake.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from swimkit.layouts import ROOT_LINEAR_VELOCITY
from swimkit.simulate.gaits import traveling_wave
from swimkit.simulate.simulation import SimSettings, Simulation, lid_driven_cavity

# Ghia, Ghia & Shin (1982), Re = 100: u(x = 0.5, y) and v(x, y = 0.5).
GHIA_Y = [0.0, 0.0547, 0.0625, 0.0703, 0.1016, 0.1719, 0.2813, 0.4531, 0.5, 0.6172, 0.7344, 0.8516, 0.9531, 0.9609, 0.9688, 0.9766, 1.0]
GHIA_U = [0.0, -0.03717, -0.04192, -0.04775, -0.06434, -0.10150, -0.15662, -0.21090, -0.20581, -0.13641, 0.00332, 0.23151,
          0.68717, 0.73722, 0.78871, 0.84123, 1.0]
GHIA_X = [0.0, 0.0625, 0.0703, 0.0781, 0.0938, 0.1563, 0.2266, 0.2344, 0.5, 0.8047, 0.8594, 0.9063, 0.9453, 0.9531, 0.9609, 0.9688, 1.0]
GHIA_V = [0.0, 0.09233, 0.10091, 0.10890, 0.12317, 0.16077, 0.17507, 0.17527, 0.05454, -0.24533, -0.22445, -0.16914, -0.10313,
          -0.08864, -0.07391, -0.05906, 0.0]

CAVITY_TOLERANCE = 0.02      # max |error| / lid speed
ISOTROPY_TOLERANCE = 0.05    # (max - min) / mean of the speed kept after the glide
ENERGY_TOLERANCE = 1e-9      # relative growth allowed per step (round-off)


def check_cavity(resolution: int = 64) -> dict:
    r = lid_driven_cavity(reynolds=100.0, resolution=resolution, t_end=40.0)
    u = np.interp(GHIA_Y, r["y"], r["u_centre"])
    v = np.interp(GHIA_X, r["x"], r["v_centre"])
    err_u, err_v = float(np.max(np.abs(u - GHIA_U))), float(np.max(np.abs(v - GHIA_V)))
    return {"name": "cavity_re100", "resolution": resolution, "max_error_u": round(err_u, 5), "max_error_v": round(err_v, 5),
            "tolerance": CAVITY_TOLERANCE, "steps": r["steps"], "steady_change_rate": r["change_rate"],
            "pass": bool(max(err_u, err_v) <= CAVITY_TOLERANCE), "profile": {"y": r["y"], "u": r["u_centre"], "x": r["x"], "v": r["v_centre"]}}


def _glide(heading_deg: float, grid: int, seconds: float, speed: float = 0.3, swimmer: str = "four_link"):
    sim = Simulation(swimmer, SimSettings(hydro="cfd", grid=grid))
    h = math.radians(heading_deg)
    vel = np.zeros(sim.v_layout.total)
    sim.v_layout.set(vel, ROOT_LINEAR_VELOCITY, (speed, 0.0))  # along the root's forward axis
    # A non-grid-aligned start position too, so nothing lines up with the cells by construction.
    sim.reset(position=(0.013, -0.021), heading=h, velocity=vel)
    targets = np.zeros(sim.spec.num_joints)
    energies, speeds = [], []
    for _ in range(int(round(seconds * 30))):
        rep = sim.step(targets)
        if rep["diverged"]:
            raise RuntimeError(f"glide diverged: {rep['reason']}")
        e = sim.kinetic_energy()
        energies.append(e["body"] + e["fluid"])
        speeds.append(float(np.linalg.norm(sim.com()[1])))
    return np.array(energies), np.array(speeds)


def check_energy(grid: int = 80, seconds: float = 2.0) -> dict:
    energies, _ = _glide(20.0, grid, seconds)
    growth = np.diff(energies) / energies[:-1]
    worst = float(growth.max())
    return {"name": "passive_energy", "grid": grid, "steps": len(energies), "energy_start": float(energies[0]),
            "energy_end": float(energies[-1]), "max_relative_growth_per_step": worst, "tolerance": ENERGY_TOLERANCE,
            "pass": bool(worst <= ENERGY_TOLERANCE)}


def check_isotropy(grid: int = 80, seconds: float = 1.0, headings=(0.0, 15.0, 30.0, 45.0)) -> dict:
    kept = {}
    for h in headings:
        _, speeds = _glide(h, grid, seconds)
        kept[str(int(h))] = float(speeds[-1] / 0.3)
    vals = np.array(list(kept.values()))
    spread = float((vals.max() - vals.min()) / vals.mean())
    return {"name": "heading_isotropy", "grid": grid, "seconds": seconds, "speed_kept_fraction": kept,
            "spread": round(spread, 4), "tolerance": ISOTROPY_TOLERANCE, "pass": bool(spread <= ISOTROPY_TOLERANCE)}


def check_self_propulsion(grid: int = 80, seconds: float = 5.0, out_dir: Path | None = None) -> dict:
    rows = {}
    for hydro in ("cfd", "simplified"):
        sim = Simulation("five_link", SimSettings(hydro=hydro, grid=grid))
        sim.reset()
        start = sim.com()[0]
        for k in range(int(round(seconds * 30))):
            rep = sim.step(traveling_wave(sim.spec, k / 30.0))
            if rep["diverged"]:
                raise RuntimeError(f"{hydro} swim diverged: {rep['reason']}")
        disp = sim.com()[0] - start
        forward = float(disp[0])  # the swimmer starts facing +x
        row = {"forward_progress_m": round(forward, 4), "lateral_m": round(float(disp[1]), 4)}
        if hydro == "cfd":
            w = sim.fluid_fields()["vorticity"]
            row["max_vorticity"] = round(float(np.abs(w).max()), 3)
            row["enstrophy"] = round(float(0.5 * np.sum(w**2) * sim.core.dx**2), 5)
            if out_dir is not None:
                from swimkit.simulate.render import render_frame
                import imageio.v3 as iio
                out_dir.mkdir(parents=True, exist_ok=True)
                iio.imwrite(out_dir / "self_propulsion_cfd.png", render_frame(sim))
        else:
            row["max_vorticity"] = 0.0  # no fluid state at all in the simplified model
            row["enstrophy"] = 0.0
        rows[hydro] = row
    ok = rows["cfd"]["forward_progress_m"] > 0.05 and rows["simplified"]["forward_progress_m"] > 0.05 and rows["cfd"]["enstrophy"] > 1e-3
    return {"name": "self_propulsion", "grid": grid, "seconds": seconds, **rows, "pass": bool(ok)}


def plot_cavity(result: dict, path: Path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    p = result["profile"]
    fig, ax = plt.subplots(1, 2, figsize=(8, 3.6))
    ax[0].plot(p["u"], p["y"], label="swimkit")
    ax[0].plot(GHIA_U, GHIA_Y, "o", mfc="none", label="Ghia et al. 1982")
    ax[0].set_xlabel("u(0.5, y)"); ax[0].set_ylabel("y"); ax[0].legend(fontsize=8)
    ax[1].plot(p["x"], p["v"])
    ax[1].plot(GHIA_X, GHIA_V, "o", mfc="none")
    ax[1].set_xlabel("x"); ax[1].set_ylabel("v(x, 0.5)")
    fig.suptitle(f"Lid-driven cavity, Re = 100, {result['resolution']}²", fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def run_validation(quick: bool = False, out_dir: str | None = "out/validation") -> dict:
    settings = SimSettings()
    grid = 40 if quick else 80
    out = Path(out_dir) if out_dir else None
    cavity = check_cavity(32 if quick else 64)
    if out is not None:
        plot_cavity(cavity, out / "cavity_re100.png")
    cavity = {k: v for k, v in cavity.items() if k != "profile"}
    checks = [
        cavity,
        check_energy(grid, 1.0 if quick else 2.0),
        check_isotropy(grid, 1.0),
        check_self_propulsion(grid, 3.0 if quick else 5.0, out),
    ]
    return {"settings": {"control_dt": settings.control_dt, "cfl": settings.cfl, "advection": settings.advection,
                         "solver_tol": settings.solver_tol, "viscosity": settings.viscosity, "quick": quick},
            "checks": checks}


if __name__ == "__main__":
    print(json.dumps(run_validation()))
