"""Closed-loop training of a motion-matching controller: DAgger with the motion dataset as the expert.

Takes a finished ``distil-mm`` run (its ``model.pt``, ``config.json``, dataset and ``train-phase`` run) and
``MMClosedLoopConfig``; hands on a run folder laid out as ``distil-mm``'s, so ``swimkit publish-mm``
publishes it:

    config.json       the base run's, with this stage's configuration under ``closed_loop``
    checkpoint.pt     after every iteration (atomic): model, optimiser, RNG states, the visited windows
                      gathered so far and the log rows; ``--resume`` continues from the last one, also
                      with more ``--iterations`` than the run started with
    iterations.jsonl  one line per iteration: what the rollouts measured, the labels' distance, losses
    model.pt          the final model, as ``distil-mm`` writes it (``train_mm.load_mm`` reads it)

Iteration k is closed-loop-dd's (``dagger``): the current model is exported (``mm.export_mm``) and run in
the runtime (``evaluate.rollout.controller_scene``, projection on) through ``dagger.training_scene``'s
runs (straight, start-ups, seeded command sequences; MM is asked its pace through the desired trajectory,
so it gets every speed factor). The runtime does not hand out what it fed the network besides the state,
so both are rebuilt: ``visited_mm_controls`` is runtime_cpp's ``control_build`` (the desired trajectory
the straight line of the desired velocity, the past trajectory the recorded root history), and
``replay_phase`` runs the torch twin on the runtime's states and those controls, which gives the phase
(``recurrent_in``) of every step. Every visited step is labelled by ``labels.DatasetExpert`` (state and
the command as closed-loop-dd matches them, among frames with a full trajectory and phase window):

    next state             the expert's label (``dagger.label_keep``: the offset halves in the half-lives)
    next phase, frequency  mean over the matches i of  p[i + 1] + keep (p_visited - p[i])  (``half_life_s``):
                           the runtime's phase is drawn toward the one the data has with this pose
    future trajectory      mean of the matches' true future trajectories (also the transform's target)

and joins the windows of every earlier iteration. Then ``steps`` optimiser steps, each a batch of
recorded windows through ``train_mm.window_loss`` (scheduled sampling at the base run's final
probability, as ``distil-mm`` ends) plus a batch of visited windows (the visited states and phases in,
the labels as targets, weighted by ``visited_weight``). The recorded windows are reflected left-right as
the base run's were (its ``mirror_share``, ``train_mm.WindowMirror``). ``mirror`` also reflects
each iteration's rollout (``mirror_rollout``: the run a reflected controller would have swum) and labels
it as a second rollout: its phase is the network's own on the reflected states and controls
(``replay_phase``), its labels and teacher windows as the real run's. With ``teacher_every_s`` > 0 every
optimiser step also takes a batch of the teacher's windows (``teacher_mm_windows``: a second of the
controller's run, then the teacher in the fluid from its state; weighted by ``teacher_weight``; started more
often where a run asks less than the pace with ``teacher_slow_every_s``). With ``tie_weight`` > 0 the
network also runs free through every visited batch and its root is held to what its poses give
(``tie.mm_tie_gap``, f fitted on the base run's training chains). With ``pace_weight`` > 0 the same free
run's mean speed over each window is held to the speed its command asks (``pace.pace_gap``), and with
``beat_weight`` > 0 its joints' beat to at least the recorded windows' at that speed (``beat.beat_gap``,
the table fitted on the base run's training windows). After the
last iteration the final model is rolled out once more and measured.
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
from swimkit.distil import mm as M
from swimkit.distil.direct import control_layout
from swimkit.distil.export import CONTROL_RATE_HZ
from swimkit.distil.phase import load_phase_model
from swimkit.distil.run_folder import run_dataset
from swimkit.distil.train_mm import MMConfig, MMData, load_mm, validation_errors, window_loss
from swimkit.evaluate.body import Body
from swimkit.evaluate.rollout import Record
from swimkit.evaluate.scenes import Command, Scene
from swimkit.body_mirror import joint_mirror, observation_mirror
from swimkit.gait.teacher import Teacher
from swimkit.files import atomic_write_bytes
from swimkit.simulate.swimmer_config import load_swimmer

from .dagger import (ClosedLoopConfig, Visited, label_keep, match_weights, measure, replay_steps, slow_steps,
                     straight_factors, teacher_starts, teacher_steps, training_scene, visited_controls)
from .labels import DatasetExpert, keep_for
from .beat import beat_gap, fit_beat_table
from .pace import pace_gap
from .tie import DEFAULT_LAGS as TIE_LAGS, fit_pose_to_root, mm_free_run, mm_tie_gap
from .teacher_labels import teacher_windows
from .run import CANDIDATE, LabelLog, RunState, read_base, run_exported

POSE = DS.ROOT_POSE_LAYOUT
STATE = M.OUT_STATE        # the body state's slice of a visited row, as of the network's output


@dataclass
class MMClosedLoopConfig(ClosedLoopConfig):
    """closed-loop-dd's settings (their defaults too); ``base`` is a finished distil-mm run folder."""
    mirror: bool = False          # each rollout also labelled reflected left-right (``mirror_rollout``); the
                                  # recorded windows are reflected as the base run's (its ``mirror_share``)
    pace_weight: float = 0.0      # weight of the pace on free-running visited windows against the speed
                                  # their command asks (pace.py; 0: none)
    beat_weight: float = 0.0      # weight of the stroke on the same free runs against the recorded windows'
                                  # beat at the speed asked (beat.py; 0: none)

    def check(self) -> None:
        super().check()
        for name in ("pace_weight", "beat_weight"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"--{name.replace('_', '-')}: must be >= 0, got {getattr(self, name)}")


