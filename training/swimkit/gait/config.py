"""A gait run's configuration as data: ``RunConfig`` and the files that record it.

Takes the values the command line gives (``cli.config_from_args`` builds a ``RunConfig`` once), or a
recorded config: a run folder's ``config.json``, a published ``gait_policy.json`` (its
``run_config``) or a checkpoint / ``gait_policy.pt``. Hands the ``RunConfig`` on to ``train``,
``publish``, ``bench`` and the studies, which take it as an argument; ``to_dict`` is the JSON form
(every field, defaults included) that a run folder records and ``read_config`` reads back.
"""
from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, ClassVar

from . import options
from .aids import AidConfig, auto_stage_steps
from .drivers import SWIM_ENV_ID
from .options import ConfigError
from .ppo import PPOConfig

HYDRO_MODELS = ("simplified", "cfd")


@dataclass
class RunConfig:
    """Everything that defines a gait run: env, hydrodynamics, observation extras, PPO and aids."""

    env_id: str = SWIM_ENV_ID        # another registered gymnasium env with a Box action space works too
    swimmer: str = "five_link"       # configs/swimmers/<swimmer>.yaml
    hydro: str = "simplified"        # "simplified" (far cheaper) or "cfd" (the grid fluid)
    grid: int = 80                   # fluid grid cells per side (cfd)
    max_episode_steps: int = 256     # swimmer env: always ppo.num_steps (one episode per batch row)
    sim_threads: int = 2             # threads of the simulator batch
    clock_hz: float = 0.0            # gait clock in the observation (TaskSettings.clock_hz); 0 = thesis
    clock_base: float = 0.0          # share of the clock's rate kept at zero desired speed (TaskSettings.clock_base)
    action_smoothing: float = 1.0    # actuator control low-pass (TaskSettings.action_smoothing); 1 = thesis
    speed_range: tuple[float, float] | None = None  # m/s: desired-speed input and reward (TaskSettings); None = thesis
    speed_overshoot: float = 1.0     # reward slope above the desired speed (TaskSettings.speed_overshoot)
    w_exploration: float = 0.1       # weight of the thesis' exploration term, eq. 3.8 (TaskSettings)
    w_energy: float = 1.0            # weight of the thesis' energy term, eq. 3.7 (TaskSettings)
    energy_bound_scale: float = 0.5  # the power (share of sum torque limit x range) it is free below (TaskSettings)
    energy_per_metre: bool = False   # the energy term / desired speed (TaskSettings.energy_per_metre)
    w_beat: float = 0.0              # pay the last joint for beating at the clock's phase (TaskSettings.w_beat)
    beat_gate: float = 0.0           # the beat term x direction term^G: paid while facing (TaskSettings.beat_gate)
    w_heading: float = 0.0           # pay the turn toward the target as it happens (TaskSettings.w_heading)
    heading_measure: str = "alignment"  # its potential: "alignment" or "angle" (TaskSettings.heading_measure)
    w_facing: float = 0.0            # pay each step facing the target, at any request (TaskSettings.w_facing)
    facing_exponent: float = 1.0     # the facing term's sharpness k (TaskSettings.facing_exponent)
    facing_measure: str = "heading"  # "heading", "travel" or "both" (TaskSettings.facing_measure)
    action_space: str = "joints"     # "joints" or "stroke_generator": what the policy acts on (TaskSettings.action_space)
    generator_max_hz: float = 2.0    # the stroke generator's top frequency, Hz (TaskSettings.generator_max_hz)
    generator_coupling: float = 0.0  # rad/s pulling its groups' phases together (TaskSettings.generator_coupling)
    generator_start_hz: float = 0.0  # > 0: a fresh policy's mean strokes the prescribed limb stroke at this beat
                                     # (StrokeGenerator.stroke_modulation); 0: the generator's mid modulation
    generator_start_lag: float = 0.0  # rad, each joint further out along a limb, in that start stroke
    init_from: str = ""              # start the networks and normaliser from this policy (gait/warm_start.py)
    checkpoint_every: int = 5        # PPO updates between checkpoints
    out: str = "runs/gait"           # run folder
    ppo: PPOConfig = field(default_factory=PPOConfig)
    aids: AidConfig = field(default_factory=AidConfig)

    # How a run executes, not what it learns: a resumed run takes these (and its budget,
    # ppo.total_steps) from the request; every other field must match the recorded config.
    EXECUTION: ClassVar[tuple[str, ...]] = ("out", "checkpoint_every", "sim_threads")
    # Measured and dropped (docs/results/2026-12-13-dropped-options.md); recorded configs load with these values.
    removed_options: ClassVar[dict[str, Any]] = {"velocity_per_request": False, "beat_while_facing": False,
                                                  "velocity_toward_goal": False, "velocity_after_turn": 0.0}

    def __post_init__(self) -> None:
        if self.hydro not in HYDRO_MODELS:
            raise ValueError(f"hydro must be one of {HYDRO_MODELS}, got {self.hydro!r}")
        if self.speed_range is not None:
            sr = tuple(float(x) for x in self.speed_range)
            if len(sr) != 2 or not 0.0 < sr[0] <= sr[1] < float("inf"):
                raise ValueError(f"speed_range must be two speeds 0 < low <= high (m/s), got {self.speed_range}")
            self.speed_range = sr
        from swimkit.simulate.task import ACTION_SPACES
        if self.action_space not in ACTION_SPACES:
            raise ValueError(f"action_space must be one of {ACTION_SPACES}, got {self.action_space!r}")
        if not (0.0 < float(self.generator_max_hz) < float("inf")):
            raise ValueError(f"generator_max_hz must be a frequency > 0 Hz, got {self.generator_max_hz}")
        if not (0.0 <= float(self.generator_coupling) < float("inf")):
            raise ValueError(f"generator_coupling must be a rate >= 0 rad/s, got {self.generator_coupling}")
        if float(self.generator_start_hz) != 0.0:
            if self.action_space != "stroke_generator":
                raise ValueError("generator_start_hz starts a stroke generator's policy: it needs action_space "
                                 f"'stroke_generator', this run's is {self.action_space!r}")
            if not 0.0 < float(self.generator_start_hz) <= float(self.generator_max_hz):
                raise ValueError(f"generator_start_hz must be a beat in (0, generator_max_hz = {self.generator_max_hz}] "
                                 f"Hz, got {self.generator_start_hz}")
            if self.init_from:
                raise ValueError("generator_start_hz and init_from both set where a fresh policy starts: give one")
        if not math.isfinite(float(self.generator_start_lag)):
            raise ValueError(f"generator_start_lag must be a finite angle (rad), got {self.generator_start_lag}")

    @property
    def is_swim(self) -> bool:
        return self.env_id == SWIM_ENV_ID

    @property
    def name(self) -> str:
        """Swimmer name, or the env id as a folder name for another env."""
        return self.swimmer if self.is_swim else self.env_id.replace("/", "_")

    def replace(self, **kw: Any) -> "RunConfig":
        return dataclasses.replace(self, **kw)

    def resolved(self) -> "RunConfig":
        """With the values derived from others filled in: the swimmer env's episode length is the
        batch's rows (``ppo.num_steps``), and ``aids.stage_steps`` = 0 (auto) becomes a tenth of the
        budget. Recorded configs are already resolved, so this changes nothing there."""
        rc = self
        if rc.is_swim and rc.max_episode_steps != rc.ppo.num_steps:
            rc = rc.replace(max_episode_steps=rc.ppo.num_steps)
        if rc.aids.stage_steps <= 0:
            steps = auto_stage_steps(rc.ppo.total_steps, rc.ppo.batch_size)
            rc = rc.replace(aids=dataclasses.replace(rc.aids, stage_steps=steps))
        return rc

    def to_dict(self) -> dict[str, Any]:
        """Every field, defaults included, as JSON-ready values (tuples as lists)."""
        return json.loads(json.dumps(asdict(self)))

    @staticmethod
    def from_dict(d: Any, where: str = "run config") -> "RunConfig":
        """From ``to_dict``'s form; older records may lack fields (their defaults apply) or hold
        removed options (``options.from_dict``); anything else unknown is a ``ConfigError``."""
        if not isinstance(d, dict):
            raise ConfigError(f"{where}: expected a JSON object, got {d!r}")
        rest = dict(d)
        ppo = PPOConfig.from_dict(rest.pop("ppo", {}), f"{where}: ppo")
        aids = AidConfig.from_dict(rest.pop("aids", None) or {}, f"{where}: aids")
        return options.from_dict(RunConfig, rest, where).replace(ppo=ppo, aids=aids)

    def differences(self, other: "RunConfig") -> list[str]:
        """``field: mine -> other's`` for each field (``ppo.x``, ``aids.x``) that differs, leaving out
        the execution fields and the budget."""
        def flat(rc: RunConfig) -> dict[str, Any]:
            d = rc.to_dict()
            out = {k: v for k, v in d.items() if k not in ("ppo", "aids") and k not in RunConfig.EXECUTION}
            out.update({f"ppo.{k}": v for k, v in d["ppo"].items() if k != "total_steps"})
            out.update({f"aids.{k}": v for k, v in d["aids"].items()})
            return out
        a, b = flat(self), flat(other)
        return [f"{k}: {a[k]!r} -> {b[k]!r}" for k in a if a[k] != b[k]]


