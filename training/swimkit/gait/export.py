"""Deterministic gait policy: a frozen, env-free view of a checkpoint, and its ONNX export.

The ONNX graph maps a raw observation (batch, obs_dim) to the env action (batch, n) in the env's
action bounds: observation normalisation, the policy mean, the clip to [-1, 1], gait-prior ties and
the linear map to the bounds are all inside (opset 9, plain Gemm/Add/Mul/Sub/Div/Clip/Tanh ops,
dynamic batch axis only), so a runtime needs nothing else.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import torch
import torch.nn as nn

from .ppo import ActionMap, ActorCritic, PPOConfig, RunningMeanStd

OPSET = 9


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
    def load(path: str | Path) -> "FrozenPolicy":
        path = Path(path)
        if path.is_dir():
            path = path / "checkpoint.pt"
        s = torch.load(path, map_location="cpu", weights_only=False)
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

    def module(self) -> nn.Module:
        return _DeterministicPolicy(self)

    @torch.no_grad()
    def act(self, obs: np.ndarray) -> np.ndarray:
        x = torch.as_tensor(np.atleast_2d(obs), dtype=torch.float32)
        return self.module()(x).numpy()


class _DeterministicPolicy(nn.Module):
    def __init__(self, p: FrozenPolicy):
        super().__init__()
        norm = p.cfg.norm_obs
        mean = p.obs_rms.mean if norm else np.zeros(p.obs_dim)
        std = np.sqrt(p.obs_rms.var + 1e-8) if norm else np.ones(p.obs_dim)
        self.register_buffer("mean", torch.tensor(mean, dtype=torch.float32))
        self.register_buffer("inv_std", torch.tensor(1.0 / std, dtype=torch.float32))
        self.clip = float(p.cfg.obs_clip) if norm else 1e9
        self.actor = p.model.actor
        self.act_map = p.act_map.torch_module()

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        z = torch.clamp((obs - self.mean) * self.inv_std, -self.clip, self.clip)
        return self.act_map(self.actor(z))


def export_onnx(policy_or_learner: Any, path: str | Path, run_config: Any = None,
                check: bool = True) -> dict[str, Any]:
    """Write the ONNX file and (``check``) compare onnxruntime with PyTorch on random inputs."""
    import onnx

    p = policy_or_learner if isinstance(policy_or_learner, FrozenPolicy) else FrozenPolicy.from_learner(policy_or_learner)
    path = Path(path)
    mod = p.module().eval()
    dummy = torch.zeros(1, p.obs_dim)
    tmp = path.with_name(f".{path.name}.tmp")
    torch.onnx.export(mod, (dummy,), str(tmp), opset_version=OPSET, dynamo=False,
                      input_names=["obs"], output_names=["action"],
                      dynamic_axes={"obs": {0: "batch"}, "action": {0: "batch"}})
    model = onnx.load(str(tmp))
    meta = {"producer": "swimkit.gait", "opset": str(OPSET), "obs_dim": str(p.obs_dim),
            "action_dim": str(p.act_map.env_dim),
            "action_low": json.dumps(p.act_map.low.tolist()), "action_high": json.dumps(p.act_map.high.tolist()),
            "observation_layout": "root_lin_vel(2),root_ang_vel(1),com_vel(2),joint_angles(n),"
                                  "joint_vels(n),last_action(n),target_dir_local(2)"}
    if run_config is not None:
        rcd = run_config.to_dict() if hasattr(run_config, "to_dict") else dict(run_config)
        clock_hz = float(rcd.get("clock_hz", 0.0) or 0.0)
        # With action_smoothing b < 1 the env sends u += b (action - u) to the servos, not the action.
        meta.update({"env_id": str(rcd.get("env_id")), "swimmer": str(rcd.get("swimmer")),
                     "hydro": str(rcd.get("hydro")), "clock_hz": repr(clock_hz),
                     "action_smoothing": repr(float(rcd.get("action_smoothing", 1.0) or 1.0))})
        if clock_hz > 0:  # the clock's (sin, cos) of 2 pi clock_hz t, t from the episode start
            meta["observation_layout"] += ",clock_sin_cos(2)"
    for k, v in meta.items():
        e = model.metadata_props.add()
        e.key, e.value = k, v
    onnx.checker.check_model(model)
    onnx.save(model, str(tmp))
    tmp.replace(path)
    res: dict[str, Any] = {"path": str(path), "opset": OPSET}
    if check:
        res["max_abs_diff"] = check_onnx(p, path)
    return res


def check_onnx(p: FrozenPolicy, path: str | Path, n: int = 256, seed: int = 0) -> float:
    import onnxruntime as ort

    rng = np.random.default_rng(seed)
    scale = np.sqrt(p.obs_rms.var) if p.cfg.norm_obs else np.ones(p.obs_dim)
    x = (p.obs_rms.mean + rng.normal(size=(n, p.obs_dim)) * 2 * scale).astype(np.float32)
    sess = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    y_ort = sess.run(None, {"obs": x})[0]
    y_pt = p.act(x)
    diff = float(np.max(np.abs(y_ort - y_pt)))
    if diff > 1e-4:
        raise AssertionError(f"ONNX and PyTorch disagree: max |diff| = {diff}")
    return diff