def _rotate(heading: np.ndarray, v: np.ndarray, into: bool) -> np.ndarray:
    """World vectors ``v`` (..., 2) into the root frame of ``heading`` (...), or back with ``into`` False."""
    c, s = np.cos(heading), np.sin(heading) * (1.0 if into else -1.0)
    x, y = v[..., 0], v[..., 1]
    return np.stack([c * x + s * y, -s * x + c * y], -1)


def mirror_rollout(scene: Scene, rec: Record, spec: Any) -> tuple[Scene, Record]:
    """``scene`` and its rollout ``rec`` reflected in the world's x axis: every direction command's y
    negated, the roots' y and heading negated, the body states reflected (``body_mirror``: joints
    swapped with their mirror images and negated, lateral velocities and turn rates negated). A body
    drawn symmetric in a fluid that is isotropic would swim the reflected run under the reflected
    commands; the link frames are not kept (zeros)."""
    if any(c.kind != "direction" for commands in scene.run_commands() for c in commands):
        raise ValueError("mirror_rollout: closed-loop runs take direction commands only")
    runs = tuple(tuple(dataclasses.replace(c, args=(c.args[0], -c.args[1], *c.args[2:])) for c in commands)
                 for commands in scene.run_commands())
    S = L.body_state_layout(spec)
    index, scale, shift = observation_mirror(spec, S)
    perm = np.argsort(np.asarray(joint_mirror(spec)))
    root = rec.root * np.array([1.0, -1.0, -1.0])
    states = None if rec.states is None else shift + scale * rec.states[..., index]
    return (dataclasses.replace(scene, name=scene.name + "_mirrored", commands=(), runs=runs),
            dataclasses.replace(rec, root=root, links=np.zeros_like(rec.links), joints=-rec.joints[..., perm],
                                joint_velocities=-rec.joint_velocities[..., perm], states=states))


