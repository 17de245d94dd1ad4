"""What a motion dataset holds, and reading and writing its shards and manifest safely.

A dataset is a folder:

    manifest.json        schema, producing command, the policy's hash, per-shard hashes and counts,
                         summary statistics (rebuilt from the shards after every shard)
    shard-00000.npz ...  one ``.npz`` per shard, written under a temporary name and renamed into place,
                         so a file with a shard's name is always complete

The manifest says whether every shard the settings ask for is there (``complete``); ``load_dataset``
refuses a dataset that is not, unless asked (``allow_incomplete``, the commands' ``--allow-incomplete``).

Per-frame columns (``FRAME_COLUMNS``) are named after ``swimkit.layouts``: frame ``t`` holds the body's
contract state ``s_t`` (``layouts.body_state_layout``), the command and the action taken from it, and the
reward of the step ``t -> t+1``. Frames of one ``chain`` are consecutive control steps; a new chain starts
wherever an episode was discarded (the body restarts from a random state there). Per-episode columns
(``episode_columns``) record every episode, kept or not, and why.

A dataset of a speed-conditioned gait policy (its run config has ``speed_range``) also holds the desired
speed the policy observed: per frame (``desired_speed``, constant within an episode) and per episode
(``ep_desired_speed``); the manifest's schema states the range (``speed_range``, null without). Schema
version 1 (before the speed input) reads as a dataset without desired speed.

Episode kinds (``EPISODE_KINDS``, ``DatasetSettings.episode_mix``): a *classic* episode (the thesis')
holds one command; a *game* episode a new goal direction (and desired speed) every 0.5-3 s, a *school*
episode a smoothly wandering one, changing every step; neither resets the fluid within the episode. The
per-frame ``target_direction`` and ``desired_speed`` carry the command in force at each frame. Per
episode, ``ep_target_angle``, ``ep_relative_angle`` and ``ep_desired_speed`` are the episode's *first*
command (a school episode starts at the heading: relative angle 0); ``ep_speed_toward_target`` is the
mean over its steps of the velocity along the goal in force; ``ep_reward_rate`` of a game episode is
the mean of the slopes over its commands, weighted by their lengths. A dataset with kinds other than
classic has the column ``ep_kind`` (index into ``EPISODE_KINDS``) and its manifest's schema lists the
kinds (``episode_kinds``); without, every episode is classic and the shards are what they always were.

A dataset of a stroke-generator gait policy (run config ``action_space = "stroke_generator"``) also holds,
per frame, the generator's state the policy observed (``stroke_generator``, ``layouts.stroke_generator_layout``)
and the policy's action, the modulation (``stroke_modulation``); ``joint_targets`` holds the joints' actions
the generator made of it. The manifest's schema states the generator's joint groups
(``stroke_generator_groups``, absent without).

Root velocities in ``state`` are step-consistent (``root_step_velocity``): the root-frame velocity that
``root_integrate`` (the runtime's integrator, runtime_cpp/src/kinematics.h) turns from pose ``t-1`` into
pose ``t``; the simulator's instantaneous value is kept in ``sim_root_velocity``. A controller trained on
``state`` and integrated by the runtime thus retraces the dataset's root path.

Shards are written with fixed zip timestamps, so equal content gives equal bytes (``shard_bytes``).
"""
from __future__ import annotations

import hashlib
import io
import json
import os
import re
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Sequence, Tuple

import numpy as np

from swimkit import layouts as L

SCHEMA = "swimkit.motion_dataset"
SCHEMA_VERSION = 2
READABLE_VERSIONS = (1, 2)               # version 1: no speed_range key, never a desired-speed column
MANIFEST = "manifest.json"
SHARD_PREFIX, SHARD_SUFFIX = "shard-", ".npz"

