"""Deterministic gait policy: a frozen, env-free view of a checkpoint, and its ONNX export as a
contract controller of kind ``gait_policy`` (docs/controller_contract.md) through ``swimkit.export``.

The graph maps (state, control) — the gait observation split by ``swimkit.layouts`` into the body state
plus last action, and the target direction plus gait clock — to the env action (batch, n) in [0, 1]:
observation normalisation, the policy mean, the clip to [-1, 1], gait-prior ties and the linear map to
the bounds are all inside (opset 9, plain ops), so a runtime needs nothing else. Re-export a published
checkpoint without retraining:

    python -m swimkit.gait.export models/five_link/gait_policy.pt [--out models/five_link/gait_policy.onnx]
"""
from __future__ import annotations

import argparse
import io
import json
from pathlib import Path
from typing import Any

import numpy as np
import torch
import torch.nn as nn

from swimkit.layouts import STROKE_GENERATOR, Layout

from .ppo import ActionMap, ActorCritic, PPOConfig, RunningMeanStd

OPSET = 9


def checkpoint_file(source: str | Path) -> Path:
    """The policy file a run folder (its checkpoint.pt), a checkpoint or a gait_policy.pt names; a missing one
    is a FileNotFoundError whose message names ``source``."""
    path = Path(source)
    if path.is_dir():
        path = path / "checkpoint.pt"
    if not path.is_file():
        raise FileNotFoundError(f"{source}: no such policy (a run folder, checkpoint.pt or gait_policy.pt)")
    return path


class FrozenPolicy:
    """Policy mean + normaliser + action map, loaded from a checkpoint (no envs needed)."""

    def __init__(self, cfg: PPOConfig, model: ActorCritic, obs_rms: RunningMeanStd, act_map: ActionMap,
                 run_config: dict[str, Any] | None = None):
        self.cfg, self.model, self.obs_rms, self.act_map = cfg, model.eval(), obs_rms, act_map
        self.run_config = run_config or {}

    @staticmethod
    def from_learner(learner: Any) -> "FrozenPolicy":
        return FrozenPolicy(learner.cfg, learner.model, learner.obs_rms, learner.act_map)

    @staticmethod
    def load(path: str | Path | bytes) -> "FrozenPolicy":
        """From a checkpoint file, a run folder (its checkpoint.pt) or a checkpoint's bytes."""
        if isinstance(path, (bytes, bytearray)):
            source: Any = io.BytesIO(path)
        else:
            source = checkpoint_file(path)
        return FrozenPolicy.from_state(torch.load(source, map_location="cpu", weights_only=False))

    @staticmethod
    def from_state(s: dict[str, Any]) -> "FrozenPolicy":
        """From a loaded checkpoint dict (a run's checkpoint or a gait_policy.pt's)."""
        ls = s["learner"] if "learner" in s else s
        cfg = PPOConfig.from_dict(ls["config"])
        am = ls["action_map"]
        act_map = ActionMap(np.array(am["low"]), np.array(am["high"]), np.array(am["expand"]),
                            np.array(am["offset"]))
        obs_dim = ls["model"]["actor.0.weight"].shape[1]
        model = ActorCritic(obs_dim, act_map.policy_dim, cfg)
        model.load_state_dict(ls["model"])
        rms = RunningMeanStd((obs_dim,))
        rms.load_state_dict(ls["obs_rms"])
        return FrozenPolicy(cfg, model, rms, act_map, s.get("run_config"))

    @property
    def obs_dim(self) -> int:
        return int(self.model.actor[0].weight.shape[1])

    def input_normaliser(self) -> tuple[np.ndarray, np.ndarray]:
        """(mean, std) the observation is normalised by, (x - mean) / std, before the clip; zeros and
        ones without norm_obs."""
        if not self.cfg.norm_obs:
            return np.zeros(self.obs_dim), np.ones(self.obs_dim)
        return np.asarray(self.obs_rms.mean, np.float64), np.sqrt(np.asarray(self.obs_rms.var, np.float64) + 1e-8)

    def module(self) -> nn.Module:
        return _DeterministicPolicy(self)

    @torch.no_grad()
    def act(self, obs: np.ndarray) -> np.ndarray:
        x = torch.as_tensor(np.atleast_2d(obs), dtype=torch.float32)
        return self.module()(x).numpy()


