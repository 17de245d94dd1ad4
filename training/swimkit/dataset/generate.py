"""Motion-dataset generation (thesis §3.2.1): a gait policy rolled out in the fluid, in shards.

Takes ``DatasetSettings`` (swimmer, gait-policy checkpoint, water model, frame count, sampling ranges)
and an output folder; hands on the shards and manifest described in ``swimkit.dataset.schema``.

Per shard, ``DatasetSettings.sims`` simulations run as one C++ batch. Each runs a chain of episodes:
    - an episode draws its length uniformly in [min_episode_s, max_episode_s] and its goal direction
      uniformly within ±target_range_deg of the current heading; the policy sees the goal eased in by
      the slerp it was trained with (``swimkit.gait.teacher.Teacher``, whose loop steps the shard);
    - a speed-conditioned policy (run config ``speed_range``) is also asked for a desired speed,
      uniform in its trained range, drawn per episode after the episode's other draws;
    - the next episode starts from the body state the last one left, with the fluid reset; the gait
      clock keeps running across the chain (its step count, and with a speed input its summed phase), as
      does a stroke-generator policy's generator (its phase travels in the body state);
    - an episode whose mean reward and reward increase rate (slope of a line fitted to its rewards) are
      both below the running averages of the shard's earlier episodes is discarded, and its
      simulation restarts from a random initial state (a new chain). With a speed input both are taken
      per m/s requested (``judge_per_requested_speed``): the velocity term peaks at 2 v_d, so raw rewards
      would discard a slow request for being slow.
Episode kinds (``episode_mix``, default classic only: the episodes above, whose shards stay byte for byte
what they were). Each episode's kind is drawn from its seed (``kind_of``); a non-classic episode draws
what a classic one does (length, first goal, desired speed) and then, without resetting the fluid,
    - game: every U(min_command_s, max_command_s) s takes a new goal within ±target_range_deg of the
      heading then (and a new desired speed in the trained range), eased in from that heading as an
      episode's first goal is (``TargetEasing.reset``), as the evaluation's command scenes do;
    - school: starts at the heading and steers along a direction whose turn rate wanders (an
      Ornstein-Uhlenbeck rate of std school_turn_deg_s, clipped at twice that, correlation time
      school_tau_s), the easing following it as it follows a path (``TargetEasing.goal``); a desired
      speed wanders the same way within the trained range;
  both drawn from the episode's own generator after its classic draws. Each kind is judged against the
  running averages of its own kind (docs/dataset.md): per step per m/s requested, a game episode's rate
  as the mean over its commands of their slopes.
The policy is deterministic unless ``action_noise`` > 0. A shard's bytes depend only on the settings
and its index (seeds derive from both; torch runs one thread), not on threads, on the order shards run
in, or on Ray: ``--ray`` hands shards to Ray tasks and writes what they return.

Resuming is by shard: a shard file is complete by construction (written under a temporary name, then
renamed), so a restart keeps every shard whose content matches the settings and makes the rest, and
removes the temporary files a killed write left (``swimkit.files.remove_stale_temporaries``: a shard's or
the manifest's only). With ``--ray ADDRESS`` the cluster is joined before the folder is made, and a
folder this run made is removed again when the run fails before writing anything into it.
"""
from __future__ import annotations

import dataclasses
import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional

import numpy as np

from swimkit import cluster
from swimkit import layouts as L
from swimkit.files import atomic_write_bytes, remove_stale_temporaries
from swimkit.gait.teacher import Teacher, TeacherError

from . import schema as S


