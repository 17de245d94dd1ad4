"""The run folder and the iteration loop's bookkeeping both closed-loop commands share (``dagger`` for DD,
``mm_dagger`` for motion matching).

Takes a run folder, the stage's configuration (a dict, compared on ``--resume``) and the objects an
iteration changes (model, optimiser, both RNGs, the visited windows); hands on

    RunState.open     the folder made (temporaries of killed writes removed), a checkpoint restored on
                      ``--resume`` (refused without it, or with other settings than the run's, or with
                      fewer ``--iterations`` than it has done)
    RunState.save     the atomic checkpoint and ``iterations.jsonl`` after an iteration
    RunState.finish   ``iterations.jsonl`` and the final ``model.pt``; the candidate export removed
    run_exported      an exported controller file run through a scene in the runtime (``controller_scene``)
    read_base         the checked configuration's base run (its config.json), refused when it is not one
    RunState.bar      the tqdm progress bar over every iteration's optimiser steps, ``show`` its postfix
    LabelLog          per iteration, how far the visited states were from their matches: the match
                      distance and the root's velocity gap to the nearest recorded frame (``dagger.measure``)
"""
from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Dict, List

import numpy as np
import torch
from tqdm import tqdm

from swimkit import layouts as L
from swimkit.evaluate.rollout import Record, controller_scene
from swimkit.evaluate.scenes import Scene
from swimkit.files import atomic_torch_save, atomic_write_bytes, remove_stale_temporaries
from swimkit.runtime import Controller

WRITTEN = ("checkpoint.pt", "model.pt", "config.json", "iterations.jsonl")
CANDIDATE = "candidate.onnx"     # each iteration's export, beside its domain sidecar; removed at the end


def run_exported(path: str | Path, scene: Scene, projection: bool = True) -> Record:
    """The controller file at ``path`` run through ``scene`` in the runtime."""
    ctrl = Controller.load(str(path))
    try:
        return controller_scene(ctrl, scene, projection)
    finally:
        ctrl.close()


def read_base(cfg: Any, kind: str) -> Dict[str, Any]:
    """``cfg`` checked (its ``check``) and the config.json of its ``base``, a finished ``kind`` run."""
    cfg.check()
    torch.set_num_threads(1)
    base = Path(cfg.base)
    if not (base / "model.pt").is_file() or not (base / "config.json").is_file():
        raise FileNotFoundError(f"{base}: not a finished {kind} run (model.pt and config.json)")
    return json.loads((base / "config.json").read_text())


class LabelLog:
    """One iteration's label distances and root velocity gaps (m/s), run by run."""

    def __init__(self, layout: L.Layout, recorded: np.ndarray):
        self.layout, self.recorded = layout, recorded      # the state layout, the dataset's states
        self.distances: List[np.ndarray] = []
        self.gaps: List[np.ndarray] = []

    def add(self, states: np.ndarray, distances: np.ndarray, matched: np.ndarray) -> None:
        """Visited ``states`` (N, S), their match ``distances`` (N,) and matched frames (N, k)."""
        self.distances.append(distances)
        self.gaps.append(np.linalg.norm(self.layout.get(states, L.ROOT_LINEAR_VELOCITY)
                                        - self.layout.get(self.recorded[matched[:, 0]], L.ROOT_LINEAR_VELOCITY), axis=1))

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        return np.concatenate(self.distances), np.concatenate(self.gaps)