def read_config(path: str | Path) -> RunConfig:
    """The ``RunConfig`` recorded in a run folder (its ``config.json``), a ``config.json``, a published
    ``gait_policy.json`` or a checkpoint / ``gait_policy.pt``."""
    path = Path(path)
    if path.is_dir():
        path = path / "config.json"
    if not path.is_file():
        raise ConfigError(f"{path}: no such file (expected a run folder, config.json, gait_policy.json or .pt)")
    if path.suffix == ".pt":
        import torch
        d = torch.load(path, map_location="cpu", weights_only=False).get("run_config")
        if d is None:
            raise ConfigError(f"{path}: holds no run_config")
        return RunConfig.from_dict(d, str(path))
    try:
        d = json.loads(path.read_text())
    except json.JSONDecodeError as e:
        raise ConfigError(f"{path}: not JSON ({e})") from None
    if isinstance(d, dict) and "run_config" in d:  # a published gait_policy.json
        d = d["run_config"]
    elif isinstance(d, dict) and "command" in d:
        raise ConfigError(f"{path}: published before whole run configs were recorded; "
                          f"read {path.with_suffix('.pt')} instead")
    if isinstance(d, dict):
        d = {k: v for k, v in d.items() if k != "resolved"}  # config.json's derived sizes, not settings
    return RunConfig.from_dict(d, str(path))