class _DeterministicPolicy(nn.Module):
    def __init__(self, p: FrozenPolicy):
        super().__init__()
        mean, std = p.input_normaliser()
        self.register_buffer("mean", torch.tensor(mean, dtype=torch.float32))
        self.register_buffer("inv_std", torch.tensor(1.0 / std, dtype=torch.float32))
        self.clip = float(p.cfg.obs_clip) if p.cfg.norm_obs else 1e9
        self.actor = p.model.actor
        self.act_map = p.act_map.torch_module()

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        z = torch.clamp((obs - self.mean) * self.inv_std, -self.clip, self.clip)
        return self.act_map(self.actor(z))


class _GaitPolicyGraph(nn.Module):
    """The contract's inputs: the observation is ``concat(state, control)`` (gait_observation_layout)."""

    def __init__(self, p: FrozenPolicy):
        super().__init__()
        self.policy = _DeterministicPolicy(p)

    def forward(self, state: torch.Tensor, control: torch.Tensor) -> torch.Tensor:
        return self.policy(torch.cat([state, control], 1))


class _StrokeGeneratorPolicyGraph(nn.Module):
    """A stroke-generator policy: the observation is ``concat(state, control, recurrent_in)``, the last the
    generator's state; the policy's modulation drives the generator, whose joint actions are the
    contract's ``action`` and whose next state is ``recurrent_out``."""

    def __init__(self, p: FrozenPolicy, generator: Any):
        super().__init__()
        self.policy = _DeterministicPolicy(p)
        self.generator = generator.torch_module()

    def forward(self, state: torch.Tensor, control: torch.Tensor, recurrent: torch.Tensor):
        modulation = self.policy(torch.cat([state, control, recurrent], 1))
        return self.generator(recurrent, modulation)


def _run_config_dict(run_config: Any) -> dict[str, Any]:
    if run_config is None:
        return {}
    return run_config.to_dict() if hasattr(run_config, "to_dict") else dict(run_config)


def export_onnx(policy_or_learner: Any, path: str | Path, run_config: Any = None,
                check: bool = True) -> dict[str, Any]:
    """Write a swimmer run's policy as a ``gait_policy`` controller and (``check``) compare onnxruntime
    with PyTorch on random observations. A run on a foreign gymnasium env has no swimmer, hence no
    contract kind: nothing is written and the result says why."""
    from swimkit.export import contract as C
    from swimkit.export.writer import export_controller
    from swimkit.layouts import gait_observation_layout
    from swimkit.simulate.simulation import SimSettings
    from swimkit.simulate.swimmer_config import load_swimmer

    from .drivers import SWIM_ENV_ID

    p = policy_or_learner if isinstance(policy_or_learner, FrozenPolicy) else FrozenPolicy.from_learner(policy_or_learner)
    rc = _run_config_dict(run_config) or p.run_config
    if rc.get("env_id", SWIM_ENV_ID) != SWIM_ENV_ID or not rc.get("swimmer"):
        return {"skipped": f"env {rc.get('env_id')!r} is not the swimmer env: no controller contract kind fits"}
    spec = load_swimmer(rc["swimmer"])
    clock_hz = float(rc.get("clock_hz", 0.0) or 0.0)
    speed_range = rc.get("speed_range")
    gen = run_generator(rc, spec)
    obs = gait_observation_layout(spec, clock=clock_hz > 0, speed=speed_range is not None,
                                  generator=0 if gen is None else gen.groups)
    if obs.total != p.obs_dim:
        raise ValueError(f"the policy observes {p.obs_dim} numbers, but {rc['swimmer']}'s gait observation "
                         f"(clock_hz={clock_hz}, speed_range={speed_range}) has {obs.total}: "
                         "run config and checkpoint disagree")
    # With action_smoothing b < 1 the env sends u += b (action - u) to the servos, not the action.
    meta = C.gait_policy_metadata(spec, control_rate_hz=1.0 / SimSettings().control_dt, clock_hz=clock_hz,
                                  action_smoothing=float(rc.get("action_smoothing", 1.0) or 1.0),
                                  hydro=str(rc.get("hydro") or ""), speed_range=speed_range,
                                  clock_base=float(rc.get("clock_base", 0.0) or 0.0))
    path = Path(path)
    graph: nn.Module = _GaitPolicyGraph(p)
    if gen is not None:   # its state is the graph's recurrent state, from phase 0 (sin 0, cos 1)
        meta[C.META_RECURRENT_LAYOUT] = gen.state_layout.to_metadata()
        meta[C.META_RECURRENT_INIT] = C.times_format([0.0] * gen.groups + [1.0] * gen.groups)
        meta[META_GENERATOR_MAX_HZ] = f"{gen.max_hz:.9g}"
        graph = _StrokeGeneratorPolicyGraph(p, gen)
    export_controller(graph, str(path), meta, opset=OPSET)
    res: dict[str, Any] = {"path": str(path), "opset": OPSET, "contract_version": C.CONTRACT_VERSION}
    if check:
        res["max_abs_diff"] = check_onnx(p, path, generator=gen)
    return res


