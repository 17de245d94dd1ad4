"""Built-in open-loop gaits: used by the demo, the validation and the benchmark before any learning."""
from __future__ import annotations

import numpy as np


def traveling_wave(spec, t: float, amplitude: float = 0.6, frequency: float = 1.0, phase_lag: float | None = None) -> np.ndarray:
    """Hinge targets (rad) of a wave running from head to tail: amplitude is a fraction of each
    joint's half range around its centre."""
    n = spec.num_joints
    lag = 2.0 * np.pi / max(n, 1) if phase_lag is None else phase_lag
    lower, upper = np.array(spec.joint_lower), np.array(spec.joint_upper)
    mid, half = 0.5 * (lower + upper), 0.5 * (upper - lower)
    return mid + amplitude * half * np.sin(2.0 * np.pi * frequency * t - lag * np.arange(n))