# -- per-frame columns --------------------------------------------------------------------------------
STATE = "state"                          # contract state, body_state_layout (root velocities step-consistent)
TARGET = L.TARGET_DIRECTION              # commanded goal direction, unit vector, root frame (the DD control)
POLICY_TARGET = "policy_target"          # the eased direction the gait policy observed, root frame
ACTION = L.JOINT_TARGETS                 # gait policy action (action_layout), in [0, 1]
ROOT_POSE = "root_pose"                  # ROOT_POSE_LAYOUT: world x, y, heading
LINKS = "link_transforms"                # (links, 3): world x, y, angle of every link frame
SIM_ROOT_VELOCITY = "sim_root_velocity"  # the simulator's instantaneous root (vx, vy, w), root frame
REWARD = "reward"
EPISODE = "episode"                      # episode id, unique within the dataset
CHAIN = "chain"                          # chain id, unique within the dataset
STEP = "step"                            # control step within the episode
DESIRED_SPEED = L.DESIRED_SPEED          # m/s the policy was asked to swim at (speed-conditioned policies)
STROKE_GENERATOR = L.STROKE_GENERATOR    # a stroke-generator policy's generator state (stroke_generator_layout)
STROKE_MODULATION = L.STROKE_MODULATION  # and its action, the modulation (stroke_modulation_layout)

ROOT_POSE_LAYOUT = L.Layout.of(("x", 1), ("y", 1), ("heading", 1))

# -- per-episode columns ------------------------------------------------------------------------------
EP_ID, EP_CHAIN, EP_SEED, EP_TARGET_ANGLE, EP_RELATIVE_ANGLE = (
    "ep_id", "ep_chain", "ep_seed", "ep_target_angle", "ep_relative_angle")
EP_LENGTH, EP_KEPT, EP_REASON, EP_MEAN_REWARD, EP_REWARD_RATE, EP_SPEED = (
    "ep_length", "ep_kept", "ep_reason", "ep_mean_reward", "ep_reward_rate", "ep_speed_toward_target")
EP_DESIRED_SPEED = "ep_desired_speed"
EP_KIND = "ep_kind"                      # index into EPISODE_KINDS (datasets with kinds other than classic)
# What an episode asks of the policy (module docstring); ep_kind holds the index into this tuple.
EPISODE_KINDS = ("classic", "game", "school")
# Why an episode was (not) kept; ep_reason holds the index into this tuple.
REASONS = ("kept", "below_running_average", "diverged", "shard_full")
# The outcomes the discard rule decided (divergences and a shard's cut-off were not judged).
JUDGED_REASONS = ("kept", "below_running_average")


def judged(episodes: Mapping[str, np.ndarray]) -> np.ndarray:
    """Mask of the episodes the discard rule decided."""
    return np.isin(episodes[EP_REASON], [REASONS.index(r) for r in JUDGED_REASONS])


def frame_columns(spec: Any, speed: bool = False, generator: int = 0) -> Dict[str, tuple]:
    """Column name -> (trailing shape, dtype) of every per-frame array for swimmer ``spec``; ``speed``:
    a speed-conditioned policy's dataset (with the desired-speed column); ``generator``: the joint groups
    of a stroke-generator policy's generator (its state and modulation columns; 0: none)."""
    n = spec.num_joints
    cols = {STATE: ((L.body_state_layout(n).total,), "float32"), TARGET: ((2,), "float32"),
            POLICY_TARGET: ((2,), "float32"), ACTION: ((L.action_layout(n).total,), "float32"),
            ROOT_POSE: ((ROOT_POSE_LAYOUT.total,), "float64"), LINKS: ((n + 1, 3), "float32"),
            SIM_ROOT_VELOCITY: ((3,), "float32"), REWARD: ((), "float32"), EPISODE: ((), "int64"),
            CHAIN: ((), "int64"), STEP: ((), "int32")}
    if speed:
        cols[DESIRED_SPEED] = ((), "float32")
    if generator:
        cols[STROKE_GENERATOR] = ((L.stroke_generator_layout(generator).total,), "float32")
        cols[STROKE_MODULATION] = ((L.stroke_modulation_layout(generator).total,), "float32")
    return cols


