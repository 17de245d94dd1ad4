"""Classic motion matching by search, the evaluation's baseline: what game engines do without a network.

Takes a motion dataset and hands on ``SearchMatcher``, which plays the dataset's frames: every
``every`` frames (and whenever the clip being played ends) it searches all frames for the one whose
features are nearest to a query and jumps there, otherwise it plays on to the next frame of the
chain. The root is integrated from the played frame's step-consistent velocities exactly as the
runtime integrates a controller's (``root_integrate``), so the baseline and the networks are compared
on the same data and the same kinematics.

Features (each group divided by its standard deviation, then weighted): the frame's future trajectory
against the query's desired trajectory, its past trajectory against the played root's own history, and
its joint angles and velocities against the frame being played (pose continuity). A best match within
``every`` frames of the frame playing keeps it playing (no jump back into the same clip).

Also here, the designer trajectories of ``runtime_cpp`` in Python (``route_trajectory``,
``path_target``), so the baseline is steered with what the runtime gives a motion-matching network.
"""
from __future__ import annotations

import math
from typing import Callable, List, Optional, Sequence, Tuple

import numpy as np

from swimkit import layouts as L
from swimkit.dataset import schema as DS

from . import mm as M

WEIGHTS = {"future": 2.0, "past": 0.5, "pose": 0.5}   # the desired trajectory leads the search


def root_integrate(pose: np.ndarray, v: np.ndarray, w: float, dt: float) -> np.ndarray:
    """runtime_cpp's kinematics.h: heading += w dt, position += R(heading + w dt / 2) v dt."""
    mid = pose[2] + 0.5 * w * dt
    c, s = math.cos(mid), math.sin(mid)
    h = math.atan2(math.sin(pose[2] + w * dt), math.cos(pose[2] + w * dt))
    return np.array([pose[0] + (c * v[0] - s * v[1]) * dt, pose[1] + (s * v[0] + c * v[1]) * dt, h])


def route_trajectory(pose: np.ndarray, route: np.ndarray, speed: float, times: Sequence[float]) -> np.ndarray:
    """runtime_cpp's ``route_trajectory``: (4 × len(times)) samples of the route walked at ``speed``
    from the root, in its frame; resting on the last point beyond it; straight ahead without a route."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    pts = np.concatenate([pose[None, :2], np.asarray(route, float).reshape(-1, 2)])
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    out = np.zeros((len(times), 4))
    for k, t in enumerate(times):
        want = speed * t
        if len(pts) == 1:
            p, d, v = pose[:2] + want * np.array([c, s]), np.array([c, s]), speed
        elif want >= arc[-1]:
            p, d, v = pts[-1], np.zeros(2), 0.0
        else:
            j = int(np.searchsorted(arc, want, side="right"))
            j = min(max(j, 1), len(pts) - 1)
            while j < len(pts) - 1 and seg[j - 1] <= 1e-6:
                j += 1
            u = (want - arc[j - 1]) / max(seg[j - 1], 1e-9)
            p = pts[j - 1] + u * (pts[j] - pts[j - 1])
            d, v = (pts[j] - pts[j - 1]) / max(seg[j - 1], 1e-9), speed
        r = p - pose[:2]
        out[k] = [c * r[0] + s * r[1], -s * r[0] + c * r[1], v * (c * d[0] + s * d[1]), v * (-s * d[0] + c * d[1])]
    return out.reshape(-1)


def path_target(path: np.ndarray, nxt: int, xy: np.ndarray, reach: float) -> int:
    """runtime_cpp's waypoint advance (no loop): the index of the waypoint to head for."""
    while nxt + 1 < len(path) and np.linalg.norm(path[nxt] - xy) <= reach:
        nxt += 1
    return nxt