def visited_mm_controls(scene: Scene, rec: Record, layout: L.Layout, past_times=M.PAST_TIMES,
                        future_times=M.FUTURE_TIMES, rate_hz: float = CONTROL_RATE_HZ) -> np.ndarray:
    """(T+1, M, control) the motion-matching control the runtime built at every step of every run from
    its direction commands (runtime_cpp's ``control_build``): the desired trajectory is the straight line
    the desired velocity traces from the root, the past trajectory the root's position and world
    velocity ``back`` ticks ago (its history ring: a new swimmer's is its start, at rest), both in the
    current root frame."""
    dd = control_layout(True)
    u = visited_controls(scene, rec, (0.0, math.inf))          # the command in the root frame, speed unclamped
    local = dd.get(u, L.TARGET_DIRECTION) * dd.get(u, L.DESIRED_SPEED)            # (T+1, M, 2)
    tau = np.asarray(future_times)[None, None, :, None]
    desired = L.TRAJECTORY_SAMPLE.pack({L.SAMPLE_POSITION: tau * local[:, :, None],
                                        L.SAMPLE_VELOCITY: np.repeat(local[:, :, None], len(future_times), 2)})
    S = L.body_state_layout(rec.joints.shape[2])
    heading = POSE.get(rec.root, "heading")[..., 0]
    xy = np.concatenate([POSE.get(rec.root, "x"), POSE.get(rec.root, "y")], -1)
    world_v = _rotate(heading, S.get(rec.states, L.ROOT_LINEAR_VELOCITY), into=False)
    history = int(math.ceil(-min(past_times) * rate_hz)) + 1
    t = np.arange(rec.steps + 1)
    past = []
    for p in past_times:
        j = t - min(history - 1, int(round(-p * rate_hz)))
        started = (j >= 1)[:, None, None]
        pos = np.where(started, xy[np.maximum(j, 0)], xy[:1])
        vel = np.where(started, world_v[np.maximum(j, 0)], 0.0)
        past.append(L.TRAJECTORY_SAMPLE.pack({L.SAMPLE_POSITION: _rotate(heading, pos - xy, into=True),
                                              L.SAMPLE_VELOCITY: _rotate(heading, vel, into=True)}))
    flat = lambda a: a.reshape(rec.steps + 1, rec.members, -1)  # noqa: E731
    return layout.pack({L.PAST_TRAJECTORY: flat(np.stack(past, 2)), L.DESIRED_TRAJECTORY: flat(desired)}).astype(np.float32)


@torch.no_grad()
def replay_phase(model: M.MotionMatching, states: np.ndarray, controls: np.ndarray,
                 start: Optional[np.ndarray] = None) -> Dict[str, np.ndarray]:
    """The torch twin on the runtime's states (T+1, M, S) and controls (T+1, M, C), from the start phase
    (or ``start``, (M, R)): ``recurrent`` (T+1, M, R), the phase the runtime fed the network at every
    step, and ``next_state`` (T, M, S), what the network predicted before the runtime's projection."""
    model.eval()
    T, Mb = states.shape[0] - 1, states.shape[1]
    r = torch.as_tensor(np.repeat(np.asarray(model.start_recurrent, np.float32)[None], Mb, 0) if start is None
                        else np.asarray(start, np.float32))
    recurrent, nxt = [r.numpy()], []
    for t in range(T):
        s, r, _ = model(torch.as_tensor(states[t], dtype=torch.float32), torch.as_tensor(controls[t]), r)
        recurrent.append(r.numpy())
        nxt.append(s.numpy())
    return {"recurrent": np.stack(recurrent), "next_state": np.stack(nxt)}


def future_samples(rec: Record, future_times=M.FUTURE_TIMES, rate_hz: float = CONTROL_RATE_HZ) -> np.ndarray:
    """(T+1-reach, M, samples x 4) each step's true future trajectory (the root's position and world
    velocity ``future_times`` on, in the step's root frame: ``mm.trajectory_features``' ``future``), for the
    steps whose whole future lies in ``rec``."""
    S = L.body_state_layout(rec.joints.shape[2])
    heading = POSE.get(rec.root, "heading")[..., 0]
    xy = np.concatenate([POSE.get(rec.root, "x"), POSE.get(rec.root, "y")], -1)
    world_v = _rotate(heading, S.get(rec.states, L.ROOT_LINEAR_VELOCITY), into=False)
    ahead = [int(round(f * rate_hz)) for f in future_times]
    t = np.arange(rec.steps + 1 - max(ahead))
    out = [L.TRAJECTORY_SAMPLE.pack({L.SAMPLE_POSITION: _rotate(heading[t], xy[t + k] - xy[t], into=True),
                                     L.SAMPLE_VELOCITY: _rotate(heading[t], world_v[t + k], into=True)}) for k in ahead]
    return np.stack(out, 2).reshape(len(t), rec.members, -1)