@dataclass(frozen=True)
class DatasetSettings:
    """Everything a shard's content depends on (threads and Ray do not count)."""
    swimmer: str
    policy: str                    # gait-policy checkpoint (.pt)
    hydro: str = "cfd"
    grid: int = 80
    frames: int = 300_000          # kept frames in all
    shard_frames: int = 10_000     # kept frames per shard (the last shard holds the rest)
    # Simulations per shard, stepped as one batch. 8 rather than 4 halves the per-frame share of the
    # Python work around each batched C++ step (policy, logging): 0.84-0.86x bench-sim's rate against
    # 0.65-0.71x (docs/dataset.md).
    sims: int = 8
    seed: int = 0
    min_episode_s: float = 3.0
    max_episode_s: float = 10.0
    target_range_deg: float = 180.0   # goal direction within ± this of the heading at episode start
    action_noise: float = 0.0         # std of Gaussian noise on the action (0: deterministic policy)
    # A speed-conditioned policy's episodes are judged by reward per m/s requested. Judged raw, five_link's
    # dataset kept 42 % of the episodes asked for 0.10-0.18 m/s against 99 % of those asked for 0.42-0.50
    # (docs/dataset.md): the slow requests the controllers must learn were mostly thrown away.
    judge_per_requested_speed: bool = True
    # Shares of the episode kinds (module docstring), "kind=share,..." summing to 1 (``parse_mix``). With
    # classic only, the options of the other kinds do not count (``content_key``).
    episode_mix: str = "classic=1"
    min_command_s: float = 0.5        # game: a new command every U(min, max) s
    max_command_s: float = 3.0
    school_turn_deg_s: float = 30.0   # school: std of the wandering turn rate (deg/s, clipped at twice)
    school_tau_s: float = 2.0         # school: correlation time of the turn rate and the speed's rate

    def mix(self) -> Dict[str, float]:
        return parse_mix(self.episode_mix)

    @property
    def records_kinds(self) -> bool:
        """Whether episodes of other kinds than classic can occur (the shards then hold ``ep_kind``)."""
        return set(self.mix()) != {"classic"}

    def check(self) -> None:
        def bad(name: str, why: str) -> None:
            raise ValueError(f"--{name.replace('_', '-')}: {why}")
        if self.hydro not in ("cfd", "simplified"):
            bad("hydro", f"must be cfd or simplified, got {self.hydro!r}")
        if not 16 <= self.grid <= 512:
            bad("grid", f"must be within [16, 512], got {self.grid}")
        for name in ("frames", "shard_frames", "sims"):
            if getattr(self, name) < 1:
                bad(name, f"must be at least 1, got {getattr(self, name)}")
        if not 0 < self.min_episode_s <= self.max_episode_s:
            bad("min_episode_s", f"need 0 < min <= max episode length, got {self.min_episode_s}, {self.max_episode_s}")
        if not 0 <= self.target_range_deg <= 180:
            bad("target_range_deg", f"must be within [0, 180], got {self.target_range_deg}")
        if not (self.action_noise >= 0 and math.isfinite(self.action_noise)):
            bad("action_noise", f"must be a finite number >= 0, got {self.action_noise}")
        self.mix()
        if not 0 < self.min_command_s <= self.max_command_s < math.inf:
            bad("min_command_s", f"need 0 < min <= max command interval, got {self.min_command_s}, {self.max_command_s}")
        if not 0 <= self.school_turn_deg_s < math.inf:
            bad("school_turn_deg_s", f"must be a finite number >= 0, got {self.school_turn_deg_s}")
        if not 0 < self.school_tau_s < math.inf:
            bad("school_tau_s", f"must be a finite number > 0, got {self.school_tau_s}")

    @property
    def num_shards(self) -> int:
        return -(-self.frames // self.shard_frames)

    def shard_quota(self, index: int) -> int:
        return min(self.shard_frames, self.frames - index * self.shard_frames)

    def content_key(self, policy_sha: str, index: int) -> Dict[str, Any]:
        """What shard ``index`` must match to be reused: the settings (the policy by hash, not by path)
        with the shard's own frame quota instead of the dataset's total, so that a dataset grows by
        running the same command with a larger ``--frames``."""
        d = dataclasses.asdict(self)
        d["policy"] = policy_sha
        del d["frames"]
        d["shard_quota"] = self.shard_quota(index)
        for k in ("episode_mix", *(f for fs in KIND_FIELDS.values() for f in fs)):
            del d[k]   # classic only: keyed as before these options existed
        mix = self.mix()
        if set(mix) != {"classic"}:
            d["episode_mix"] = mix
            d.update({f: getattr(self, f) for kind in mix for f in KIND_FIELDS.get(kind, ())})
        return d


# The options each episode kind's content depends on (keyed only when the mix has the kind).
KIND_FIELDS = {"game": ("min_command_s", "max_command_s"), "school": ("school_turn_deg_s", "school_tau_s")}
SCHOOL_SPEED_RATE = 0.25   # school: std of the desired speed's rate, in trained ranges per second (clipped at twice)


def parse_mix(text: str) -> Dict[str, float]:
    """``--episode-mix`` ("classic=0.5,game=0.3,school=0.2") as {kind: share} of the kinds with a share
    above 0, in ``EPISODE_KINDS`` order; ValueError naming the flag unless every part is a known kind
    with a share in [0, 1], no kind twice, and the shares sum to 1."""
    def bad(why: str) -> None:
        raise ValueError(f"--episode-mix {text!r}: {why} (e.g. --episode-mix classic=0.5,game=0.3,school=0.2; "
                         f"kinds {', '.join(S.EPISODE_KINDS)})")
    shares: Dict[str, float] = {}
    for part in str(text).split(","):
        name, eq, value = part.strip().partition("=")
        if not eq:
            bad(f"{part.strip()!r} is not kind=share")
        if name not in S.EPISODE_KINDS:
            bad(f"unknown episode kind {name!r}")
        if name in shares:
            bad(f"{name} given twice")
        try:
            share = float(value)
        except ValueError:
            share = math.nan
        if not 0 <= share <= 1:
            bad(f"the share of {name} must be a number in [0, 1], got {value!r}")
        shares[name] = share
    if abs(sum(shares.values()) - 1) > 1e-6:
        bad(f"the shares sum to {sum(shares.values()):g}, not 1")
    return {k: shares[k] for k in S.EPISODE_KINDS if shares.get(k, 0) > 0}


def kind_of(ep_seed: int, mix: Dict[str, float]) -> str:
    """The kind of the episode of seed ``ep_seed`` under ``mix`` (``parse_mix``): one uniform draw from a
    stream of its own, so an episode's other draws are those it would have in any mix."""
    kinds = list(mix)
    if len(kinds) == 1:
        return kinds[0]
    u = float(np.random.default_rng([ep_seed, 1]).uniform())
    edge = 0.0
    for k in kinds[:-1]:
        edge += mix[k]
        if u < edge:
            return k
    return kinds[-1]


# Settings whose default changed after datasets were made: the value a manifest or shard key without
# the field was made with. A dataset resumes with its own (``resumed_settings``).
BEFORE_DEFAULT = {"judge_per_requested_speed": False}


def resumed_settings(out: str | Path) -> Dict[str, Any]:
    """The settings a dataset in ``out`` resumes with where the command leaves them to the default:
    ``sims`` and every ``BEFORE_DEFAULT`` field as its manifest has them (a dataset made before a
    default changed resumes with its own, instead of being refused as made with other settings);
    the defaults for a new folder."""
    d = {"sims": DatasetSettings.sims, **{k: getattr(DatasetSettings, k) for k in BEFORE_DEFAULT}}
    path = Path(out) / S.MANIFEST
    if path.is_file():
        made = S.read_manifest(Path(out)).get("settings", {})
        sims = made.get("sims")
        if isinstance(sims, int) and sims >= 1:
            d["sims"] = sims
        for k, before in BEFORE_DEFAULT.items():
            d[k] = made.get(k, before)
    return d


def same_content(stored: Dict[str, Any], key: Dict[str, Any], index: int) -> bool:
    """Whether shard ``index``'s stored key matches ``key``. Keys written before shard quotas were
    recorded hold the dataset's total ``frames`` instead, from which that shard's quota follows; keys
    written before a ``BEFORE_DEFAULT`` field existed were made with its value there."""
    stored = {**BEFORE_DEFAULT, **stored}
    if "shard_quota" not in stored and "frames" in stored:
        total, per = stored.pop("frames"), stored["shard_frames"]
        stored["shard_quota"] = min(per, total - index * per)
    return stored == key


# -- the policy ---------------------------------------------------------------------------------------
def load_policy(path: str | Path, swimmer: str) -> tuple[Teacher, bytes]:
    """(Teacher, checkpoint bytes) of a gait-policy checkpoint made for ``swimmer``; DatasetError naming
    the file when it cannot be read, is no checkpoint or is another swimmer's."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as e:
        raise S.DatasetError(f"{path}: cannot read the gait policy: {e.strerror}") from None
    try:
        return Teacher.load(data, swimmer, name=str(path)), data
    except TeacherError as e:
        raise S.DatasetError(str(e)) from None


# -- one shard ----------------------------------------------------------------------------------------
class _Episode:
    """One running episode of one simulation: what it was drawn with and where its frames start in
    the shard's step log."""

    def __init__(self, ep_id: int, chain: int, seed: int, length: int, goal_angle: float, rel_angle: float,
                 first_step: int, start_xy: np.ndarray, desired_speed: Optional[float], kind: str = "classic",
                 plan: Any = None):
        self.id, self.chain, self.seed, self.length = ep_id, chain, seed, length
        self.goal_angle, self.rel_angle = goal_angle, rel_angle   # the goal in force (world), the first's relative
        self.first_goal = goal_angle
        self.first_step, self.start_xy = first_step, start_xy
        self.desired_speed = desired_speed                         # the first command's
        self.rewards: List[float] = []
        self.kind, self.plan = kind, plan   # game: [(step, relative goal, speed)]; school: (goals, speeds) per step
        self.changes: List[int] = []        # game: the steps a new command took effect
        self.goals: List[float] = []        # non-classic: the goal (world) and desired speed of every step
        self.speeds: List[float] = []


def game_plan(rng: np.random.Generator, length: int, gap_steps: tuple, angle_range: float,
              speed_range: Optional[tuple]) -> List[tuple]:
    """A game episode's later commands: (step, goal relative to the heading then, desired speed or None),
    one every U{gap_steps} steps (integers) before ``length``."""
    plan, step = [], 0
    while True:
        step += int(rng.integers(gap_steps[0], gap_steps[1] + 1))
        if step >= length:
            return plan
        rel = float(rng.uniform(-angle_range, angle_range))
        plan.append((step, rel, float(rng.uniform(*speed_range)) if speed_range is not None else None))


def school_plan(rng: np.random.Generator, length: int, dt: float, turn_sd: float, tau: float,
                start: float, speed_range: Optional[tuple], speed: Optional[float]) -> tuple:
    """A school episode's goal (world angle, from ``start``) and desired speed (from ``speed``; None
    without) at each of its ``length`` steps: each integrates a rate that is an Ornstein-Uhlenbeck process
    (std ``turn_sd`` rad/s, resp. SCHOOL_SPEED_RATE ranges/s; correlation time ``tau``) clipped at twice
    its std; the speed reflects at the ends of the range. The goal turns at most 2 turn_sd dt per step."""
    a = math.exp(-dt / tau)
    b = math.sqrt(1.0 - a * a)
    noise = rng.normal(size=(length, 2))
    goals, speeds = np.empty(length), np.empty(length)
    w = float(np.clip(turn_sd * noise[0, 0], -2 * turn_sd, 2 * turn_sd))
    lo, hi = speed_range if speed_range is not None else (0.0, 1.0)
    u = (speed - lo) / (hi - lo) if speed is not None and hi > lo else 0.5
    r = float(np.clip(SCHOOL_SPEED_RATE * noise[0, 1], -2 * SCHOOL_SPEED_RATE, 2 * SCHOOL_SPEED_RATE))
    goals[0], speeds[0] = start, u
    for n in range(1, length):
        goals[n] = goals[n - 1] + w * dt
        w = float(np.clip(a * w + b * turn_sd * noise[n, 0], -2 * turn_sd, 2 * turn_sd))
        u += r * dt
        if u < 0 or u > 1:
            u, r = (-u if u < 0 else 2.0 - u), -r
        speeds[n] = u
        r = float(np.clip(a * r + b * SCHOOL_SPEED_RATE * noise[n, 1], -2 * SCHOOL_SPEED_RATE, 2 * SCHOOL_SPEED_RATE))
    return goals, (lo + speeds * (hi - lo) if speed is not None else None)


def judge_numbers(rewards: np.ndarray, per: np.ndarray, dt: float, changes: List[int]) -> tuple:
    """(mean, rate) of a non-classic episode's rewards divided step by step by ``per`` (the desired speed
    of each step, or ones): the rate is the slope of a line fitted to them, for a game episode (command
    ``changes``: the steps a new one took effect) the mean of the slopes of its commands weighted by
    their steps (a new command drops the reward, whichever way the swimmer did)."""
    x = rewards / per
    if x.size == 0:
        return 0.0, 0.0
    bounds = [0, *changes, x.size]
    slopes, weights = [], []
    for a, b in zip(bounds[:-1], bounds[1:]):
        if b - a >= 2:
            slopes.append(float(np.polyfit(np.arange(b - a) * dt, x[a:b], 1)[0]))
            weights.append(b - a)
    rate = float(np.average(slopes, weights=weights)) if slopes else 0.0
    return float(x.mean()), rate


def episode_below(mean: float, rate: float, history: Dict[str, List[float]]) -> bool:
    """The thesis' discard rule: an episode's mean reward and reward rate both below the means of the
    shard's earlier judged episodes (``history``: their "mean" and "rate", judged the same way)."""
    return bool(history["mean"]) and mean < np.mean(history["mean"]) and rate < np.mean(history["rate"])


def make_shard(settings: DatasetSettings, index: int, policy_bytes: bytes, threads: int = 1) -> bytes:
    """The bytes of shard ``index`` (see the module docstring)."""
    import torch
    from swimkit.simulate.swimmer_config import load_swimmer

    torch.set_num_threads(1)  # reductions in one order: equal bytes on any machine with this build
    try:
        teacher = Teacher.load(policy_bytes, name=str(settings.policy))
        spec = load_swimmer(settings.swimmer)
        B = settings.sims
        task = teacher.make_task(B, grid=settings.grid, hydro=settings.hydro, threads=threads, seed=0, swimmer=spec)
    except TeacherError as e:
        raise S.DatasetError(str(e)) from None
    speed_range = S.as_speed_range(teacher.run_config.get("speed_range"))   # a speed-conditioned policy's trained range
    speed = speed_range is not None
    easing = teacher.make_easing(B)
    dt = task.control_dt
    min_steps = max(2, int(round(settings.min_episode_s / dt)))
    max_steps = max(min_steps, int(round(settings.max_episode_s / dt)))
    quota = settings.shard_quota(index)
    rng_range = math.radians(settings.target_range_deg)
    O, BS = task.obs_layout, L.body_state_layout(spec)
    groups = 0 if task.generator is None else task.generator.groups   # a stroke-generator policy's
    id_base = index * 1_000_000
    mix, kinds = settings.mix(), settings.records_kinds
    gap = max(1, int(round(settings.min_command_s / dt)))
    gap_steps = (gap, max(gap, int(round(settings.max_command_s / dt))))

    counters = {"episode": 0, "chain": 0}
    episodes: List[Optional[_Episode]] = [None] * B
    noise_rng: List[Optional[np.random.Generator]] = [None] * B
    prev_pose = np.zeros((B, 3))
    chain_of = np.zeros(B, np.int64)   # the chain each simulation is on
    fresh = np.ones(B, bool)  # first frame of a chain: no previous pose to difference against
    done_eps: Dict[str, list] = {k: [] for k in S.episode_columns(speed, kinds)}
    kept_parts: List[Dict[str, np.ndarray]] = []
    kept_frames = 0
    history = {k: {"mean": [], "rate": []} for k in S.EPISODE_KINDS}   # each kind judged against its own

    log: Dict[str, list] = {k: [] for k in S.frame_columns(spec, speed, groups)}   # per control step, (B, ...) each

    def poses() -> np.ndarray:
        return np.concatenate([task.q_layout.get(task.q, L.ROOT_POSITION), task.heading()[:, None]], axis=1)

    def start(i: int, chained: bool) -> None:
        ep_seed = int(np.random.SeedSequence([settings.seed, index, counters["episode"]]).generate_state(1)[0])
        rng = np.random.default_rng(ep_seed)
        length = int(rng.integers(min_steps, max_steps + 1))
        rel = float(rng.uniform(-rng_range, rng_range))
        # The reset keeps the desired speed (no draw from the task's generator); it is drawn below.
        keep_speed = {"desired_speed": float(task.desired_speed[i])} if speed else {}
        if chained:
            clock = int(task.steps[i]), float(task.clock_phase[i])
            task.reset_one(i, {"body_state": task.body_state(i), "target_direction": (1.0, 0.0), "reset_fluid": True,
                               **keep_speed})
            task.steps[i], task.clock_phase[i] = clock
        else:
            task.rng = rng  # the random initial state comes from this episode's seed
            task.reset_one(i, {"target_direction": (1.0, 0.0), **keep_speed})
            counters["chain"] += 1
            chain_of[i] = id_base + counters["chain"]
            fresh[i] = True
        heading = float(task.heading()[i])
        kind = kind_of(ep_seed, mix) if kinds else "classic"
        if kind == "school":
            rel = 0.0   # a school episode steers from the heading on
        goal = heading + rel
        easing.reset(i, np.array([math.cos(goal), math.sin(goal)]), heading)
        v_d = None
        if speed:  # after every other draw of the episode: lengths, goals and initial states stay as they were
            v_d = float(rng.uniform(*speed_range))
            task.desired_speed[i] = v_d
        plan = None   # after the classic draws: a classic episode draws the same in any mix
        if kind == "game":
            plan = game_plan(rng, length, gap_steps, rng_range, speed_range)
        elif kind == "school":
            plan = school_plan(rng, length, dt, math.radians(settings.school_turn_deg_s), settings.school_tau_s,
                               goal, speed_range, v_d)
        episodes[i] = _Episode(id_base + counters["episode"], int(chain_of[i]), ep_seed, length, goal, rel,
                               len(log[S.STATE]), task.q_layout.get(task.q[i], L.ROOT_POSITION).copy(), v_d,
                               kind, plan)
        noise_rng[i] = rng
        counters["episode"] += 1

    def finish(i: int, reason: Optional[str]) -> bool:
        """Close simulation i's episode: keep its frames or record why not."""
        nonlocal kept_frames
        ep = episodes[i]
        episodes[i] = None
        r = np.asarray(ep.rewards, float)
        steps = len(r)
        end_xy = task.q_layout.get(task.q[i], L.ROOT_POSITION)
        per_speed = speed and settings.judge_per_requested_speed
        if ep.kind == "classic":
            mean = float(r.mean()) if steps else 0.0
            rate = float(np.polyfit(np.arange(steps) * dt, r, 1)[0]) if steps >= 2 else 0.0
            per = ep.desired_speed if per_speed else 1.0
            judged = mean / per, rate / per
            goal = np.array([math.cos(ep.goal_angle), math.sin(ep.goal_angle)])
            toward = float((end_xy - ep.start_xy) @ goal / max(steps * dt, dt))
        else:   # the commands change: per step
            mean, rate = judge_numbers(r, np.ones(steps), dt, ep.changes)
            judged = judge_numbers(r, np.asarray(ep.speeds[:steps]), dt, ep.changes) if per_speed else (mean, rate)
            xy = np.array([log[S.ROOT_POSE][ep.first_step + k][i][:2] for k in range(steps)] + [end_xy])
            g = np.asarray(ep.goals[:steps])
            toward = float(np.sum(np.diff(xy, axis=0) * np.stack([np.cos(g), np.sin(g)], 1)) / max(steps * dt, dt))
        if reason is None:
            h = history[ep.kind]
            below = episode_below(*judged, h)
            reason = "below_running_average" if below else "kept"
            h["mean"].append(judged[0])
            h["rate"].append(judged[1])
        for k, v in ((S.EP_ID, ep.id), (S.EP_CHAIN, ep.chain), (S.EP_SEED, ep.seed),
                     (S.EP_TARGET_ANGLE, ep.first_goal), (S.EP_RELATIVE_ANGLE, ep.rel_angle),
                     (S.EP_LENGTH, steps), (S.EP_KEPT, reason == "kept"), (S.EP_REASON, S.REASONS.index(reason)),
                     (S.EP_MEAN_REWARD, mean), (S.EP_REWARD_RATE, rate), (S.EP_SPEED, toward),
                     *([(S.EP_DESIRED_SPEED, ep.desired_speed)] if speed else []),
                     *([(S.EP_KIND, S.EPISODE_KINDS.index(ep.kind))] if kinds else [])):
            done_eps[k].append(v)
        if reason == "kept":
            span = slice(ep.first_step, ep.first_step + steps)
            kept_parts.append({k: np.stack([row[i] for row in v[span]]) for k, v in log.items()})
            kept_frames += steps
        return reason == "kept"

    def log_step(t: int, obs: np.ndarray, action: np.ndarray) -> np.ndarray:
        """The action noise, and the frame of the state the step starts from."""
        nonlocal prev_pose
        if settings.action_noise > 0:
            noise = np.stack([noise_rng[i].normal(0, settings.action_noise, action.shape[1]) for i in range(B)])
            action = np.clip(action + noise, 0.0, 1.0)
        pose = poses()
        heading = pose[:, 2]
        c, s = np.cos(heading), np.sin(heading)
        sim_v = np.concatenate([task.v_layout.get(task.v, L.ROOT_LINEAR_VELOCITY),
                                task.v_layout.get(task.v, L.ROOT_ANGULAR_VELOCITY)], axis=1)
        step_v = np.where(fresh[:, None], sim_v, S.root_step_velocity(prev_pose, pose, dt))
        state = BS.pack({n: O.get(obs, n) for n in BS.names})
        BS.set(state, L.ROOT_LINEAR_VELOCITY, step_v[:, :2])
        BS.set(state, L.ROOT_ANGULAR_VELOCITY, step_v[:, 2:])
        g = np.array([ep.goal_angle for ep in episodes])
        gx, gy = np.cos(g), np.sin(g)
        goal_local = np.stack([c * gx + s * gy, -s * gx + c * gy], axis=1)
        step_index = len(log[S.STATE])
        # A stroke-generator policy's action is the modulation; the joints' action is what it gives now.
        joints = action if not groups else task.joint_command(action)
        for k, v in ((S.STATE, state), (S.TARGET, goal_local), (S.POLICY_TARGET, O.get(obs, L.TARGET_DIRECTION)),
                     (S.ACTION, joints), (S.ROOT_POSE, pose), (S.SIM_ROOT_VELOCITY, sim_v),
                     (S.LINKS, np.stack([sim.link_poses() for sim in task.sims])),
                     (S.EPISODE, np.array([ep.id for ep in episodes])), (S.CHAIN, np.array([ep.chain for ep in episodes])),
                     (S.STEP, np.array([step_index - ep.first_step for ep in episodes])),
                     *([(S.DESIRED_SPEED, O.get(obs, L.DESIRED_SPEED)[:, 0])] if speed else []),
                     *([(S.STROKE_GENERATOR, O.get(obs, L.STROKE_GENERATOR)), (S.STROKE_MODULATION, action)]
                       if groups else [])):
            log[k].append(v)
        prev_pose = pose
        fresh[:] = False
        if kinds:
            for i, ep in enumerate(episodes):
                if ep.kind != "classic":
                    ep.goals.append(ep.goal_angle)
                    ep.speeds.append(float(task.desired_speed[i]))
        return action

    def command(i: int) -> None:
        """The command of simulation i's episode for its next step (game: a new one when due; school: the
        step's)."""
        ep = episodes[i]
        n = len(ep.rewards)
        if ep.kind == "game" and ep.plan and ep.plan[0][0] == n:
            _, rel, v = ep.plan.pop(0)
            heading = float(task.heading()[i])
            ep.goal_angle = heading + rel
            easing.reset(i, np.array([math.cos(ep.goal_angle), math.sin(ep.goal_angle)]), heading)
            if v is not None:
                task.desired_speed[i] = v
            ep.changes.append(n)
        elif ep.kind == "school" and n < ep.length:
            goals, speeds = ep.plan
            ep.goal_angle = float(goals[n])
            easing.goal[i] = (math.cos(ep.goal_angle), math.sin(ep.goal_angle))
            if speeds is not None:
                task.desired_speed[i] = float(speeds[n])

    def end_step(t: int, result: tuple) -> bool:
        """The step's rewards and the episodes it ends; True once the shard's quota is kept."""
        _, reward, terminated, _, _ = result
        log[S.REWARD].append(reward.astype(np.float32))
        for i in range(B):
            episodes[i].rewards.append(float(reward[i]))
        for i in range(B):
            if terminated[i]:
                finish(i, "diverged")
                start(i, chained=False)
            elif len(episodes[i].rewards) >= episodes[i].length:
                kept = finish(i, None)
                if kept_frames >= quota:
                    break
                start(i, chained=kept)
            elif episodes[i].kind != "classic":
                command(i)
        return kept_frames >= quota

    for i in range(B):
        start(i, chained=False)
    if kept_frames < quota:
        teacher.drive(task, easing, on_action=log_step, on_step=end_step)
    for i in range(B):  # episodes still running when the quota was reached
        if episodes[i] is not None and episodes[i].rewards:
            finish(i, "shard_full")
    # Frames chain by chain (episodes of one chain are consecutive in time), so a chain is one run of rows.
    kept_parts.sort(key=lambda p: (int(p[S.CHAIN][0]), int(p[S.EPISODE][0])))
    arrays: Dict[str, np.ndarray] = {}
    cols = S.frame_columns(spec, speed, groups)
    for k, (shape, dtype) in cols.items():
        arrays[k] = (np.concatenate([p[k] for p in kept_parts]) if kept_parts else np.zeros((0, *shape))).astype(dtype)
    for k, dtype in S.episode_columns(speed, kinds).items():
        arrays[k] = np.asarray(done_eps[k], dtype=dtype)
    arrays["settings"] = np.frombuffer(json.dumps(settings.content_key(S.sha256(policy_bytes), index),
                                                  sort_keys=True).encode(), np.uint8)
    return S.shard_bytes(arrays)


# -- the whole dataset --------------------------------------------------------------------------------
def generator_groups(teacher: Teacher, spec: Any) -> int:
    """The joint groups of the stroke generator the teacher acts through (0: it sets joint targets)."""
    from swimkit.gait.export import run_generator
    gen = run_generator(teacher.run_config, spec)
    return 0 if gen is None else gen.groups


def _shard_ok(path: Path, spec: Any, key: Dict[str, Any], index: int,
              speed: bool, kinds: bool = False, generator: int = 0) -> Optional[Dict[str, np.ndarray]]:
    """A finished shard's arrays when it was made with these settings, else None."""
    if not path.is_file():
        return None
    try:
        arrays = S.read_shard(path, spec)  # the columns of every dataset, so that another policy's is named
    except S.DatasetError:
        return None  # a corrupt file under a shard's name: made again
    stored = arrays.get("settings")
    if stored is None or not same_content(json.loads(stored.tobytes().decode()), key, index):
        raise S.DatasetError(f"{path}: made with other settings than this run's (another swimmer, policy or "
                             f"option); use another --out or the same options")
    try:
        S.check_columns(arrays, path, spec, speed, kinds, generator)
    except S.DatasetError:
        return None  # made before shards held the desired speed: made again
    return arrays


def generate(settings: DatasetSettings, out: str | Path, threads: int = 2, ray_address: Optional[str] = None,
             command: Optional[List[str]] = None, progress: bool = True,
             on_shard: Optional[Callable[[int], None]] = None) -> Dict[str, Any]:
    """Make (or finish) the dataset in ``out``; returns the manifest."""
    from swimkit.simulate.swimmer_config import load_swimmer

    settings.check()
    spec = load_swimmer(settings.swimmer)
    teacher, policy_bytes = load_policy(settings.policy, settings.swimmer)
    policy_sha = S.sha256(policy_bytes)
    speed_range = S.as_speed_range(teacher.run_config.get("speed_range"))
    speed = speed_range is not None
    groups = generator_groups(teacher, spec)
    out = Path(out)
    if (out / S.MANIFEST).is_file():
        old = S.read_manifest(out)
        if old["schema"]["swimmer"] != settings.swimmer:
            raise S.DatasetError(f"{out / S.MANIFEST}: a dataset of {old['schema']['swimmer']!r}, this run makes "
                                 f"{settings.swimmer!r}; use another --out")
    done: Dict[int, Dict[str, np.ndarray]] = {}
    for k in range(settings.num_shards):
        arrays = _shard_ok(out / S.shard_name(k), spec, settings.content_key(policy_sha, k), k, speed,
                           settings.records_kinds, groups)
        if arrays is not None:
            done[k] = arrays
    remove_stale_temporaries(out, S.written_here)
    todo = [k for k in range(settings.num_shards) if k not in done]
    # Join the cluster before the folder exists: an unreachable one leaves no empty folder behind.
    ray = cluster.connect(ray_address, num_cpus=threads) if ray_address is not None and todo else None
    created = not out.exists()
    out.mkdir(parents=True, exist_ok=True)
    try:
        return _write(settings, out, spec, teacher, policy_bytes, policy_sha, speed_range, done, todo, ray, threads,
                      command, progress, on_shard)
    except BaseException:
        if created:
            try:
                out.rmdir()  # only while empty: this run made it and wrote nothing
            except OSError:
                pass
        raise


def _write(settings: DatasetSettings, out: Path, spec: Any, teacher: Teacher, policy_bytes: bytes, policy_sha: str,
           speed_range: Any, done: Dict[int, Dict[str, np.ndarray]], todo: List[int], ray: Any, threads: int,
           command: Optional[List[str]], progress: bool, on_shard: Optional[Callable[[int], None]]) -> Dict[str, Any]:
    """``generate``'s writing part: make the shards ``todo`` (through ``ray`` when connected) into ``out``
    beside the ``done`` ones, and the manifest after each."""
    from tqdm import tqdm
    from swimkit.simulate.simulation import SimSettings
    speed = speed_range is not None
    groups = generator_groups(teacher, spec)
    dt = SimSettings().control_dt
    t_start = time.perf_counter()
    new_frames = 0

    def manifest() -> Dict[str, Any]:
        shards = []
        for k in sorted(done):
            p = out / S.shard_name(k)
            shards.append({"file": p.name, "sha256": S.file_sha256(p), "frames": int(done[k][S.STATE].shape[0]),
                           "episodes": int(done[k][S.EP_ID].size)})
        return {"schema": S.schema_description(spec, speed_range, kinds=settings.records_kinds, generator=groups),
                "settings": dataclasses.asdict(settings),
                "policy": {"path": str(settings.policy), "sha256": policy_sha,
                           "hydro_trained": teacher.run_config.get("hydro")},
                "command": command or [], "control_dt": dt, "complete": len(done) == settings.num_shards,
                "shards": shards, "summary": S.summarize([done[k] for k in sorted(done)], dt)}

    def finished(k: int, data: bytes, bar) -> None:
        nonlocal new_frames
        path = out / S.shard_name(k)
        atomic_write_bytes(path, data)
        done[k] = S.read_shard(path, spec, speed, settings.records_kinds, groups)
        new_frames += int(done[k][S.STATE].shape[0])
        atomic_write_bytes(out / S.MANIFEST, json.dumps(manifest(), indent=1).encode())
        bar.update(int(done[k][S.STATE].shape[0]))
        el = time.perf_counter() - t_start
        bar.set_postfix_str(f"shard {k}, {new_frames / el:.0f} kept frames/s")
        if on_shard:
            on_shard(k)

    already = sum(int(a[S.STATE].shape[0]) for a in done.values())
    with tqdm(total=settings.frames, initial=already, unit="frame", desc=f"dataset {settings.swimmer}",
              disable=not progress, file=sys.stderr) as bar:
        if ray is None:
            for k in todo:
                finished(k, make_shard(settings, k, policy_bytes, threads), bar)
        else:
            ref = ray.put(policy_bytes)
            for k, data, error in cluster.results(make_shard, {k: (settings, k, ref, 1) for k in todo}):
                if error is not None:
                    raise S.DatasetError(f"{out / S.shard_name(k)}: its Ray task failed: {error}")
                finished(k, data, bar)
    m = manifest()
    atomic_write_bytes(out / S.MANIFEST, json.dumps(m, indent=1).encode())
    m["wall_s"] = round(time.perf_counter() - t_start, 2)
    m["new_frames"] = new_frames
    return m
