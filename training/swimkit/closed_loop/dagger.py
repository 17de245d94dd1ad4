"""Closed-loop training of a direct-distillation controller: DAgger with the motion dataset as the expert.

Takes a finished ``distil-dd`` run (its ``model.pt``, ``config.json`` and dataset) and ``ClosedLoopConfig``;
hands on a run folder laid out as ``distil-dd``'s, so ``swimkit publish-dd`` publishes it:

    config.json       the base run's, with this stage's configuration under ``closed_loop``
    checkpoint.pt     after every iteration (atomic): model, optimiser, RNG states, the visited windows
                      gathered so far and the log rows; ``--resume`` continues from the last one, also
                      with more ``--iterations`` than the run started with
    iterations.jsonl  one line per iteration: what the rollouts measured, the labels' distance, losses
    model.pt          the final model, as ``distil-dd`` writes it (``load_model``, ``publish-dd`` read it)

Iteration k: export the current model (``export_dd``) and run it in the runtime
(``swimkit.evaluate.rollout.controller_scene``, projection on, as in a game) for ``seconds`` under
game commands: straight runs at the evaluation's speeds (``STRAIGHT_FACTORS`` of the pace), ``startups``
runs from the start state toward directions between the evaluation's (``startup_runs``) and ``runs``
seeded command sequences (``scenes.command_sequence``: a new direction, and speed, every 0.5-3 s; seeds
``TRAIN_SEED + 1000 k + j``, never the evaluation's ``COMMAND_SEED``). Every step's state as the runtime
fed it to the network, and the control the runtime built from the command (``visited_controls``), is
labelled by ``labels.DatasetExpert`` and added to the windows of every earlier iteration (DAgger's
aggregation). Then ``steps`` optimiser steps (with ``mirror``, half of every batch reflected): each a batch of recorded windows (scheduled sampling at
the base run's final probability, as ``distil-dd`` ends) and a batch of visited windows (the visited
states in, the labels as targets, loss weighted by ``visited_weight``), through the same
``rollout_loss``. With ``teacher_every_s`` > 0 the teacher in the fluid labels too (item 1b,
``teacher_labels``): every that many seconds of every run, a window of the controller's last ``warmup``
states followed by the teacher's next ``window - warmup`` states from the visited state under the run's
command (``teacher_set``); those windows aggregate as the visited ones do, and every optimiser step adds a
batch of them (their own targets, weighted by ``teacher_weight``); ``teacher_slow_every_s`` starts them
more often where a run asks less than the pace. With ``tie_weight`` > 0 every optimiser step also runs the
controller free from a batch of visited windows and holds its root's velocity to what its poses give
(``tie.tie_loss``, f fitted on the dataset's training chains); with ``swing_weight`` > 0 the same free run
is held to the recorded windows' limb swing (``swing.swing_gap``). After the last iteration the final model is rolled out
once more and measured.
"""
from __future__ import annotations

import dataclasses
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Optional

import numpy as np
import torch

from swimkit import layouts as L
from swimkit.dataset import schema as DS
from swimkit.distil.direct import control_layout, export_dd
from swimkit.distil.export import CONTROL_RATE_HZ
from swimkit.distil.run_folder import run_dataset
from swimkit.distil.train_dd import (DDConfig, LEGACY_VALUES, Windows, frame_weights, load_model, loss_weights,
                                     rollout_loss, validation_errors)
from swimkit.evaluate.body import Body, scene_metrics
from swimkit.evaluate.model import LIMB_STILL_RAD
from swimkit.evaluate.rollout import Record
from swimkit.evaluate.scenes import (DIRECTION_SECONDS, STRAIGHT_FACTORS, Command, Scene, command_sequence,
                                     unit)
from swimkit.files import atomic_write_bytes
from swimkit.body_mirror import observation_mirror
from swimkit.gait.teacher import Teacher
from swimkit.simulate.swimmer_config import load_swimmer

from .labels import DatasetExpert, keep_for
from .teacher_labels import teacher_windows
from .swing import swing_gap
from .tie import fit_pose_to_root, free_run, tie_gap
from .run import CANDIDATE, LabelLog, RunState, read_base, run_exported

TRAIN_SEED = 500          # command sequences of training; the evaluation's scene uses scenes.COMMAND_SEED