@dataclass
class RunState:
    """One closed-loop run folder and what its checkpoint holds besides the model and optimiser."""
    out: Path
    config: Dict[str, Any]
    visited: Any
    rows: List[Dict[str, Any]] = field(default_factory=list)
    first: int = 0                 # the iteration to start with
    t0: float = 0.0                # perf_counter at the start, less the wall time of earlier sessions

    @staticmethod
    def open(out: Path, config: Dict[str, Any], resume: bool, model: torch.nn.Module, opt: torch.optim.Optimizer,
             rng: np.random.Generator, gen: torch.Generator, visited: Any, from_dict: Callable[[Dict], Any],
             legacy: Callable[[Dict[str, Any]], Dict[str, Any]] = dict) -> "RunState":
        """The run in ``out``: new, or with ``resume`` restored into ``model``, ``opt``, ``rng``, ``gen``
        (``from_dict`` rebuilds the visited windows; ``legacy`` completes an older run's configuration)."""
        out.mkdir(parents=True, exist_ok=True)
        remove_stale_temporaries(out, WRITTEN.__contains__)
        ckpt = out / "checkpoint.pt"
        state = RunState(out, config, visited)
        wall = 0.0
        if ckpt.exists():
            if not resume:
                raise ValueError(f"{ckpt}: a run is already there; pass --resume to continue it or another --out")
            ck = torch.load(ckpt, map_location="cpu", weights_only=False)
            # a run may move, and may be given more iterations than it was started with
            stored = legacy(ck["config"])
            diff = [k for k in config if k not in ("out", "iterations") and stored.get(k) != config[k]]
            if config["iterations"] < ck["iteration"]:
                diff.append(f"iterations (it has done {ck['iteration']})")
            if diff:
                raise ValueError(f"{ckpt}: --resume with other settings ({', '.join(diff)} differ)")
            model.load_state_dict(ck["model"])
            opt.load_state_dict(ck["optimizer"])
            rng.bit_generator.state = ck["numpy_rng"]
            gen.set_state(ck["torch_gen"])
            state.visited = from_dict(ck["visited"])
            state.rows, state.first, wall = [r for r in ck["rows"] if not r.get("final")], ck["iteration"], ck["wall_s"]
        state.t0 = time.perf_counter() - wall
        return state

    def bar(self, cfg: Any, desc: str, progress: bool) -> tqdm:
        """Progress over every iteration's ``cfg.steps`` (on stderr; none without ``progress``)."""
        return tqdm(total=cfg.iterations * cfg.steps, initial=self.first * cfg.steps, unit="step", file=sys.stderr,
                    desc=desc, disable=not progress)

    @staticmethod
    def show(bar: tqdm, row: Dict[str, Any]) -> None:
        bar.set_postfix_str(f"sideslip straight {row['straight_sideslip_deg_p50']} commands "
                            f"{row['commands_sideslip_deg_p50']}")

    def final(self, iteration: int, iterations: int, row: Dict[str, Any]) -> bool:
        """True (and ``row`` logged) when ``iteration`` is the final model's rollout: measured, not trained
        on; else the visited windows are stacked for the iteration's training."""
        if iteration < iterations:
            self.visited.tensors()
            return False
        self.rows.append({**row, "final": True, "wall_s": round(self.wall_s, 1)})
        return True

    def end_iteration(self, iteration: int, row: Dict[str, Any], losses: tuple[float, float], steps: int,
                      validation: Dict[str, float], bar: tqdm, model: torch.nn.Module, opt: torch.optim.Optimizer,
                      rng: np.random.Generator, gen: torch.Generator) -> None:
        """``row`` logged with the iteration's mean recorded and visited losses (summed over ``steps``) and
        the held-out errors, then the checkpoint."""
        self.rows.append({**row, "recorded_loss": round(losses[0] / steps, 5), "visited_loss": round(losses[1] / steps, 5),
                          "visited_frames": int(len(self.visited._s)), **validation, "wall_s": round(self.wall_s, 1)})
        self.show(bar, row)
        self.save(iteration, model, opt, rng, gen)

    @property
    def wall_s(self) -> float:
        return time.perf_counter() - self.t0

    def write_rows(self) -> None:
        atomic_write_bytes(self.out / "iterations.jsonl", "".join(json.dumps(r) + "\n" for r in self.rows).encode())

    def save(self, iteration: int, model: torch.nn.Module, opt: torch.optim.Optimizer, rng: np.random.Generator,
             gen: torch.Generator) -> None:
        """The checkpoint after ``iteration`` (atomic), and the log rows."""
        atomic_torch_save({"config": self.config, "iteration": iteration + 1, "model": model.state_dict(),
                           "optimizer": opt.state_dict(), "numpy_rng": rng.bit_generator.state,
                           "torch_gen": gen.get_state(), "visited": self.visited.to_dict(), "rows": self.rows,
                           "wall_s": self.wall_s}, self.out / "checkpoint.pt")
        self.write_rows()

    def finish(self, final: Dict[str, Any]) -> None:
        """The log rows and the final ``model.pt``; the last candidate export removed."""
        self.write_rows()
        atomic_torch_save(final, self.out / "model.pt")
        candidate = self.out / CANDIDATE
        for path in (candidate, candidate.with_suffix(".domain")):
            path.unlink(missing_ok=True)
