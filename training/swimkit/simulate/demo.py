"""The main job on shipped defaults: a swimmer with the built-in gait, drawn over its wake."""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from swimkit.simulate.gaits import traveling_wave
from swimkit.simulate.render import FrameRecorder
from swimkit.simulate.simulation import Simulation


def run_demo(swimmer: str = "five_link", out: str = "out/demo", seconds: float = 6.0, hydro: str = "cfd", grid: int = 80) -> dict:
    sim = Simulation(swimmer, hydro=hydro, grid=grid)
    sim.reset()
    steps = int(round(seconds / sim.settings.control_dt))
    rec = FrameRecorder(title=f"{sim.spec.name} · {hydro} {grid}×{grid}")
    trail, t0, sim_time = [], time.perf_counter(), 0.0
    start = sim.com()[0]
    for k in tqdm(range(steps), desc=f"simulating {swimmer}", unit="step"):
        ts = time.perf_counter()
        report = sim.step(traveling_wave(sim.spec, k * sim.settings.control_dt))
        sim_time += time.perf_counter() - ts
        if report["diverged"]:
            raise RuntimeError(f"simulation diverged at step {k}: {report['reason']}")
        trail.append(sim.com()[0])
        if k % 2 == 0:
            rec.capture(sim, trail=trail, caption=f"t = {k * sim.settings.control_dt:4.1f} s")
    out_dir = Path(out)
    png, video = out_dir / f"{swimmer}.png", out_dir / f"{swimmer}.mp4"
    rec.save_png(png)
    rec.save_video(video, fps=15)
    rec.save_video(out_dir / f"{swimmer}.gif", fps=15)
    rec.close()
    distance = float(np.linalg.norm(sim.com()[0] - start))
    return {"swimmer": swimmer, "hydro": hydro, "grid": grid, "steps": steps, "distance_m": round(distance, 4),
            "sim_steps_per_s": round(steps / sim_time, 1), "wall_s": round(time.perf_counter() - t0, 2),
            "png": str(png), "video": str(video)}
