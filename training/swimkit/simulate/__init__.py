"""Stage 1: swimmer simulation (C++ core), the gymnasium environment and its pictures.

Takes a swimmer spec (``configs/swimmers/*.yaml``) and per-step actuator targets; hands on the
simulated body and fluid (``Simulation``, ``SimulationBatch``), the thesis task as the gymnasium env
``swimkit/Swim-v0`` (observation, reward) for ``swimkit.gait`` and later ``swimkit.dataset``, and
renders of the vorticity field.
"""
from swimkit.simulate.simulation import SimSettings, Simulation, SimulationBatch, lid_driven_cavity
from swimkit.simulate.swimmer_config import SwimmerConfigError, SwimmerSpec, available_swimmers, load_swimmer

__all__ = [
    "SimSettings", "Simulation", "SimulationBatch", "lid_driven_cavity",
    "SwimmerConfigError", "SwimmerSpec", "available_swimmers", "load_swimmer",
]

from swimkit.simulate.env import SwimEnv, SwimVecEnv  # noqa: E402
from swimkit.simulate.task import SwimTask, TaskSettings  # noqa: E402

__all__ += ["SwimEnv", "SwimVecEnv", "SwimTask", "TaskSettings"]

import gymnasium as _gym  # noqa: E402

if "swimkit/Swim-v0" not in _gym.registry:
    _gym.register(id="swimkit/Swim-v0", entry_point="swimkit.simulate.env:SwimEnv", max_episode_steps=None)