def active_command(commands: tuple[Command, ...], time_s: float) -> Command:
    """The direction command in force at ``time_s`` of a run."""
    due = [c for c in commands if c.time_s <= time_s + 1e-9]
    return max(due, key=lambda c: c.time_s)


class PhaseExpert:
    """``DatasetExpert``'s matches turned into motion-matching labels (module docstring), one row of the
    network's output layout (``MotionMatching.output``) per visited step."""

    def __init__(self, expert: DatasetExpert, data: MMData, model: M.MotionMatching, keep: np.ndarray,
                 keep_phase: float, replay: int):
        self.expert, self.model, self.keep, self.keep_phase, self.replay = expert, model, keep, keep_phase, replay
        self.features, self.frequency = data.features.numpy(), data.frequency.numpy()
        self.future = data.future.numpy()

    def label(self, states: np.ndarray, controls: np.ndarray, recurrent: np.ndarray, one_run: bool = True):
        """(labels (N, output), distances (N,), matches (N, k)) of N visited steps: ``states``, the dataset
        ``controls`` of their command (``dagger.visited_controls``) and the phase ``recurrent`` they had;
        ``one_run``: the steps are one run's, in order (the expert may replay its matches on)."""
        R, F = self.model.recurrent, features_layout(self.model)
        state, dist, i = self.expert.label(states, controls, self.keep, self.replay if one_run else 1)
        parts = {STATE: state, M.OUT_TRAJECTORY: self.future[i].mean(1)}
        for name, data in ((L.PHASE_SIN, F.get(self.features, L.PHASE_SIN)), (L.PHASE_COS, F.get(self.features, L.PHASE_COS)),
                           (L.PHASE_FREQUENCY, self.frequency)):
            parts[name] = (data[i + 1] + self.keep_phase * (R.get(recurrent, name)[:, None] - data[i])).mean(1)
        return self.model.output.pack(parts).astype(np.float32), dist, i


def features_layout(model: M.MotionMatching) -> L.Layout:
    """The phase features (``A sin 2πψ`` per channel, then ``A cos 2πψ``), as ``MotionMatching.step`` takes them."""
    return L.Layout.of((L.PHASE_SIN, model.channels), (L.PHASE_COS, model.channels))


def visited_layout(model: M.MotionMatching) -> L.Layout:
    """One visited row as the network took it in besides its control: the state, then the phase."""
    return L.Layout.of((STATE, model.state_layout.total)) + model.recurrent


def mm_batch(model: M.MotionMatching, x: torch.Tensor, u: torch.Tensor, y: torch.Tensor):
    """(inputs, targets) for ``train_mm.window_loss`` of visited windows: rows ``x`` (``visited_layout``),
    controls ``u`` and labels ``y`` (``Visited.batch``, ``Visited.teacher_batch``)."""
    V, O, Cl = visited_layout(model), model.output, model.control_layout
    phase = lambda lay, a: torch.cat([lay.get(a, L.PHASE_SIN), lay.get(a, L.PHASE_COS)], -1)  # noqa: E731
    inputs = {"state": V.get(x, STATE), "features": phase(V, x), "frequency": V.get(x, L.PHASE_FREQUENCY),
              "past": Cl.get(u, L.PAST_TRAJECTORY), "designer": Cl.get(u, L.DESIRED_TRAJECTORY)}
    targets = {"state": O.get(y, STATE), "features": phase(O, y), "frequency": O.get(y, L.PHASE_FREQUENCY),
               "future": O.get(y, M.OUT_TRAJECTORY)[:, 1:]}
    return inputs, targets


