"""The teacher: a published gait policy rolled out in the fluid, the one loop every user of it runs.

Takes a gait-policy checkpoint (a ``.pt`` path or its bytes, from ``swimkit train-gait``); hands on a
``Teacher`` that knows, from the run config recorded in the checkpoint, the task settings the policy
trained with and the target easing it saw, and steps any batch of simulations with it:

    teacher = Teacher.load("models/five_link/gait_policy.pt")
    task = teacher.make_task(4, grid=80)          # a SwimTask with the policy's settings, endless episodes
    easing = teacher.make_easing(4)               # the slerp the policy trained with
    for i in range(4):
        task.reset_one(i, {"heading": 0.0, **rest_start(task.spec), "target_direction": (1.0, 0.0)})
        easing.reset(i, goal[i], 0.0)
    teacher.drive(task, easing, steps=300, on_step=record)

``drive`` is the loop: eased target into the task, observe, act (deterministic), an optional
``on_action`` hook (noise, logging the pre-step state), step, then ``on_step`` (bookkeeping, new
commands for the next step; it returns True to stop). Dataset generation (``swimkit.dataset``) and every
evaluation in the fluid (``swimkit.evaluate``) go through it, so they cannot disagree on the settings.
With ``as_trained`` it steps as training's env does (``SwimDriver`` on ``SwimVecEnv``): it observes
before the eased target goes in, so the policy sees the target of the step before, and the target goes
in scaled to unit length (``set_target_direction``). The gait evaluations (``swimkit.evaluate.assess``,
``gait_rollouts``) were measured that way and keep it; dataset generation and the controller evaluation
observe after, the eased target as it is.

``Teacher.acting(act, run_config)`` is a teacher of any ``act`` (a stroke prior, a learner's policy so
far, a stand-in) under a run config's settings: the evaluations judge those too.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any, Callable, Optional

import numpy as np
import torch

from swimkit.simulate.task import SwimTask, TaskSettings

from .aids import AidConfig, TargetEasing
from .drivers import task_settings_for
from .export import FrozenPolicy

ENDLESS = 2 ** 31 - 1   # an episode limit no rollout reaches: a teacher's rollouts end when the caller says

Act = Callable[[np.ndarray], np.ndarray]
OnAction = Callable[[int, np.ndarray, np.ndarray], np.ndarray]
OnStep = Callable[[int, tuple], Optional[bool]]


class TeacherError(ValueError):
    """A checkpoint that cannot serve as a teacher; the message names the file."""


@dataclasses.dataclass
class Teacher:
    policy: Optional[FrozenPolicy]  # None: a teacher that acts with ``act_fn`` (``Teacher.acting``)
    source: str                     # where it was loaded from (for messages)
    config: Optional[dict[str, Any]] = None   # the run config rolled out with; None: the policy's recorded one
    act_fn: Optional[Act] = None
    net: Optional[torch.nn.Module] = dataclasses.field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.net = None if self.policy is None else self.policy.module().eval()

    @staticmethod
    def load(source: str | Path | bytes, swimmer: Optional[str] = None, name: Optional[str] = None) -> "Teacher":
        """The teacher of a checkpoint; ``swimmer``: refuse a policy trained for another one; ``name``: what
        the messages call it (default the path, or ``<bytes>``)."""
        name = name if name is not None else "<bytes>" if isinstance(source, bytes) else str(source)
        if not isinstance(source, bytes) and not Path(source).exists():
            raise TeacherError(f"{name}: no such gait-policy checkpoint")
        try:
            policy = FrozenPolicy.load(source)
        except Exception as e:  # noqa: BLE001 - torch raises many kinds for a non-checkpoint
            raise TeacherError(f"{name}: not a gait-policy checkpoint ({type(e).__name__}: {e})") from None
        if not (policy.run_config or {}).get("swimmer"):
            raise TeacherError(f"{name}: no swimmer recorded in its run config; it cannot be rolled out")
        teacher = Teacher(policy, name)
        if swimmer is not None and teacher.swimmer != swimmer:
            raise TeacherError(f"{name}: a gait policy of {teacher.swimmer!r}, not of {swimmer!r}")
        return teacher

    @staticmethod
    def acting(act: Act, run_config: dict[str, Any], source: str = "<policy>") -> "Teacher":
        """A teacher that acts with ``act`` (observations (n, obs_dim) -> actions) under ``run_config``'s
        task settings and easing; its ``swimmer`` may be a swimmer YAML or a ``SwimmerSpec`` (a body study)."""
        return Teacher(None, source, dict(run_config), act)

    @property
    def run_config(self) -> dict[str, Any]:
        if self.config is not None:
            return self.config
        return (self.policy.run_config if self.policy is not None else None) or {}

    @property
    def swimmer(self) -> str:
        return str(self.run_config["swimmer"])

    @property
    def speed_range(self) -> Optional[tuple[float, float]]:
        sr = self.run_config.get("speed_range")
        return None if sr is None else (float(sr[0]), float(sr[1]))

    def task_settings(self) -> TaskSettings:
        """The policy's task settings, with episodes that never end on their own."""
        return dataclasses.replace(task_settings_for(self.run_config), max_episode_steps=ENDLESS)

    def make_task(self, n: int, grid: int = 80, hydro: str = "cfd", threads: int = 2, seed: int = 0,
                  swimmer: Any = None) -> SwimTask:
        """``n`` simulations of the policy's swimmer (or ``swimmer``: a spec or YAML of as many joints)."""
        task = SwimTask(n, swimmer if swimmer is not None else self.run_config["swimmer"], hydro=hydro, grid=grid,
                        threads=threads, seed=seed, task=self.task_settings())
        if self.policy is not None and task.obs_dim != self.policy.obs_dim:
            raise TeacherError(f"{self.source}: the policy observes {self.policy.obs_dim} numbers, "
                               f"{task.spec.name}'s task gives {task.obs_dim} (made for another version of the swimmer?)")
        return task

    def make_easing(self, n: int) -> TargetEasing:
        """The target easing the policy trained with (run config ``aids``: slerp on or off, its rate)."""
        aids = self.run_config.get("aids", {})
        return TargetEasing(n, float(aids.get("slerp_alpha", AidConfig.slerp_alpha)), bool(aids.get("slerp", True)))

    @torch.no_grad()
    def act(self, obs: np.ndarray) -> np.ndarray:
        """Deterministic actions (float64) for observations (n, obs_dim)."""
        if self.act_fn is not None:
            return np.asarray(self.act_fn(obs), np.float64)
        return self.net(torch.from_numpy(np.asarray(obs, np.float32))).numpy().astype(np.float64)

    def drive(self, task: SwimTask, easing: TargetEasing, steps: Optional[int] = None,
              on_action: Optional[OnAction] = None, on_step: Optional[OnStep] = None,
              as_trained: bool = False) -> int:
        """Step ``task`` with the policy until ``steps`` steps (None: until ``on_step`` returns True);
        returns the steps taken. Per step t: the eased target goes into the task, the policy acts on the
        observation (taken before the target goes in with ``as_trained``: module docstring),
        ``on_action(t, obs, action)`` may replace the action, the task steps, and ``on_step(t, result)``
        sees the task's ``(obs, reward, terminated, truncated, info)``."""
        t = 0
        while steps is None or t < steps:
            if as_trained:
                obs = task.observe()
                target = easing.step()
                task.target[:] = target / np.linalg.norm(target, axis=1, keepdims=True)
            else:
                task.target[:] = easing.step()
                obs = task.observe()
            action = self.act(obs)
            if on_action is not None:
                action = on_action(t, obs, action)
            result = task.step(action)
            t += 1
            if on_step is not None and on_step(t - 1, result):
                break
        return t