@dataclass
class ClosedLoopConfig:
    base: str                     # a finished distil-dd run folder
    out: str                      # this stage's run folder
    iterations: int = 3           # rollout -> label -> fine-tune rounds
    steps: int = 1500             # optimiser steps per iteration
    runs: int = 12                # command-sequence runs per iteration (besides the straight runs)
    startups: int = 16            # runs from the runtime's start state toward directions between the evaluation's
                                  # (``startup_runs``); 0: none, as the first runs were trained
    seconds: float = 40.0         # length of every run
    half_life_s: float = 0.3      # the label's offset from the data halves in this time (labels.keep_for; 0: snap)
    root_half_life_s: float = 0.3  # the same for the root's and the centre of mass's velocities (0, the data's
                                   # velocity for the matched pose and command, made every measurement worse)
    neighbours: int = 4           # recorded frames averaged per label (labels.py)
    root_match_weight: float = 1.0  # weight of the root's and the centre of mass's velocities in the nearest-frame
                                    # search (0: matched by pose and command alone, so a drifting speed is not
                                    # matched by frames that drift alike)
    control_weight: float = 3.0   # weight of the control in the nearest-frame search (2 let the slow request drift
                                  # fast; 3 missed the fewest body targets: docs/results/2026-12-21-closed-loop-dd.md)
    replay_s: float = 0.0         # the expert searches this often and plays its matches on between, as the
                                  # search baseline does (labels.py; 0: a search every step)
    visited_weight: float = 1.0   # loss weight of the visited windows against the recorded ones
    teacher_every_s: float = 0.0  # a window of the teacher in the fluid starts from the visited state this often
                                  # in every run (labels from the teacher, teacher_labels.py; 0: none)
    teacher_weight: float = 1.0   # loss weight of the teacher's windows against the recorded ones
    teacher_slow_every_s: float = 0.0  # where a run asks less than the pace, the teacher's windows start this
                                       # often instead (0: teacher_every_s everywhere): the slow requests are
                                       # where the dataset's expert labels a glide with more glide
    lr: float = 1e-4              # AdamW, constant (the base run ended its cosine at 5e-5; 3e-4 undid it)
    mirror: bool = True           # half of every batch's windows reflected left-right (``WindowMirror``)
    tie_weight: float = 0.0       # weight of the pose-root tie on free-running visited windows (tie.py; 0: none)
    swing_weight: float = 0.0     # weight of the limbs' swing on free-running visited windows against the recorded
                                  # windows' (swing.py; 0: none; a body without limbs has nothing to hold)
    seed: int = 0

    def check(self) -> None:
        if self.startups < 0:
            raise ValueError(f"--startups: must be at least 0, got {self.startups}")
        for name in ("iterations", "steps", "runs", "neighbours"):
            if getattr(self, name) < 1:
                raise ValueError(f"--{name}: must be at least 1, got {getattr(self, name)}")
        if not self.seconds >= 5:
            raise ValueError(f"--seconds: must be at least 5 (a command lasts up to 3 s), got {self.seconds}")
        keep_for(self.half_life_s, 1.0 / CONTROL_RATE_HZ)
        keep_for(self.root_half_life_s, 1.0 / CONTROL_RATE_HZ)
        if not self.replay_s >= 0:
            raise ValueError(f"--replay-s: must be >= 0, got {self.replay_s}")
        if not self.root_match_weight >= 0:
            raise ValueError(f"--root-match-weight: must be >= 0, got {self.root_match_weight}")
        if not self.teacher_every_s >= 0:
            raise ValueError(f"--teacher-every-s: must be >= 0, got {self.teacher_every_s}")
        if not self.teacher_slow_every_s >= 0:
            raise ValueError(f"--teacher-slow-every-s: must be >= 0, got {self.teacher_slow_every_s}")
        if self.teacher_slow_every_s > 0 and not self.teacher_every_s > 0:
            raise ValueError("--teacher-slow-every-s: needs --teacher-every-s > 0 (the teacher's windows)")
        if not self.tie_weight >= 0:
            raise ValueError(f"--tie-weight: must be >= 0, got {self.tie_weight}")
        if not self.swing_weight >= 0:
            raise ValueError(f"--swing-weight: must be >= 0, got {self.swing_weight}")
        for name in ("control_weight", "visited_weight", "teacher_weight", "lr"):
            if not getattr(self, name) > 0:
                raise ValueError(f"--{name.replace('_', '-')}: must be > 0, got {getattr(self, name)}")