def teacher_mm_windows(teacher: Teacher, model: M.MotionMatching, expert: "PhaseExpert", scene: Scene, rec: Record,
                       recurrent: np.ndarray, speed_range, window: int, every: int, grid: int,
                       hydro: str, slow_every: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The teacher's windows of one iteration's rollouts as visited rows (inputs (N, W+1, ·), controls,
    labels: ``Visited.add_teacher``'s): from every ``every``-th step of every run that has a second of
    history (and every ``slow_every``-th where the run asks less than the pace: ``dagger.teacher_starts``),
    the teacher in the fluid (``teacher_labels.teacher_windows``) under the run's command at that step,
    for the window and the second after it. The rows are those of a run that was the controller's until
    the start and the teacher's after: the past trajectory reads the controller's
    root before the start, the phase is the network's own run on from the phase it had at the start
    (``replay_phase``), the labels are the teacher's next states and true future trajectories with the
    phase ``PhaseExpert`` gives the teacher's states."""
    lead = int(math.ceil(-min(M.PAST_TIMES) * CONTROL_RATE_HZ)) + 1
    reach = int(round(max(M.FUTURE_TIMES) * CONTROL_RATE_HZ))
    commands = visited_controls(scene, rec, speed_range)
    slow = slow_steps(scene, rec, model.nominal_speed)
    pairs = [(m, t) for m in range(rec.members) for t in teacher_starts(rec.steps, lead, every, slow[:, m], slow_every)]
    m_, t_ = np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])
    steps = window + reach
    ts, _, poses = teacher_windows(teacher, rec.states[t_, m_], commands[t_, m_], steps, grid=grid, hydro=hydro)
    start = rec.root[t_, m_]                                                         # (N, 3) world pose at the start
    xy = start[:, None, :2] + _rotate(start[:, 2:3], poses[..., :2], into=False)
    world = np.concatenate([xy, (start[:, 2:3] + poses[..., 2])[..., None]], -1)
    back = t_[:, None] + np.arange(-lead, 0)[None]
    root = np.concatenate([rec.root[back, m_[:, None]], world], 1).transpose(1, 0, 2)    # (lead+steps+1, N, 3)
    states = np.concatenate([rec.states[back, m_[:, None]], ts], 1).transpose(1, 0, 2)
    S = L.body_state_layout(rec.joints.shape[2])
    T = root.shape[0]
    joined = Record(rec.dt, root, np.zeros((T, len(pairs), 1, 3)), S.get(states, L.JOINT_ANGLES),
                    S.get(states, L.JOINT_VELOCITIES), np.zeros((T, len(pairs)), bool), np.full(len(pairs), T - 1), states)
    runs = tuple((active_command(scene.run_commands()[m], t * rec.dt),) for m, t in pairs)
    joined_scene = Scene("teacher", (T - 1) * rec.dt, runs=tuple((Command(0.0, c[0].kind, c[0].args),) for c in runs))
    controls = visited_mm_controls(joined_scene, joined, model.control_layout)
    dd_controls = visited_controls(joined_scene, joined, speed_range)
    rows = slice(lead, lead + window + 1)
    phase = replay_phase(model, states[rows], controls[rows], start=recurrent[t_, m_])["recurrent"]
    future = future_samples(joined)
    V = visited_layout(model)
    labels = []
    for w in range(window):
        r = lead + w
        lab, _, _ = expert.label(states[r], dd_controls[r], phase[w], one_run=False)
        lab = model.output.pack({**{n: model.output.get(lab, n) for n in model.output.names},
                                 STATE: states[r + 1], M.OUT_TRAJECTORY: future[r]})
        labels.append(lab)
    labels = np.stack(labels, 1)                                                  # (N, W, out)
    inputs = V.pack({STATE: states[rows].transpose(1, 0, 2),
                     **{n: model.recurrent.get(phase, n).transpose(1, 0, 2) for n in model.recurrent.names}})
    return inputs, controls[rows].transpose(1, 0, 2), np.concatenate([labels[:, :1], labels], 1)


def rollout_mm(model: M.MotionMatching, spec: Any, ds: DS.Dataset, scene: Scene, folder: Path,
               projection: bool = True) -> Record:
    """``model`` exported into ``folder`` and run through ``scene`` in the runtime."""
    path = str(folder / CANDIDATE)
    M.export_mm(model, spec, ds.frames[DS.STATE], model.start_recurrent, path, nominal_speed=model.nominal_speed,
                control_rate_hz=CONTROL_RATE_HZ)
    return run_exported(path, scene, projection)