EPISODE_COLUMNS = {EP_ID: "int64", EP_CHAIN: "int64", EP_SEED: "int64", EP_TARGET_ANGLE: "float64",
                   EP_RELATIVE_ANGLE: "float64", EP_LENGTH: "int32", EP_KEPT: "bool", EP_REASON: "int8",
                   EP_MEAN_REWARD: "float64", EP_REWARD_RATE: "float64", EP_SPEED: "float64"}


def episode_columns(speed: bool = False, kinds: bool = False) -> Dict[str, str]:
    """Column name -> dtype of every per-episode array (``speed`` as for ``frame_columns``; ``kinds``: a
    dataset with episode kinds other than classic, with ``ep_kind``)."""
    return {**EPISODE_COLUMNS, **({EP_DESIRED_SPEED: "float64"} if speed else {}),
            **({EP_KIND: "int8"} if kinds else {})}


def episode_kind(episodes: Mapping[str, np.ndarray]) -> np.ndarray:
    """Each episode's index into ``EPISODE_KINDS`` (all classic without an ``ep_kind`` column)."""
    k = episodes.get(EP_KIND)
    return np.zeros(episodes[EP_ID].size, np.int8) if k is None else k


class DatasetError(ValueError):
    """A dataset folder, shard or manifest that cannot be used; the message names the file."""


def schema_description(spec: Any, speed_range: Sequence[float] | None = None,
                       version: int = SCHEMA_VERSION, kinds: bool = False, generator: int = 0) -> Dict[str, Any]:
    """What the manifest states about the layout; two datasets with equal descriptions can be mixed.
    ``speed_range``: the (low, high) m/s of a speed-conditioned policy, None without; ``version``: the
    description an older swimkit wrote (version 1 knows no speed range); ``kinds``: episodes of kinds
    other than classic (``episode_kinds`` listed, absent without); ``generator``: a stroke-generator
    policy's joint groups (``stroke_generator_groups``, absent without)."""
    n = spec.num_joints
    speed = speed_range is not None
    if speed and version < 2:
        raise ValueError(f"schema version {version} has no desired speed")
    desc = {"schema": SCHEMA, "version": version, "swimmer": spec.name, "joints": n,
            "state_layout": L.body_state_layout(n).to_metadata(),
            "action_layout": L.action_layout(n).to_metadata(),
            "root_pose_layout": ROOT_POSE_LAYOUT.to_metadata(),
            "frame_columns": {k: {"shape": list(s), "dtype": d}
                              for k, (s, d) in frame_columns(spec, speed, generator).items()},
            "episode_columns": episode_columns(speed, kinds), "reasons": list(REASONS)}
    if version >= 2:
        desc["speed_range"] = [float(v) for v in speed_range] if speed else None
    if kinds:
        desc["episode_kinds"] = list(EPISODE_KINDS)
    if generator:
        desc["stroke_generator_groups"] = int(generator)
    return desc


def generator_groups_of(manifest: Mapping[str, Any]) -> int:
    """The joint groups of the stroke generator a dataset's policy acted through (0: none)."""
    return int(manifest["schema"].get("stroke_generator_groups", 0))


def as_speed_range(value: Sequence[float] | None) -> Tuple[float, float] | None:
    """A stored ``speed_range`` (a gait run config's, a manifest's) as (low, high) m/s; None stays None."""
    return None if value is None else (float(value[0]), float(value[1]))


def speed_range_of(manifest: Mapping[str, Any]) -> Tuple[float, float] | None:
    """The (low, high) m/s desired-speed range a dataset was made over; None: not speed-conditioned."""
    return as_speed_range(manifest["schema"].get("speed_range"))