ROOT_ENTRIES = (L.ROOT_LINEAR_VELOCITY, L.ROOT_ANGULAR_VELOCITY, L.COM_VELOCITY)


def match_weights(cfg: ClosedLoopConfig, layout: L.Layout) -> np.ndarray:
    """Per state entry, its weight in the expert's nearest-frame search (``labels.DatasetExpert``)."""
    w = np.ones(layout.total)
    for name in ROOT_ENTRIES:
        w[layout[name].slice] = cfg.root_match_weight
    return w


def teacher_steps(cfg: ClosedLoopConfig) -> tuple[int, int]:
    """The control steps between the teacher's window starts: everywhere, and where a run asks less than
    the pace (0: no denser starts there)."""
    every = max(1, int(round(cfg.teacher_every_s * CONTROL_RATE_HZ)))
    slow = max(1, int(round(cfg.teacher_slow_every_s * CONTROL_RATE_HZ))) if cfg.teacher_slow_every_s > 0 else 0
    return every, slow


def replay_steps(cfg: ClosedLoopConfig) -> int:
    """The steps between the expert's searches (``labels.DatasetExpert.label``'s ``replay``)."""
    return max(1, int(round(cfg.replay_s * CONTROL_RATE_HZ)))


def label_keep(cfg: ClosedLoopConfig, layout: L.Layout) -> np.ndarray:
    """Per state entry, the share of the offset from the data a label keeps (``labels.DatasetExpert``)."""
    dt = 1.0 / CONTROL_RATE_HZ
    keep = np.full(layout.total, keep_for(cfg.half_life_s, dt))
    for name in ROOT_ENTRIES:
        keep[layout[name].slice] = keep_for(cfg.root_half_life_s, dt)
    return keep


def startup_runs(count: int, seconds: float, pace: float, takes_speed: bool, seed: int) -> list[tuple[Command, ...]]:
    """``count`` runs that start toward directions half a step between the evaluation's ``DIRECTIONS``
    (run j: the angle 2π (j + ½) / count), at its speed factors in turn (``STRAIGHT_FACTORS``), as the
    Fig 4.1 rows start from rest; after ``DIRECTION_SECONDS`` each goes on under a seeded command sequence."""
    factors = straight_factors(takes_speed)
    runs = []
    for j in range(count):
        first = Command(0.0, "direction", (*unit(2 * math.pi * (j + 0.5) / count), factors[j % len(factors)] * pace))
        later = command_sequence(pace, takes_speed, seconds - DIRECTION_SECONDS, seed=seed + j)
        runs.append((first,) + tuple(dataclasses.replace(c, time_s=c.time_s + DIRECTION_SECONDS) for c in later))
    return runs


def straight_factors(takes_speed: bool) -> tuple[float, ...]:
    """The factors of the pace the straight runs ask, in ``training_scene``'s order (the pace alone for a
    controller without a speed input)."""
    return STRAIGHT_FACTORS if takes_speed else (1.0,)


def training_scene(iteration: int, cfg: ClosedLoopConfig, pace: float,
                   takes_speed: bool) -> tuple[Scene, Dict[str, range]]:
    """The runs of ``iteration`` and which of them are which: straight, start-ups, command sequences."""
    factors = straight_factors(takes_speed)
    seed = TRAIN_SEED + 1000 * iteration
    groups = {"straight": [(Command(0.0, "direction", (1.0, 0.0, f * pace)),) for f in factors],
              "startups": startup_runs(cfg.startups, cfg.seconds, pace, takes_speed, seed + 500),
              "commands": [command_sequence(pace, takes_speed, cfg.seconds, seed=seed + j) for j in range(cfg.runs)]}
    runs, members, first = [], {}, 0
    for name, group in groups.items():
        runs += group
        members[name] = range(first, first + len(group))
        first += len(group)
    return Scene("closed_loop", cfg.seconds, runs=tuple(runs)), members