def train(cfg: MMClosedLoopConfig, resume: bool = False, progress: bool = True,
          command: Optional[List[str]] = None) -> Dict[str, Any]:
    """Run (or with ``resume`` continue) the closed-loop stage ``cfg.out`` from the distil-mm run ``cfg.base``."""
    meta = read_base(cfg, "distil-mm")
    base, out = Path(cfg.base), Path(cfg.out)
    if "phase" not in meta.get("config", {}):
        raise ValueError(f"{base / 'config.json'}: not a distil-mm run (no train-phase run in its config; "
                         f"a distil-dd run takes closed-loop-dd)")
    mmc = MMConfig(**meta["config"])
    ds = run_dataset(meta)
    spec = load_swimmer(meta["swimmer"])
    body = Body.from_spec(spec)
    trained = torch.load(base / "model.pt", map_location="cpu", weights_only=False)
    model = load_mm(base).train()
    data = MMData(ds, load_phase_model(mmc.phase), mmc.window, mmc.validation_frames, mmc.seed, mmc.direction_speed,
                  mmc.path_share, mmc.mirror_share)     # recorded windows reflected as the base's were
    state_layout = L.body_state_layout(spec)
    expert = PhaseExpert(DatasetExpert(ds, cfg.control_weight, cfg.neighbours, eligible=data.ok,
                                       state_weights=match_weights(cfg, state_layout)), data, model,
                         label_keep(cfg, state_layout), keep_for(cfg.half_life_s, 1.0 / CONTROL_RATE_HZ),
                         replay_steps(cfg))
    opt = torch.optim.AdamW(model.parameters(), lr=cfg.lr, weight_decay=mmc.weight_decay)
    rng = np.random.default_rng(cfg.seed)
    gen = torch.Generator().manual_seed(cfg.seed)
    config = dataclasses.asdict(cfg)
    run = RunState.open(out, config, resume, model, opt, rng, gen, Visited(mmc.window),
                        lambda d: Visited.from_dict(d, mmc.window),
                        lambda c: {"root_match_weight": 1.0, "replay_s": 0.0, "teacher_every_s": 0.0,
                                   "teacher_weight": 1.0, "teacher_slow_every_s": 0.0, "tie_weight": 0.0, "pace_weight": 0.0,
                                   "beat_weight": 0.0,
                                   **c})  # older runs
    teacher = Teacher.load(ds.manifest["settings"]["policy"]) if cfg.teacher_every_s > 0 else None
    every, slow_every = teacher_steps(cfg)
    if cfg.tie_weight > 0 and max(TIE_LAGS) >= mmc.window:
        raise ValueError(f"--tie-weight: the base run's windows of {mmc.window} steps leave nothing past the tie's "
                         f"longest lag ({max(TIE_LAGS)} steps)")
    tie = (fit_pose_to_root(ds, state_layout, data.train_chains, seed=cfg.seed)
           if cfg.tie_weight > 0 or cfg.pace_weight > 0 or cfg.beat_weight > 0 else None)  # the pace in f's spread
    beats = fit_beat_table(data, state_layout, cfg.seed) if cfg.beat_weight > 0 else None

    visited, rows, first = run.visited, run.rows, run.first
    run_meta = {**meta, "command": command or [], "base_command": meta.get("command", []), "closed_loop": config}
    atomic_write_bytes(out / "config.json", json.dumps(run_meta, indent=1).encode())
    with run.bar(cfg, f"closed loop mm {meta['swimmer']}", progress) as bar:
        for k in range(first, cfg.iterations + 1):
            scene, groups = training_scene(k, cfg, model.nominal_speed, True)
            rec = rollout_mm(model, spec, ds, scene, out)
            log = LabelLog(state_layout, expert.expert.states)     # the real rollout's labels
            learn = k < cfg.iterations
            t_teacher = 0.0
            for sc, r in [(scene, rec)] + ([mirror_rollout(scene, rec, spec)] if cfg.mirror and learn else []):
                controls = visited_mm_controls(sc, r, model.control_layout)
                commands = visited_controls(sc, r, ds.speed_range)
                recurrent = replay_phase(model, r.states, controls)["recurrent"]
                for m in range(r.members):
                    labels, dist, i = expert.label(r.states[:-1, m], commands[:-1, m], recurrent[:-1, m])
                    inputs = visited_layout(model).pack({STATE: r.states[:, m], **{
                        name: model.recurrent.get(recurrent[:, m], name) for name in model.recurrent.names}})
                    visited.add(inputs, controls[:, m], np.concatenate([labels[:1], labels]))
                    if r is rec:
                        log.add(r.states[:-1, m], dist, i)
                if teacher is not None and learn:
                    t0 = time.perf_counter()
                    visited.add_teacher(*teacher_mm_windows(teacher, model, expert, sc, r, recurrent, ds.speed_range,
                                                            mmc.window, every, int(ds.manifest["settings"]["grid"]),
                                                            str(ds.manifest["settings"]["hydro"]), slow_every))
                    t_teacher += time.perf_counter() - t0
            row: Dict[str, Any] = {"iteration": k, **measure(rec, body, groups, *log.arrays(), straight_factors(True))}
            if teacher is not None and learn:
                row.update({"teacher_windows": visited.teacher_count, "teacher_s": round(t_teacher, 1)})
            if run.final(k, cfg.iterations, row):
                break
            model.train()
            losses = np.zeros(2)      # recorded, visited: summed over the steps
            teach_loss = tie_sum = pace_sum = beat_sum = 0.0
            for _ in range(cfg.steps):
                recorded = window_loss(model, data.batch(rng, mmc.batch), mmc.rollout_prob, gen)["total"]
                inputs, targets = mm_batch(model, *visited.batch(rng, mmc.batch))
                own = window_loss(model, inputs, 0.0, None, targets=targets)["total"]
                loss = recorded + cfg.visited_weight * own
                if tie is not None:     # one free run from the visited windows serves the tie, pace and beat
                    free = mm_free_run(model, inputs)
                    if cfg.tie_weight > 0:
                        gap = mm_tie_gap(model, tie, inputs, free)
                        loss = loss + cfg.tie_weight * gap
                        tie_sum += float(gap.detach())
                    if cfg.pace_weight > 0:
                        gap = pace_gap(tie, model.state_layout, free, inputs["designer"])
                        loss = loss + cfg.pace_weight * gap
                        pace_sum += float(gap.detach())
                    if beats is not None:
                        gap = beat_gap(beats, model.state_layout, free, inputs["designer"])
                        loss = loss + cfg.beat_weight * gap
                        beat_sum += float(gap.detach())
                if teacher is not None:
                    inputs, targets = mm_batch(model, *visited.teacher_batch(rng, mmc.batch))
                    theirs = window_loss(model, inputs, 0.0, None, targets=targets)["total"]
                    loss = loss + cfg.teacher_weight * theirs
                    teach_loss += float(theirs.detach())
                opt.zero_grad()
                loss.backward()
                torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
                opt.step()
                losses += (float(recorded.detach()), float(own.detach()))
                bar.update(1)
            if teacher is not None:
                row["teacher_loss"] = round(teach_loss / cfg.steps, 5)
            if cfg.tie_weight > 0:
                row["tie_gap"] = round(tie_sum / cfg.steps, 5)
            if cfg.pace_weight > 0:
                row["pace_gap"] = round(pace_sum / cfg.steps, 5)
            if beats is not None:
                row["beat_gap"] = round(beat_sum / cfg.steps, 5)
            run.end_iteration(k, row, tuple(losses), cfg.steps, validation_errors(model, data), bar, model, opt,
                              rng, gen)
    model.eval()
    final = {**trained, "state_dict": model.state_dict(), "closed_loop": config,
             "wall_s": float(trained["wall_s"]) + run.wall_s, **validation_errors(model, data)}
    run.finish(final)
    return {"run": str(out), "iterations": cfg.iterations, "swimmer": meta["swimmer"], "rows": rows,
            "val_rollout_rms": final["val_rollout_rms"]}