# -- step-consistent root velocity (the inverse of runtime_cpp's root_integrate) ---------------------
def root_step_velocity(pose0: np.ndarray, pose1: np.ndarray, dt: float) -> np.ndarray:
    """(..., 3) root-frame (vx, vy, w) that carries pose0 to pose1 (x, y, heading) in one step of dt
    under midpoint integration: heading += w dt; position += R(heading0 + w dt / 2) v dt."""
    P = ROOT_POSE_LAYOUT
    dh = np.angle(np.exp(1j * (P.get(pose1, "heading") - P.get(pose0, "heading"))))[..., 0]
    mid = P.get(pose0, "heading")[..., 0] + 0.5 * dh
    dx = (P.get(pose1, "x") - P.get(pose0, "x"))[..., 0]
    dy = (P.get(pose1, "y") - P.get(pose0, "y"))[..., 0]
    c, s = np.cos(mid), np.sin(mid)
    return np.stack([(c * dx + s * dy) / dt, (-s * dx + c * dy) / dt, dh / dt], axis=-1)


# -- shards -------------------------------------------------------------------------------------------
_ZIP_TIME = (2020, 1, 1, 0, 0, 0)


def shard_name(index: int) -> str:
    return f"{SHARD_PREFIX}{index:05d}{SHARD_SUFFIX}"


_SHARD_NAME = re.compile(re.escape(SHARD_PREFIX) + r"[0-9]{5,}" + re.escape(SHARD_SUFFIX))


def written_here(name: str) -> bool:
    """Whether a dataset folder's stage writes a file of this name (a shard or the manifest): the
    temporary files of those writes are the ones a resumed run removes."""
    return name == MANIFEST or _SHARD_NAME.fullmatch(name) is not None


def shard_bytes(arrays: Mapping[str, np.ndarray]) -> bytes:
    """An ``.npz`` (readable by ``numpy.load``) whose bytes depend only on the arrays: entries sorted,
    timestamps fixed. numpy's own ``savez`` stamps the current time into every entry."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for name in sorted(arrays):
            info = zipfile.ZipInfo(name + ".npy", date_time=_ZIP_TIME)
            info.compress_type = zipfile.ZIP_DEFLATED
            arr = io.BytesIO()
            np.lib.format.write_array(arr, np.ascontiguousarray(arrays[name]), allow_pickle=False)
            z.writestr(info, arr.getvalue())
    return buf.getvalue()


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def file_sha256(path: Path) -> str:
    return sha256(Path(path).read_bytes())


def read_shard(path: Path, spec: Any, speed: bool = False, kinds: bool = False,
               generator: int = 0) -> Dict[str, np.ndarray]:
    """Every column of one shard, checked against the swimmer's schema (with the desired-speed columns
    when ``speed``, ``ep_kind`` when ``kinds``); DatasetError naming the file."""
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except FileNotFoundError:
        raise DatasetError(f"{path}: shard missing") from None
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as e:
        raise DatasetError(f"{path}: not a readable shard (truncated or corrupt?): {e}") from None
    check_columns(arrays, path, spec, speed, kinds, generator)
    return arrays


def check_columns(arrays: Mapping[str, np.ndarray], path: Path, spec: Any, speed: bool = False,
                  kinds: bool = False, generator: int = 0) -> None:
    """DatasetError (naming ``path``) unless a shard's arrays hold every column of the schema."""
    frames = None
    for name, (shape, dtype) in frame_columns(spec, speed, generator).items():
        a = arrays.get(name)
        if a is None:
            raise DatasetError(f"{path}: no column {name!r} (another schema?)")
        if a.shape[1:] != tuple(shape) or a.dtype != np.dtype(dtype):
            raise DatasetError(f"{path}: column {name!r} is {a.dtype}{list(a.shape[1:])}, the schema of "
                               f"{spec.name} says {dtype}{list(shape)} (another swimmer or schema?)")
        if frames is None:
            frames = a.shape[0]
        elif a.shape[0] != frames:
            raise DatasetError(f"{path}: column {name!r} has {a.shape[0]} rows, others {frames}")
    for name, dtype in episode_columns(speed, kinds).items():
        a = arrays.get(name)
        if a is None or a.ndim != 1 or a.dtype != np.dtype(dtype):
            raise DatasetError(f"{path}: episode column {name!r} missing or not {dtype}")
    if not np.all(np.isfinite(arrays[STATE])):
        raise DatasetError(f"{path}: non-finite states")