def visited_controls(scene: Scene, rec: Record, speed_range: Optional[tuple[float, float]]) -> np.ndarray:
    """(T+1, M, control) the control the runtime built at every step of every run from its direction
    commands (runtime_cpp's ``control_build``: the desired velocity into the root frame, normalised; the
    speed clamped into the controller's range)."""
    lay = control_layout(speed_range is not None)
    dt, T = rec.dt, rec.steps
    out = np.zeros((T + 1, rec.members, lay.total), np.float32)
    for m, commands in enumerate(scene.run_commands()):
        desired = np.zeros((T + 1, 2))
        for c in sorted(commands, key=lambda c: c.time_s):
            if c.kind != "direction":
                raise ValueError(f"closed-loop runs take direction commands, not {c.kind!r}")
            d = np.asarray(c.args[:2], float)
            desired[int(round(c.time_s / dt)):] = d / max(float(np.linalg.norm(d)), 1e-12) * c.args[2]
        h = rec.root[:, m, 2]
        cos, sin = np.cos(h), np.sin(h)
        local = np.stack([cos * desired[:, 0] + sin * desired[:, 1], -sin * desired[:, 0] + cos * desired[:, 1]], 1)
        norm = np.linalg.norm(local, axis=1)
        unit = np.where(norm[:, None] > 1e-6, local / np.maximum(norm, 1e-12)[:, None], [1.0, 0.0])
        parts = {L.TARGET_DIRECTION: unit}
        if speed_range is not None:
            parts[L.DESIRED_SPEED] = np.clip(norm, *speed_range)[:, None]
        out[:, m] = lay.pack(parts)
    return out


class WindowMirror:
    """The left-right reflection of windows of the controller's state and control (``body_mirror``: the
    body is drawn symmetric and the fluid is isotropic, so the reflected window is as valid a sample as
    the recorded one), applied to a random half of a batch: a controller that learns both cannot keep a
    bend to one side."""

    def __init__(self, spec: Any, state: L.Layout, control: L.Layout):
        self.parts = []
        for lay in (state, control):
            index, scale, shift = observation_mirror(spec, lay)
            if np.any(shift != 0):
                raise ValueError(f"{spec.name}: the controller's vectors reflect without a shift")
            self.parts.append((torch.as_tensor(index), torch.as_tensor(scale, dtype=torch.float32)))

    def apply(self, rng: np.random.Generator, states: torch.Tensor, controls: torch.Tensor,
              labels: Optional[torch.Tensor] = None) -> tuple:
        """The batch with a random half of its windows reflected (states and labels alike)."""
        flip = torch.as_tensor(rng.random(len(states)) < 0.5)
        (si, ss), (ci, cs) = self.parts
        out = [torch.where(flip[:, None, None], x[..., i] * sc, x) for x, i, sc in
               ((states, si, ss), (controls, ci, cs), *(((labels, si, ss),) if labels is not None else ()))]
        return tuple(out)


class Visited:
    """The visited windows of every iteration so far: per run, states, controls and labels (T+1 rows);
    and the teacher's windows (``add_teacher``: whole windows of W+1 rows, their own targets)."""

    def __init__(self, window: int):
        self.window = window
        self.states: List[np.ndarray] = []
        self.controls: List[np.ndarray] = []
        self.labels: List[np.ndarray] = []
        self.teacher_states: List[np.ndarray] = []
        self.teacher_controls: List[np.ndarray] = []
        self.teacher_labels: List[np.ndarray] = []

    def add_teacher(self, states: np.ndarray, controls: np.ndarray, labels: Optional[np.ndarray] = None) -> None:
        """Windows (N, W+1, S) and their controls (N, W+1, C) that start on the controller's own states;
        ``labels`` (N, W+1, ...) as ``add``'s, or None: the windows are their own targets."""
        if states.shape[1] != self.window + 1:
            raise ValueError(f"teacher windows of {self.window + 1} frames, got {states.shape[1]}")
        self.teacher_states.append(states.astype(np.float32))
        self.teacher_controls.append(controls.astype(np.float32))
        self.teacher_labels.append((states if labels is None else labels).astype(np.float32))

    @property
    def teacher_count(self) -> int:
        return sum(len(s) for s in self.teacher_states)

    def add(self, states: np.ndarray, controls: np.ndarray, labels: np.ndarray) -> None:
        if len(states) > self.window + 1:
            self.states.append(states.astype(np.float32))
            self.controls.append(controls.astype(np.float32))
            self.labels.append(labels.astype(np.float32))

    def tensors(self) -> None:
        """Stack the runs for sampling (call after adding)."""
        self._s = torch.as_tensor(np.concatenate(self.states))
        self._u = torch.as_tensor(np.concatenate(self.controls))
        self._y = torch.as_tensor(np.concatenate(self.labels))
        offsets = np.cumsum([0] + [len(s) for s in self.states])
        self._starts = np.concatenate([np.arange(o, o + len(s) - self.window) for o, s in zip(offsets, self.states)])
        if self.teacher_states:
            self._ts = torch.as_tensor(np.concatenate(self.teacher_states))
            self._tu = torch.as_tensor(np.concatenate(self.teacher_controls))
            self._ty = torch.as_tensor(np.concatenate(self.teacher_labels))

    def batch(self, rng: np.random.Generator, size: int):
        idx = torch.as_tensor(rng.choice(self._starts, size)[:, None] + np.arange(self.window + 1)[None])
        return self._s[idx], self._u[idx], self._y[idx]

    def teacher_batch(self, rng: np.random.Generator, size: int):
        idx = torch.as_tensor(rng.integers(0, len(self._ts), size))
        return self._ts[idx], self._tu[idx], self._ty[idx]

    def to_dict(self) -> Dict[str, list]:
        return {"states": self.states, "controls": self.controls, "labels": self.labels,
                "teacher_states": self.teacher_states, "teacher_controls": self.teacher_controls,
                "teacher_labels": self.teacher_labels}

    @staticmethod
    def from_dict(d: Dict[str, list], window: int) -> "Visited":
        v = Visited(window)
        v.states, v.controls, v.labels = list(d["states"]), list(d["controls"]), list(d["labels"])
        v.teacher_states = list(d.get("teacher_states", []))
        v.teacher_controls = list(d.get("teacher_controls", []))
        v.teacher_labels = list(d.get("teacher_labels", v.teacher_states))
        return v