META_GENERATOR_MAX_HZ = "swimkit.stroke_generator_max_hz"   # informative: the graph holds the generator


def run_generator(run_config: dict[str, Any], spec: Any) -> Any:
    """The ``StrokeGenerator`` a run's policy acts through (None: it sets joint targets itself)."""
    from swimkit.simulate.simulation import SimSettings
    from swimkit.simulate.stroke_generator import StrokeGenerator

    if str(run_config.get("action_space", "joints")) != "stroke_generator":
        return None
    return StrokeGenerator(spec, float(run_config.get("generator_max_hz", 2.0)), SimSettings().control_dt,
                           float(run_config.get("generator_coupling", 0.0)))


def check_onnx(p: FrozenPolicy, path: str | Path, n: int = 256, seed: int = 0, generator: Any = None) -> float:
    """Max |onnxruntime - PyTorch| over ``n`` random observations around the normaliser's mean, split
    into the file's state and control by the layouts it declares. With a stroke ``generator`` the
    observations hold generator states of random phases (the file's ``recurrent_in``), and both outputs,
    the joint actions and the next state, are compared with the torch policy's modulation put through the
    numpy generator (``StrokeGenerator``: the task's own)."""
    import onnx
    import onnxruntime as ort

    from swimkit.export import contract as C

    meta = {m.key: m.value for m in onnx.load(str(path)).metadata_props}
    state, control = Layout.parse(meta[C.META_STATE_LAYOUT]), Layout.parse(meta[C.META_CONTROL_LAYOUT])
    recurrent = Layout.parse(meta.get(C.META_RECURRENT_LAYOUT, ""))
    obs = state + control + (Layout.of((STROKE_GENERATOR, recurrent.total)) if generator is not None else Layout())
    if obs.total != p.obs_dim:
        raise ValueError(f"{path}: state + control hold {obs.total} numbers, the policy observes {p.obs_dim}")
    rng = np.random.default_rng(seed)
    scale = np.sqrt(p.obs_rms.var) if p.cfg.norm_obs else np.ones(p.obs_dim)
    x = (p.obs_rms.mean + rng.normal(size=(n, p.obs_dim)) * 2 * scale).astype(np.float32)
    feeds = {C.INPUT_STATE: state.pack({k: obs.get(x, k) for k in state.names}),
             C.INPUT_CONTROL: control.pack({k: obs.get(x, k) for k in control.names})}
    sess = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    if generator is None:
        y_ort = sess.run([C.OUTPUT_ACTION], feeds)[0]
        y_pt = p.act(x)
    else:
        phase = rng.uniform(-np.pi, np.pi, (n, generator.groups))
        obs.set(x, STROKE_GENERATOR, generator.state(phase))
        feeds[C.INPUT_RECURRENT] = obs.get(x, STROKE_GENERATOR).astype(np.float32)
        y_ort = np.concatenate(sess.run([C.OUTPUT_ACTION, C.OUTPUT_RECURRENT], feeds), 1)
        modulation = p.act(x)
        y_pt = np.concatenate([generator.joint_actions(phase, modulation),
                               generator.state(generator.advance(phase, modulation))], 1)
    diff = float(np.max(np.abs(y_ort - y_pt)))
    if diff > 1e-4:
        raise AssertionError(f"ONNX and PyTorch disagree: max |diff| = {diff}")
    return diff


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="re-export a gait policy checkpoint as a gait_policy controller")
    ap.add_argument("checkpoint", help="gait_policy.pt, a run's checkpoint.pt, or a run folder")
    ap.add_argument("--out", help="ONNX file to write (default: the checkpoint's name with .onnx)")
    args = ap.parse_args(argv)
    src = Path(args.checkpoint)
    out = Path(args.out) if args.out else (src / "policy.onnx" if src.is_dir() else src.with_suffix(".onnx"))
    pol = FrozenPolicy.load(src)
    if not pol.run_config:
        raise SystemExit(f"{src}: the checkpoint has no run config (swimmer, clock): cannot build its contract")
    res = export_onnx(pol, out)
    print(json.dumps(res))
    return 0 if "skipped" not in res else 1


if __name__ == "__main__":
    raise SystemExit(main())