@dataclass
class Dataset:
    """A whole dataset in memory: the manifest and every column concatenated over the shards."""
    folder: Path
    manifest: Dict[str, Any]
    frames: Dict[str, np.ndarray]
    episodes: Dict[str, np.ndarray]

    @property
    def speed_range(self) -> Tuple[float, float] | None:
        """(low, high) m/s of the desired speeds, None when the policy had no speed input."""
        return speed_range_of(self.manifest)

    @property
    def num_frames(self) -> int:
        return int(self.frames[STATE].shape[0])

    def chains(self) -> List[np.ndarray]:
        """Frame indices of each chain, in time order."""
        c = self.frames[CHAIN]
        cut = np.nonzero(np.diff(c))[0] + 1
        return [idx for idx in np.split(np.arange(c.size), cut) if idx.size]


def read_manifest(folder: Path) -> Dict[str, Any]:
    path = Path(folder) / MANIFEST
    try:
        m = json.loads(path.read_text())
    except FileNotFoundError:
        raise DatasetError(f"{path}: no manifest (not a dataset folder, or no shard finished yet)") from None
    except json.JSONDecodeError as e:
        raise DatasetError(f"{path}: not JSON: {e}") from None
    if m.get("schema", {}).get("schema") != SCHEMA:
        raise DatasetError(f"{path}: not a {SCHEMA} manifest")
    if m["schema"].get("version") not in READABLE_VERSIONS:
        raise DatasetError(f"{path}: schema version {m['schema'].get('version')}, this swimkit reads "
                           f"{', '.join(map(str, READABLE_VERSIONS))}")
    return m