class SearchMatcher:
    """Nearest-neighbour motion matching over a dataset's frames (module docstring)."""

    def __init__(self, ds: DS.Dataset, every: int = 6, past_times: Sequence[float] = M.PAST_TIMES,
                 future_times: Sequence[float] = M.FUTURE_TIMES):
        from scipy.spatial import cKDTree
        n = int(ds.manifest["schema"]["joints"])
        self.dt = float(ds.manifest["control_dt"])
        self.S = L.body_state_layout(n)
        self.every, self.past_times, self.future_times = every, tuple(past_times), tuple(future_times)
        self.nominal_speed = max(float(ds.manifest["summary"]["speed_toward_target_m_s"]["mean"] or 0.0), 0.05)
        traj = M.trajectory_features(ds, past_times, future_times, self.nominal_speed)
        chain = ds.frames[DS.CHAIN]
        ok = traj["valid"].copy()
        ok[:-1] &= chain[1:] == chain[:-1]
        ok[-1] = False
        # a match must be able to play until the next search: the next `every` frames qualify too
        playable = np.convolve(ok.astype(int), np.ones(every, int), "full")[every - 1: every - 1 + ok.size] == every
        self.frames = np.nonzero(playable)[0]
        self.ok, self.chain = ok, chain
        self.states = ds.frames[DS.STATE].astype(np.float64)
        pose = np.concatenate([self.S.get(self.states, L.JOINT_ANGLES), self.S.get(self.states, L.JOINT_VELOCITIES)], 1)
        groups = {"future": traj["future"], "past": traj["past"], "pose": pose}
        self.scale = {k: WEIGHTS[k] / (v[ok].std() + 1e-9) for k, v in groups.items()}
        feats = np.concatenate([groups[k][self.frames] * self.scale[k] for k in ("future", "past", "pose")], 1)
        self.tree = cKDTree(feats)

    def _query(self, desired: np.ndarray, past: np.ndarray, frame: int) -> int:
        pose = np.concatenate([self.S.get(self.states[frame], L.JOINT_ANGLES),
                               self.S.get(self.states[frame], L.JOINT_VELOCITIES)])
        q = np.concatenate([desired * self.scale["future"], past * self.scale["past"], pose * self.scale["pose"]])
        return int(self.frames[self.tree.query(q)[1]])

    def _past(self, history: List[Tuple[np.ndarray, np.ndarray]], pose: np.ndarray) -> np.ndarray:
        """The root's own past trajectory, as the runtime records it (world x, y, vx, vy per tick)."""
        c, s = math.cos(pose[2]), math.sin(pose[2])
        out = []
        for t in self.past_times:
            back = min(len(history) - 1, int(round(-t / self.dt)))
            xy, v = history[-1 - back]
            r = xy - pose[:2]
            out += [c * r[0] + s * r[1], -s * r[0] + c * r[1], c * v[0] + s * v[1], -s * v[0] + c * v[1]]
        return np.array(out)

    def run(self, desired: Callable[[np.ndarray], np.ndarray], frames: int,
            pose0: Optional[np.ndarray] = None) -> np.ndarray:
        """Root poses (frames + 1, 3) played from ``pose0`` (default the origin facing +x), with
        ``desired(pose)`` giving the desired trajectory (4 × future samples, root frame) each frame."""
        pose = np.zeros(3) if pose0 is None else np.asarray(pose0, float).copy()
        start = self.states[self.frames].mean(0)
        frame = int(self.frames[np.argmin(((self.states[self.frames] - start) / (self.states.std(0) + 1e-9)) ** 2 @
                                          np.ones(self.states.shape[1]))])
        history = [(pose[:2].copy(), np.zeros(2))]
        out = np.zeros((frames + 1, 3))
        out[0] = pose
        for t in range(frames):
            if t % self.every == 0 or not self.ok[frame]:
                best = self._query(desired(pose), self._past(history, pose), frame)
                # a match next to the frame playing is that frame: play on instead of jumping back
                near = self.ok[frame] and self.chain[best] == self.chain[frame] and abs(best - frame) <= self.every
                frame = frame if near else best
            frame += 1
            st = self.states[frame]
            v = self.S.get(st, L.ROOT_LINEAR_VELOCITY)
            pose = root_integrate(pose, v, float(self.S.get(st, L.ROOT_ANGULAR_VELOCITY)[0]), self.dt)
            c, s = math.cos(pose[2]), math.sin(pose[2])
            history.append((pose[:2].copy(), np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])))
            history = history[-64:]
            out[t + 1] = pose
        return out
