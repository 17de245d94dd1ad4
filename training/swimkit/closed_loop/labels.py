"""The motion dataset as the expert of closed-loop training: the nearest recorded frame gives the label.

Takes a motion dataset (``swimkit.dataset.schema.Dataset``) and the states a controller visited with the
controls it was given; hands on each visited state's label, the next state the data supports:

    label = mean over the k nearest frames i of  x[i + 1] + keep * (s - x[i])

where the ``x[i]`` are the ``neighbours`` recorded frames nearest to (s, u) in state and control, each
entry divided by its standard deviation over the dataset, the state's entries weighted by
``state_weights`` (default 1; 0 leaves an entry out of the search) and the control's by ``control_weight`` (the command decides which frames are candidates, as the desired trajectory leads
the search baseline, ``swimkit.distil.search``). ``keep = 0`` sends the controller onto the data's next
frame in one step; ``keep = 1`` only gives it the data's step from where it is, so a drift is never
corrected; between, the offset from the data decays by ``keep`` every step, as an inertialized jump to
the matched clip would (``keep_for``: from a half-life). Averaging k matches keeps consecutive labels
from jumping between clips of other phases. Frames without a successor in their chain are never matched,
nor, where ``eligible`` is given, frames it marks False (a controller that needs more of a frame than its
state: the motion-matching one its trajectories and phases, ``closed_loop.mm_dagger``).

With ``replay`` > 1 the states are one run's, in order, and the expert is the search baseline: it
searches at every ``replay``-th step and plays its matches on between, so step t's frames are the last
search's advanced by the steps since it (a fresh search where one would leave the matchable frames).
A body that lingers in the data's slowest stretch is then labelled with how that stretch goes on, not
with the stretch again.
"""
from __future__ import annotations

from typing import Optional

import numpy as np
from scipy.spatial import cKDTree

from swimkit.dataset import schema as DS
from swimkit.distil.direct import dataset_controls

STD_FLOOR = 1e-6


class DatasetExpert:
    """Nearest-frame labels from ``ds`` (see the module docstring)."""

    def __init__(self, ds: DS.Dataset, control_weight: float = 2.0, neighbours: int = 4,
                 eligible: Optional[np.ndarray] = None, state_weights: Optional[np.ndarray] = None):
        if not control_weight > 0:
            raise ValueError(f"--control-weight: must be > 0, got {control_weight}")
        if neighbours < 1:
            raise ValueError(f"--neighbours: must be at least 1, got {neighbours}")
        self.neighbours = neighbours
        self.states = np.asarray(ds.frames[DS.STATE], np.float64)
        controls = np.asarray(dataset_controls(ds), np.float64)
        self.index = np.concatenate([c[:-1] for c in ds.chains() if c.size > 1])
        if eligible is not None:
            self.index = self.index[np.asarray(eligible, bool)[self.index]]
        self.matchable = np.zeros(len(self.states) + 1, bool)   # one past the end: never matchable
        self.matchable[self.index] = True
        if self.index.size == 0:
            raise DS.DatasetError(f"{ds.folder}: no chain of two frames or more (eligible ones) to label from")
        x = np.concatenate([self.states, controls], axis=1)
        self.mean = x.mean(0)
        self.scale = np.ones(x.shape[1])
        if state_weights is not None:
            w = np.asarray(state_weights, np.float64)
            if w.shape != (self.states.shape[1],) or not np.all(w >= 0):
                raise ValueError(f"state_weights: one weight >= 0 per state entry ({self.states.shape[1]}), got {w}")
            self.scale[:self.states.shape[1]] = w
        self.scale[self.states.shape[1]:] = control_weight
        self.scale /= np.maximum(x.std(0), STD_FLOOR)
        self.frame_features = (x - self.mean) * self.scale
        self.tree = cKDTree(self.frame_features[self.index])

    def features(self, states: np.ndarray, controls: np.ndarray) -> np.ndarray:
        return (np.concatenate([states, controls], axis=1) - self.mean) * self.scale

    def match(self, features: np.ndarray) -> np.ndarray:
        """The nearest matchable frames (N, k) to visited ``features`` (N, F)."""
        return self.index[self.tree.query(features, k=self.neighbours)[1].reshape(len(features), -1)]

    def label(self, states: np.ndarray, controls: np.ndarray, keep: float | np.ndarray, replay: int = 1
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(labels (N, S), distances to the first match (N,) in feature units, matched frames (N, k)) of
        visited ``states`` (N, S) under ``controls`` (N, C, the dataset's control layout); ``keep`` is one
        share for every entry or one per state entry; ``replay``: a search every that many steps of one
        run (module docstring)."""
        keep = np.asarray(keep, np.float64)
        if not np.all((keep >= 0) & (keep <= 1)):
            raise ValueError(f"keep: must be within [0, 1], got {keep}")
        if replay < 1:
            raise ValueError(f"replay: must be at least 1 step, got {replay}")
        f = self.features(states, controls)
        if replay == 1:
            i = self.match(f)
        else:
            i = np.empty((len(states), self.neighbours), int)
            for t in range(len(states)):
                if t % replay and self.matchable[i[t - 1] + 1].all():
                    i[t] = i[t - 1] + 1
                else:
                    i[t:t + 1] = self.match(f[t:t + 1])
        labels = (self.states[i + 1] + keep * (states[:, None] - self.states[i])).mean(1)
        return labels, np.linalg.norm(f - self.frame_features[i[:, 0]], axis=1), i


def keep_for(half_life_s: float, dt: float) -> float:
    """The per-step share of the offset from the data kept when it halves every ``half_life_s`` (0: none)."""
    if half_life_s < 0:
        raise ValueError(f"--half-life-s: must be >= 0, got {half_life_s}")
    return 0.0 if half_life_s == 0 else 0.5 ** (dt / half_life_s)