def shard_count(manifest: Mapping[str, Any]) -> Tuple[int, int | None]:
    """(shards present, shards its settings ask for; None where the manifest states no settings)."""
    present = len(manifest.get("shards", []))
    st = manifest.get("settings", {})
    try:
        wanted = -(-int(st["frames"]) // int(st["shard_frames"]))
    except (KeyError, TypeError, ValueError, ZeroDivisionError):
        wanted = None
    return present, wanted


def check_complete(folder: Path, manifest: Mapping[str, Any]) -> None:
    """DatasetError naming the folder, and how many shards are missing, unless the manifest says the
    dataset is complete (a manifest without the key predates it: complete)."""
    if manifest.get("complete", True):
        return
    present, wanted = shard_count(manifest)
    missing = (f"{wanted - present} of its {wanted} shards are missing" if wanted is not None
               else f"it holds {present} shards, not all its settings ask for")
    raise DatasetError(f"{folder}: an incomplete dataset ({missing}: a make-dataset run stopped early); run "
                       f"the same make-dataset command again to finish it, or pass --allow-incomplete to use "
                       f"the {present} shards there")


def load_dataset(folder: str | Path, swimmer: str | None = None, allow_incomplete: bool = False) -> Dataset:
    """Read a dataset folder; ``swimmer`` (if given) must be the one it was made for. A dataset whose
    manifest is not ``complete`` is refused (``check_complete``) unless ``allow_incomplete``."""
    from swimkit.simulate.swimmer_config import load_swimmer
    folder = Path(folder)
    m = read_manifest(folder)
    name = m["schema"]["swimmer"]
    if swimmer is not None and swimmer != name:
        raise DatasetError(f"{folder / MANIFEST}: a dataset of {name!r}, not of {swimmer!r}")
    if not allow_incomplete:
        check_complete(folder, m)
    spec = load_swimmer(name)
    speed_range = speed_range_of(m)
    kinds = "episode_kinds" in m["schema"]
    generator = generator_groups_of(m)
    if m["schema"] != schema_description(spec, speed_range, m["schema"]["version"], kinds, generator):
        raise DatasetError(f"{folder / MANIFEST}: its schema differs from {name}'s current one (swimmer config "
                           f"or swimkit changed since); regenerate the dataset")
    shards = m.get("shards", [])
    if not shards:
        raise DatasetError(f"{folder / MANIFEST}: the dataset is empty (no shard)")
    parts = []
    for sh in shards:
        p = folder / sh["file"]
        data = p.read_bytes() if p.is_file() else None
        if data is None:
            raise DatasetError(f"{p}: shard listed in the manifest is missing")
        if sha256(data) != sh["sha256"]:
            raise DatasetError(f"{p}: content differs from the manifest's hash (changed or truncated)")
        parts.append(read_shard(p, spec, speed_range is not None, kinds, generator))
    frames = {k: np.concatenate([p[k] for p in parts]) for k in frame_columns(spec, speed_range is not None, generator)}
    episodes = {k: np.concatenate([p[k] for p in parts]) for k in episode_columns(speed_range is not None, kinds)}
    if frames[STATE].shape[0] == 0:
        raise DatasetError(f"{folder}: the dataset has no kept frame")
    return Dataset(folder, m, frames, episodes)


def summarize(parts: Iterable[Mapping[str, np.ndarray]], dt: float) -> Dict[str, Any]:
    """Summary statistics of shards for the manifest: frame and episode counts, discards per reason,
    and the distributions of speed toward the target and of relative target angle; with episode kinds
    (``ep_kind``), the counts per kind too (``by_kind``)."""
    parts = list(parts)
    ep = {k: np.concatenate([p[k] for p in parts]) if parts else np.zeros(0, EPISODE_COLUMNS[k])
          for k in EPISODE_COLUMNS}
    kept = ep[EP_KEPT]
    frames_kept = int(sum(p[STATE].shape[0] for p in parts))
    frames_discarded = int(ep[EP_LENGTH][~kept].sum())
    reasons = {r: int(np.sum(ep[EP_REASON] == i)) for i, r in enumerate(REASONS)}
    speed_edges = np.linspace(-0.2, 0.8, 21)
    angle_edges = np.linspace(-180, 180, 17)
    sp = ep[EP_SPEED][kept]
    ang = np.degrees(ep[EP_RELATIVE_ANGLE][kept])
    out = {"frames_kept": frames_kept, "frames_discarded": frames_discarded,
            "episodes": int(kept.size), "episodes_kept": int(kept.sum()), "episodes_by_reason": reasons,
            "seconds_kept": round(frames_kept * dt, 2),
            "speed_toward_target_m_s": {"mean": float(sp.mean()) if sp.size else None,
                                        "histogram_edges": speed_edges.round(3).tolist(),
                                        "histogram": np.histogram(sp, speed_edges)[0].tolist()},
            "relative_target_angle_deg": {"histogram_edges": angle_edges.tolist(),
                                          "histogram": np.histogram(ang, angle_edges)[0].tolist()}}
    if parts and all(EP_KIND in p for p in parts):
        ep[EP_KIND] = np.concatenate([p[EP_KIND] for p in parts])
        out["episodes_by_kind"] = by_kind(ep)
    return out


def by_kind(episodes: Mapping[str, np.ndarray]) -> Dict[str, Dict[str, int]]:
    """Per episode kind: episodes, those kept, and their frames kept and discarded (a discarded
    episode's frames: every frame it ran, whatever the reason)."""
    kind, kept, length = episode_kind(episodes), episodes[EP_KEPT], episodes[EP_LENGTH]
    out = {}
    for i, name in enumerate(EPISODE_KINDS):
        sel = kind == i
        out[name] = {"episodes": int(sel.sum()), "episodes_kept": int((sel & kept).sum()),
                     "frames_kept": int(length[sel & kept].sum()), "frames_discarded": int(length[sel & ~kept].sum())}
    return out