def teacher_starts(steps: int, warmup: int, every: int, slow: Optional[np.ndarray] = None,
                   slow_every: int = 0) -> np.ndarray:
    """The steps of one run (``steps`` + 1 states) a teacher window starts from: every ``every`` steps
    from ``warmup`` on (the window's first ``warmup`` states are the controller's own before it); with
    ``slow`` (``steps`` + 1 bools: the run asks less than the pace there) and ``slow_every`` > 0, also
    every ``slow_every`` steps where ``slow`` holds."""
    t = np.arange(warmup, steps + 1)
    on = (t - warmup) % every == 0
    if slow is not None and slow_every > 0:
        on |= ((t - warmup) % slow_every == 0) & np.asarray(slow, bool)[t]
    return t[on]


def slow_steps(scene: Scene, rec: Record, pace: float) -> np.ndarray:
    """(T+1, M) where a run's command asks less than ``pace`` (the speed asked, before any clamping into
    a controller's speed range; a run at the pace throughout never is)."""
    lay = control_layout(True)
    return lay.get(visited_controls(scene, rec, (0.0, math.inf)), L.DESIRED_SPEED)[..., 0] < pace - 1e-9


def teacher_set(teacher: Teacher, rec: Record, controls: np.ndarray, dd: DDConfig, every: int, grid: int,
                hydro: str, slow: Optional[np.ndarray] = None, slow_every: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """The teacher's windows (N, W+1, S) and controls of one iteration's rollouts: from every
    ``teacher_starts`` step of every run (``slow``, (T+1, M), and ``slow_every`` as it takes them), the
    controller's last ``dd.warmup`` states and controls, then the teacher's next ``dd.window - dd.warmup``
    states in the fluid under the run's control at the start (``teacher_labels.teacher_windows``)."""
    runs = [(m, t) for m in range(rec.members)
            for t in teacher_starts(rec.steps, dd.warmup, every, None if slow is None else slow[:, m], slow_every)]
    s0 = np.stack([rec.states[t, m] for m, t in runs])
    u0 = np.stack([controls[t, m] for m, t in runs])
    ts, tu, _ = teacher_windows(teacher, s0, u0, dd.window - dd.warmup, grid=grid, hydro=hydro)
    lead_s = np.stack([rec.states[t - dd.warmup:t, m] for m, t in runs])
    lead_u = np.stack([controls[t - dd.warmup:t, m] for m, t in runs])
    return np.concatenate([lead_s, ts], axis=1), np.concatenate([lead_u, tu], axis=1)


def rollout(model: torch.nn.Module, spec: Any, ds: DS.Dataset, scene: Scene, folder: Path, pace: float) -> Record:
    """``model`` exported into ``folder`` and run through ``scene`` in the runtime."""
    path = str(folder / CANDIDATE)
    export_dd(model, spec, ds.frames[DS.STATE], path, nominal_speed=pace, control_rate_hz=CONTROL_RATE_HZ,
              speed_range=ds.speed_range)
    return run_exported(path, scene)


def measure(rec: Record, body: Body, groups: Dict[str, range], distances: np.ndarray,
            root_gap: np.ndarray, factors: tuple[float, ...] = ()) -> Dict[str, Any]:
    """What one iteration's rollouts show: sideslip and projection of each group of runs
    (``training_scene``), each straight run's held bend keyed by its factor of the pace (``factors``:
    ``straight_factors``, as the body card's straight scenes read it), how far the visited states were
    from the data, and how far the root's velocity was from the
    one the data has with the nearest pose and command (``root_gap``, m/s: how loosely the root's motion
    is tied to what the body does)."""
    row: Dict[str, Any] = {}
    for name, members in groups.items():
        if not members:
            continue
        m = scene_metrics(rec, body, list(members))
        row.update({f"{name}_{k}": m[k] for k in ("sideslip_deg_p50", "sideslip_deg_p90", "projection_share")})
    if factors:
        if len(factors) != len(groups["straight"]):
            raise ValueError(f"{len(factors)} factors for {len(groups['straight'])} straight runs")
        row["straight_bend_rad_median"] = {str(f): scene_metrics(rec, body, [j])["bend_rad_median"]
                                           for f, j in zip(factors, groups["straight"])}
    row.update({"label_distance_p50": round(float(np.median(distances)), 3),
                "label_distance_p90": round(float(np.percentile(distances, 90)), 3),
                "root_gap_m_s_p50": round(float(np.median(root_gap)), 4),
                "root_gap_m_s_p90": round(float(np.percentile(root_gap, 90)), 4)})
    return row


def train(cfg: ClosedLoopConfig, resume: bool = False, progress: bool = True,
          command: Optional[List[str]] = None) -> Dict[str, Any]:
    """Run (or with ``resume`` continue) the closed-loop stage ``cfg.out`` from ``cfg.base``."""
    meta = read_base(cfg, "distil-dd")
    base, out = Path(cfg.base), Path(cfg.out)
    dd = DDConfig(**{**LEGACY_VALUES, **meta["config"]})
    ds = run_dataset(meta)
    spec = load_swimmer(meta["swimmer"])
    body = Body.from_spec(spec)
    trained = torch.load(base / "model.pt", map_location="cpu", weights_only=False)
    model = load_model(base).train()
    win = Windows(ds, dd.window, dd.validation_frames, dd.seed)
    expert = DatasetExpert(ds, cfg.control_weight, cfg.neighbours,
                           state_weights=match_weights(cfg, L.body_state_layout(spec)))
    keep = label_keep(cfg, L.body_state_layout(spec))
    pace = max(float(ds.manifest["summary"]["speed_toward_target_m_s"]["mean"] or 0.0), 0.05)
    opt = torch.optim.AdamW(model.parameters(), lr=cfg.lr, weight_decay=dd.weight_decay)
    rng = np.random.default_rng(cfg.seed)
    gen = torch.Generator().manual_seed(cfg.seed)
    weights = loss_weights(model, dd.root_weight)
    mirror = WindowMirror(spec, model.state_layout, model.control_layout) if cfg.mirror else None
    config = dataclasses.asdict(cfg)
    run = RunState.open(out, config, resume, model, opt, rng, gen, Visited(dd.window),
                        lambda d: Visited.from_dict(d, dd.window),
                        lambda c: {"root_half_life_s": c["half_life_s"], "mirror": False, "startups": 0,  # older runs
                                   "root_match_weight": 1.0, "replay_s": 0.0, "teacher_every_s": 0.0,
                                   "teacher_weight": 1.0, "teacher_slow_every_s": 0.0, "tie_weight": 0.0, "swing_weight": 0.0, **c})
    visited, rows, first = run.visited, run.rows, run.first
    run_meta = {**meta, "command": command or [], "base_command": meta.get("command", []), "closed_loop": config}
    atomic_write_bytes(out / "config.json", json.dumps(run_meta, indent=1).encode())
    n_vis = dd.batch
    teacher = Teacher.load(ds.manifest["settings"]["policy"]) if cfg.teacher_every_s > 0 else None
    every, slow_every = teacher_steps(cfg)
    tie = (fit_pose_to_root(ds, L.body_state_layout(spec), win.train_chains, seed=cfg.seed)
           if cfg.tie_weight > 0 else None)
    with run.bar(cfg, f"closed loop {meta['swimmer']}", progress) as bar:
        for k in range(first, cfg.iterations + 1):
            scene, groups = training_scene(k, cfg, pace, ds.speed_range is not None)
            model.eval()
            rec = rollout(model, spec, ds, scene, out, pace)
            controls = visited_controls(scene, rec, ds.speed_range)
            log = LabelLog(L.body_state_layout(spec), expert.states)
            for m in range(rec.members):
                labels, dist, i = expert.label(rec.states[:-1, m], controls[:-1, m], keep, replay_steps(cfg))
                visited.add(rec.states[:, m], controls[:, m], np.concatenate([rec.states[:1, m], labels]))
                log.add(rec.states[:-1, m], dist, i)
            row: Dict[str, Any] = {"iteration": k, **measure(rec, body, groups, *log.arrays(),
                                                             straight_factors(ds.speed_range is not None))}
            if teacher is not None and k < cfg.iterations:
                t0 = time.perf_counter()
                visited.add_teacher(*teacher_set(teacher, rec, controls, dd, every, int(ds.manifest["settings"]["grid"]),
                                                 str(ds.manifest["settings"]["hydro"]),
                                                 slow_steps(scene, rec, pace), slow_every))
                row.update({"teacher_windows": visited.teacher_count, "teacher_s": round(time.perf_counter() - t0, 1)})
            if run.final(k, cfg.iterations, row):
                break
            model.train()
            rec_loss = vis_loss = teach_loss = tie_sum = swing_sum = 0.0
            for _ in range(cfg.steps):
                s, u = win.batch(rng, dd.batch)
                vs, vu, vy = visited.batch(rng, n_vis)
                if mirror is not None:
                    s, u = mirror.apply(rng, s, u)
                    vs, vu, vy = mirror.apply(rng, vs, vu, vy)
                if teacher is not None:
                    ts, tu, _ = visited.teacher_batch(rng, n_vis)
                    if mirror is not None:
                        ts, tu = mirror.apply(rng, ts, tu)
                opt.zero_grad()
                rec_loss += rollout_loss(model, s, u, dd.warmup, dd.rollout_prob, gen, dd.tbptt, backward=True,
                                         weights=weights, frames=frame_weights(model, u, dd.speed_weight))
                vis_loss += rollout_loss(model, vs, vu, dd.warmup, 0.0, gen, dd.tbptt, backward=True, weights=weights,
                                         frames=torch.full(vs.shape[:2], cfg.visited_weight), targets=vy)
                if teacher is not None:
                    teach_loss += rollout_loss(model, ts, tu, dd.warmup, 0.0, gen, dd.tbptt, backward=True,
                                               weights=weights, frames=torch.full(ts.shape[:2], cfg.teacher_weight))
                if tie is not None or cfg.swing_weight > 0:   # one free run from the visited windows serves both
                    free = free_run(model, vs, vu, dd.warmup)
                    extra = free.sum() * 0.0
                    if tie is not None:
                        gap = tie_gap(tie, model.state_layout, free, dd.warmup + max(tie.lags, default=0))
                        tie_sum += float(gap.detach())
                        extra = extra + cfg.tie_weight * gap
                    if cfg.swing_weight > 0:
                        gap = swing_gap(model.state_layout, free, s[:, 1:], body.limb_joints, dd.warmup, LIMB_STILL_RAD)
                        swing_sum += float(gap.detach())
                        extra = extra + cfg.swing_weight * gap
                    extra.backward()
                torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
                opt.step()
                bar.update(1)
            if teacher is not None:
                row["teacher_loss"] = round(teach_loss / cfg.steps, 5)
            if tie is not None:
                row["tie_gap"] = round(tie_sum / cfg.steps, 5)
            if cfg.swing_weight > 0:
                row["swing_gap"] = round(swing_sum / cfg.steps, 5)
            run.end_iteration(k, row, (rec_loss, vis_loss), cfg.steps, validation_errors(model, win), bar, model, opt,
                              rng, gen)
    model.eval()
    final = {"joints": trained["joints"], "model_config": trained["model_config"], "stats": trained["stats"],
             "state_dict": model.state_dict(), "swimmer": meta["swimmer"], "closed_loop": config,
             "wall_s": float(trained["wall_s"]) + run.wall_s, **validation_errors(model, win)}
    run.finish(final)
    return {"run": str(out), "iterations": cfg.iterations, "swimmer": meta["swimmer"], "rows": rows,
            "val_rollout_rms": final["val_rollout_rms"]}
