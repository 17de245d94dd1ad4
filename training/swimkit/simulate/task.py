"""The swimming task (thesis §3.1.1-3.1.2), vectorised over N simulations.

Observation, in the root's local frame (all float32), laid out by
``swimkit.layouts.gait_observation_layout`` (``SwimTask.obs_layout``):
    [root linear velocity (2), root angular velocity (1), COM velocity (2), joint angles (n),
     joint velocities (n), last action (n), target direction (2, unit)(, desired speed (1))(, gait clock (2))]
Action: [0, 1]^n, mapped linearly onto each joint's [lower, upper] as the PD target angle. With
TaskSettings.action_smoothing = b < 1 (not in the thesis) the actuator control follows the action
through a first-order filter, u_t = u_t-1 + b (a_t - u_t-1); "last action" in the observation is
then that control u (the thesis' "last actuator control vector"), which keeps the task Markov.
Reward per step: r = r_velocity * r_direction + r_energy + r_exploration with
    r_velocity    = v_avg . forward + v_root . target   (v_avg: COM velocity averaged over 1 s)
    r_direction   = ((forward . target + 1) / 2)^2
    r_energy      = -w_energy * (W - W_bound) when W >= W_bound, W = sum tau_i qdot_i
    r_exploration = w_exploration * sum |q_i,t - q_i,t-1|
Speed control (TaskSettings.speed_range, not in the thesis): each episode draws a desired speed v_d
uniformly from the range, observed as ``desired_speed``, and the velocity term becomes a tent whose peak
is where both of its parts equal v_d (r_velocity = 2 v_d when swimming at v_d toward the target):
    r_velocity' = r_velocity - (1 + speed_overshoot) * max(0, r_velocity - 2 v_d)
Below v_d nothing changes (the thesis' incentive to swim toward the target), above it each extra m/s
costs ``speed_overshoot``; the direction, energy and exploration terms are the thesis'. With
``energy_per_metre`` the energy term is divided by v_d: joint work per metre at the requested pace, so that
a fast request is not priced out by the power a fast swim needs while a slow one still pays for a busy beat. With a gait
clock too, the clock runs at clock_hz * (c + (1 - c) v_d / v_ref) (v_ref: the middle of the range, c:
clock_base, 0 by default), its phase summed step by step so that a changed desired speed changes the
rate, not the phase: a swimmer that is asked to go faster is offered a faster beat, as fish raise their
tail-beat frequency with speed. c > 0 keeps a share of the beat at any pace (fish tail-beat frequency
rises with speed along a line that does not pass through zero), so a slow request beats faster than
in proportion and a fast one slower.
Beat locking (TaskSettings.w_beat > 0, not in the thesis; needs the clock): the clock is only offered,
and a policy may beat at its own rate whatever the request. This term pays for following it,
    r_beat = w_beat * (x sin phi + y cos phi) / sqrt(x^2 + y^2 + eps^2),  x = q_tail - q_mid, y = qdot_tail / omega
the cosine between the last joint's oscillator phase and the clock's (q = A sin phi gives (x, y) =
A (sin phi, cos phi)): at most w_beat for a beat locked to the clock at any amplitude, so it sets the
rate and leaves the amplitude, and with it the speed, to the velocity term. ``eps`` keeps a joint at
rest from earning it by noise. With ``beat_gate`` G > 0 the term is multiplied by r_direction^G: the
beat is paid as the swimmer faces its goal, so a turn round is free to stroke at any rate (a fish turns
with a burst, then cruises at its beat) and the cruise beat still follows the clock.
Heading shaping (TaskSettings.w_heading > 0, not in the thesis): the turn toward the target is paid
when it happens, as the change of a potential (Ng, Harada and Russell 1999),
    r_heading = w_heading * (forward_t+1 . target - forward_t . target)
with both alignments taken against the step's target. Over an episode it sums to w_heading times the
alignment gained, so a policy that turns round earns the same whichever way it wiggles on the way, and
the velocity term's product with the direction term no longer has to carry the turn on its own.
The cosine is flat where the turn round starts (its slope is sin e, zero at e = 180 deg), so with
``heading_measure = "angle"`` the potential is the heading error e itself,
    r_heading = w_heading * (e_t - e_t+1) / (pi / 2)
which pays each degree turned the same from straight behind to straight ahead; a whole turn round
still sums to 2 w_heading, as the cosine's does.
Facing (TaskSettings.w_facing > 0, not in the thesis): the direction term is also paid on its own,
    r_facing = w_facing * r_direction
each step, whatever the requested speed. Through the product r_velocity * r_direction a step spent
facing the goal is worth 2 v_d, so a slow request gains a third of what a fast one gains by facing its
goal sooner; this term pays every request the same for each step it faces the goal. Unlike heading
shaping it is not a potential: it pays the steps spent facing, so it pays an earlier turn. With
``facing_exponent`` k > 1 it is W r_direction^k: r_direction is flat near the goal (0.97 at 15 deg off,
0.87 at 30), so k = 8 (0.76 at 15 deg, 0.33 at 30) also pays holding the heading tightly once there.
With ``facing_measure = "travel"`` the term measures where the swimmer goes, not where it points:
    r_facing = w_facing * (((v_hat . target + 1) / 2)^2)^k * min(1, |v_avg| / v_d)      (v_hat = v_avg / |v_avg|)
so a body that faces its goal while crabbing past it is not paid, nor one that turns on the spot; the
pace factor makes it the same at every request (the velocity term pays in m/s). ``"both"`` pays the mean
of the plain heading term (k = 1: it pays turning toward the goal from the start of the turn) and the
travel term with k (it pays the course once there): w_facing * (r_direction + travel term) / 2.
Stroke generator (TaskSettings.action_space = "stroke_generator", not in the thesis): the action is a
stroke generator's modulation, per joint group an amplitude, frequency, phase offset and bias in [0, 1]
(``layouts.stroke_modulation_layout``); the generator (``stroke_generator.py``) turns it into the joints'
actions above, which go on to the actuators as a direct action would. Its state, each group's phase as
(sin, cos), is observed last (``stroke_generator``), restarts at 0 with every episode and travels with a
body state (``body_state``'s ``generator_phase``), so a chained or retried episode keeps its beat.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swimkit import layouts as L
from swimkit.simulate.simulation import SimSettings, Simulation, SimulationBatch
from swimkit.simulate.stroke_generator import DEFAULT_MAX_HZ, StrokeGenerator
from swimkit.simulate.swimmer_config import SwimmerSpec, load_swimmer


FACING_MEASURES = ("heading", "travel", "both")   # TaskSettings.facing_measure
HEADING_MEASURES = ("alignment", "angle")         # TaskSettings.heading_measure
ACTION_SPACES = ("joints", "stroke_generator")    # TaskSettings.action_space


def direction_term(alignment):
    """The thesis' direction term ((cos + 1) / 2)^2 of an alignment (cosine) with the target; the facing
    term's travel measure applies it to the velocity's direction as well."""
    return ((alignment + 1.0) * 0.5) ** 2


def gait_clock_hz(clock_hz: float, clock_base: float, desired_speed, reference_speed: float):
    """The speed-conditioned gait clock's frequency (Hz; array-like ``desired_speed``, m/s): clock_hz at the
    reference speed v_ref, scaled by c + (1 - c) v_d / v_ref (c: clock_base; the contract's rule)."""
    return clock_hz * (clock_base + (1.0 - clock_base) * np.asarray(desired_speed) / reference_speed)


@dataclass
class TaskSettings:
    max_episode_steps: int = 256
    velocity_window: int = 30            # frames averaged for v_avg (1 s at 30 Hz)
    w_energy: float = 1.0
    w_exploration: float = 0.1
    energy_bound_scale: float = 0.5      # W_bound = scale * sum(torque_limit * joint range) per second
    init_joint_fraction: float = 0.3     # random initial joint angles within this fraction of the range
    init_speed: float = 0.1              # random initial root speed up to this (m/s)
    init_angular_speed: float = 0.5      # rad/s
    clock_hz: float = 0.0                # > 0: observe a gait clock's (sin, cos); 0 = thesis observation
    clock_base: float = 0.0              # [0, 1): share of clock_hz kept at zero desired speed (0: rate ∝ v_d)
    action_smoothing: float = 1.0        # b in (0, 1]: actuator control low-pass; 1 = thesis (none)
    speed_range: tuple[float, float] | None = None  # m/s; desired speed drawn per episode; None = thesis
    speed_overshoot: float = 1.0         # reward slope above the desired speed (1: a symmetric tent)
    energy_per_metre: bool = False       # speed control: the energy term / v_d, i.e. J per metre at the request
    w_beat: float = 0.0                  # > 0 (with a clock): pay the last joint for beating at the clock's phase
    beat_eps: float = 0.05               # rad: below this amplitude the beat term fades (no reward for noise)
    beat_gate: float = 0.0               # G >= 0: the beat term x r_direction^G (paid while facing the goal); 0 = everywhere
    w_heading: float = 0.0               # > 0: pay the turn toward the target as it happens (heading shaping)
    heading_measure: str = "alignment"   # the shaping potential: HEADING_MEASURES (cosine, or the error angle)
    w_facing: float = 0.0                # > 0: pay each step spent facing the target, at any requested speed
    facing_exponent: float = 1.0         # k >= 1: the facing term is w_facing * r_direction^k (sharper: a tighter hold)
    facing_measure: str = "heading"      # what the facing term aligns with the target: FACING_MEASURES
    action_space: str = "joints"         # ACTION_SPACES: joint targets (the thesis) or a stroke generator's modulation
    generator_max_hz: float = DEFAULT_MAX_HZ  # the stroke generator's top frequency (Hz)
    generator_coupling: float = 0.0      # rad/s pulling its groups' phases together (0: independent)


class SwimTask:
    """N swimmers, one target direction each, stepped together."""

    def __init__(self, num_envs: int, swimmer: str | SwimmerSpec = "five_link", hydro: str = "cfd", grid: int = 80,
                 threads: int = 1, seed: int | None = None, task: TaskSettings | None = None,
                 sim_settings: SimSettings | None = None):
        if num_envs < 1:
            raise ValueError("num_envs must be at least 1")
        self.spec = swimmer if isinstance(swimmer, SwimmerSpec) else load_swimmer(swimmer)
        self.task = task or TaskSettings()
        base = sim_settings or SimSettings()
        self.sims = [Simulation(self.spec, SimSettings(**{**base.__dict__, "hydro": hydro, "grid": grid}))
                     for _ in range(num_envs)]
        self.batch = SimulationBatch(self.sims, threads)
        self.num_envs = num_envs
        n = self.spec.num_joints
        self.n_joints = n
        if not (self.task.clock_hz >= 0.0 and np.isfinite(self.task.clock_hz)):
            raise ValueError(f"clock_hz must be a finite frequency >= 0, got {self.task.clock_hz}")
        if not 0.0 < self.task.action_smoothing <= 1.0:
            raise ValueError(f"action_smoothing must be in (0, 1], got {self.task.action_smoothing}")
        sr = self.task.speed_range
        if sr is not None:
            sr = tuple(float(x) for x in sr)
            if len(sr) != 2 or not (np.all(np.isfinite(sr)) and 0.0 < sr[0] <= sr[1]):
                raise ValueError(f"speed_range must be (low, high) m/s with 0 < low <= high, got {self.task.speed_range}")
            self.task.speed_range = sr
        for name in ("w_exploration", "w_energy", "energy_bound_scale", "w_beat", "beat_eps", "beat_gate", "w_heading", "w_facing"):
            w = getattr(self.task, name)
            if not (w >= 0.0 and np.isfinite(w)):
                raise ValueError(f"{name} must be finite and >= 0, got {w}")
        if self.task.heading_measure not in HEADING_MEASURES:
            raise ValueError(f"heading_measure must be one of {HEADING_MEASURES}, got {self.task.heading_measure!r}")
        if self.task.facing_measure not in FACING_MEASURES:
            raise ValueError(f"facing_measure must be one of {FACING_MEASURES}, got {self.task.facing_measure!r}")
        if not (self.task.facing_exponent >= 1.0 and np.isfinite(self.task.facing_exponent)):
            raise ValueError(f"facing_exponent must be finite and >= 1, got {self.task.facing_exponent}")
        if not (self.task.speed_overshoot >= 0.0 and np.isfinite(self.task.speed_overshoot)):
            raise ValueError(f"speed_overshoot must be a finite slope >= 0, got {self.task.speed_overshoot}")
        self.speed_control = sr is not None
        if not 0.0 <= self.task.clock_base < 1.0:
            raise ValueError(f"clock_base must be a share in [0, 1), got {self.task.clock_base}")
        if self.task.clock_base > 0 and not (self.task.clock_hz > 0 and sr is not None):
            raise ValueError("clock_base shapes how the gait clock follows the desired speed: "
                             "it needs clock_hz > 0 and speed_range")
        if self.task.energy_per_metre and not self.speed_control:
            raise ValueError("energy_per_metre divides the energy term by the desired speed: it needs speed_range")
        if self.task.beat_gate > 0 and not self.task.w_beat > 0:
            raise ValueError("beat_gate gates the beat term by the direction term: it needs w_beat > 0")
        if self.task.w_beat > 0 and not self.task.clock_hz > 0:
            raise ValueError("w_beat pays for beating at the gait clock's phase: it needs clock_hz > 0")
        if self.task.action_space not in ACTION_SPACES:
            raise ValueError(f"action_space must be one of {ACTION_SPACES}, got {self.task.action_space!r}")
        self.control_dt = self.sims[0].settings.control_dt
        self.generator = (StrokeGenerator(self.spec, self.task.generator_max_hz, self.control_dt,
                                          self.task.generator_coupling)
                          if self.task.action_space == "stroke_generator" else None)
        self.action_dim = n if self.generator is None else self.generator.action_dim
        self.generator_phase = np.zeros((num_envs, 0 if self.generator is None else self.generator.groups))
        self.obs_layout = L.gait_observation_layout(self.spec, clock=self.task.clock_hz > 0,
                                                    speed=self.speed_control,
                                                    generator=0 if self.generator is None else self.generator.groups)
        self.obs_dim = self.obs_layout.total
        self.q_layout, self.v_layout = self.sims[0].q_layout, self.sims[0].v_layout
        self.lower = np.array(self.spec.joint_lower)
        self.upper = np.array(self.spec.joint_upper)
        torque = np.array([j.torque_limit for j in self.spec.joints])
        self.energy_bound = self.task.energy_bound_scale * float(np.sum(torque * (self.upper - self.lower)))
        self.rng = np.random.default_rng(seed)
        N = num_envs
        self.q = np.zeros((N, self.sims[0].core.nq))
        self.v = np.zeros((N, self.sims[0].core.nv))
        self.com = np.zeros((N, 2))
        self.com_velocity = np.zeros((N, 2))
        self.last_action = np.full((N, n), 0.5)
        self.target = np.tile([1.0, 0.0], (N, 1))
        self.reference_speed = float(np.mean(sr)) if sr else 0.0
        self.desired_speed = np.full(N, self.reference_speed)
        self.clock_phase = np.zeros(N)   # speed control only: the summed gait-clock phase (rad)
        self.aid = np.zeros(N)
        self.applied_aid = np.zeros(N)
        self.vel_hist = np.zeros((N, self.task.velocity_window, 2))
        self.vel_count = np.zeros(N, dtype=int)
        self.steps = np.zeros(N, dtype=int)

    # -- helpers -----------------------------------------------------------------------------
    def action_to_targets(self, action: np.ndarray) -> np.ndarray:
        return self.lower + action * (self.upper - self.lower)

    def _refresh(self, i: int):
        s = self.sims[i]
        self.q[i] = s.core.q
        self.v[i] = s.core.v
        p, vel = s.core.com()
        self.com[i], self.com_velocity[i] = p, vel

    def _rotation(self) -> tuple[np.ndarray, np.ndarray]:
        """cos and sin of each root heading (N,)."""
        rot = self.q_layout.get(self.q, L.ROOT_ROTATION)
        return rot[:, 0], rot[:, 1]

    def alignment(self) -> np.ndarray:
        """forward . target per env (N,): the cosine of the heading error, read by the direction and heading terms."""
        c, s = self._rotation()
        return c * self.target[:, 0] + s * self.target[:, 1]

    def heading(self) -> np.ndarray:
        c, s = self._rotation()
        return np.arctan2(s, c)

    def joint_angles(self) -> np.ndarray:
        return self.q_layout.get(self.q, L.JOINT_ANGLES)

    def observe(self) -> np.ndarray:
        c, s = self._rotation()
        def to_local(w):  # rotate world vectors (N, 2) into the root frame
            return np.stack([c * w[:, 0] + s * w[:, 1], -s * w[:, 0] + c * w[:, 1]], axis=1)
        V = self.v_layout
        parts = {name: V.get(self.v, name) for name in (L.ROOT_LINEAR_VELOCITY, L.ROOT_ANGULAR_VELOCITY,
                                                         L.JOINT_VELOCITIES)}
        parts.update({L.COM_VELOCITY: to_local(self.com_velocity), L.JOINT_ANGLES: self.joint_angles(),
                      L.LAST_ACTION: self.last_action, L.TARGET_DIRECTION: to_local(self.target)})
        if self.speed_control:
            parts[L.DESIRED_SPEED] = self.desired_speed[:, None]
        if self.task.clock_hz > 0:
            phase = self.gait_phase()
            parts[L.GAIT_CLOCK] = np.stack([np.sin(phase), np.cos(phase)], axis=1)
        if self.generator is not None:
            parts[L.STROKE_GENERATOR] = self.generator.state(self.generator_phase)
        return self.obs_layout.pack(parts).astype(np.float32)

    def joint_command(self, action: np.ndarray) -> np.ndarray:
        """The joints' actions in [0, 1] (N, n) that ``action`` asks for now: the action itself, or with the
        stroke generator the joint actions its modulation gives at the current phases (nothing advances)."""
        a = np.clip(np.asarray(action, dtype=float).reshape(self.num_envs, self.action_dim), 0.0, 1.0)
        return a if self.generator is None else self.generator.joint_actions(self.generator_phase, a)

    def gait_phase(self) -> np.ndarray:
        """The gait clock's phase (rad, N) that the observation shows now."""
        if self.speed_control:
            return self.clock_phase
        return 2.0 * np.pi * self.task.clock_hz * self.control_dt * self.steps

    def clock_rate(self) -> np.ndarray:
        """The gait clock's angular rate now (rad/s, N): clock_hz, with speed control scaled by
        c + (1 - c) v_d / v_ref (c: clock_base)."""
        if not self.speed_control:
            return 2.0 * np.pi * self.task.clock_hz * np.ones(self.num_envs)
        return 2.0 * np.pi * gait_clock_hz(self.task.clock_hz, self.task.clock_base, self.desired_speed,
                                           self.reference_speed)

    def beat_locking(self) -> np.ndarray:
        """r_beat / w_beat (N): the cosine between the last joint's oscillator phase and the clock's."""
        x = self.joint_angles()[:, -1] - 0.5 * (self.lower[-1] + self.upper[-1])
        y = self.v_layout.get(self.v, L.JOINT_VELOCITIES)[:, -1] / self.clock_rate()
        phase = self.gait_phase()
        return (x * np.sin(phase) + y * np.cos(phase)) / np.sqrt(x * x + y * y + self.task.beat_eps ** 2)

    # -- episode control ---------------------------------------------------------------------
    def reset_one(self, i: int, options: dict | None = None):
        options = dict(options or {})
        rng = self.rng
        sim = self.sims[i]
        n = self.n_joints
        target = options.get("target_direction")
        if target is None:
            a = rng.uniform(-np.pi, np.pi)
            target = (np.cos(a), np.sin(a))
        target = np.asarray(target, float)
        norm = np.linalg.norm(target)
        if target.shape != (2,) or not np.isfinite(norm) or norm == 0:
            raise ValueError(f"target_direction must be a non-zero finite 2-vector, got {target}")
        self.target[i] = target / norm
        if self.speed_control:
            v = options.get("desired_speed")
            self.desired_speed[i] = rng.uniform(*self.task.speed_range) if v is None else self.check_speed(v)
        state = options.get("body_state")
        if state is not None:
            sim.set_state(state["q"], state["v"])
            if options.get("reset_fluid", True):
                sim.clear_fluid()
            self.last_action[i] = state.get("last_action", np.full(n, 0.5))
            if self.generator is not None:
                self.generator_phase[i] = state.get("generator_phase", 0.0)
        else:
            heading = options.get("heading")
            heading = rng.uniform(-np.pi, np.pi) if heading is None else float(heading)
            mid = 0.5 * (self.lower + self.upper)
            half = 0.5 * (self.upper - self.lower) * self.task.init_joint_fraction
            angles = np.clip(mid + rng.uniform(-1, 1, n) * half, self.lower, self.upper)
            V = self.v_layout
            vel = np.zeros(V.total)
            speed = rng.uniform(0, self.task.init_speed)
            direction = rng.uniform(-np.pi, np.pi)
            V.set(vel, L.ROOT_LINEAR_VELOCITY, (speed * np.cos(direction), speed * np.sin(direction)))
            V.set(vel, L.ROOT_ANGULAR_VELOCITY, rng.uniform(-1, 1) * self.task.init_angular_speed)
            if options.get("joint_angles") is not None:
                angles = np.asarray(options["joint_angles"], float)
                if angles.shape != (n,) or not np.all(np.isfinite(angles)):
                    raise ValueError(f"joint_angles must be {n} finite angles, got {angles}")
            if options.get("velocity") is not None:
                vel = np.asarray(options["velocity"], float)  # generalized: root (local vx, vy, w), joints
                if vel.shape != (sim.core.nv,) or not np.all(np.isfinite(vel)):
                    raise ValueError(f"velocity must be {sim.core.nv} finite numbers, got {vel}")
            pos = options.get("position", (0.0, 0.0))
            sim.reset(position=pos, heading=heading, joint_angles=angles, velocity=vel, clear_fluid=True)
            self.last_action[i] = np.where(self.upper > self.lower, (angles - self.lower) / np.maximum(self.upper - self.lower, 1e-12), 0.5)
        self._refresh(i)
        self.vel_hist[i] = 0.0
        self.vel_count[i] = 0
        self.steps[i] = 0
        self.clock_phase[i] = 0.0
        self.aid[i] = 0.0
        if self.generator is not None and state is None:
            self.generator_phase[i] = 0.0

    def check_speed(self, v) -> float:
        """A desired speed (m/s) as a float; ValueError when not finite and > 0 or without speed control."""
        if not self.speed_control:
            raise ValueError("this task has no speed control (TaskSettings.speed_range is None)")
        v = float(v)
        if not (np.isfinite(v) and v > 0.0):
            raise ValueError(f"desired speed must be a finite speed > 0 m/s, got {v}")
        return v

    def body_state(self, i: int) -> dict:
        state = {"q": self.q[i].copy(), "v": self.v[i].copy(), "last_action": self.last_action[i].copy()}
        if self.generator is not None:
            state["generator_phase"] = self.generator_phase[i].copy()
        return state

    def step(self, action: np.ndarray):
        action = np.asarray(action, dtype=float).reshape(self.num_envs, self.action_dim)
        if not np.all(np.isfinite(action)):
            raise ValueError("action contains NaN or Inf")
        action = np.clip(action, 0.0, 1.0)  # documented: out-of-range actions are clipped
        if self.generator is not None:   # the modulation's joint actions now; the phases move on
            action, self.generator_phase = (self.generator.joint_actions(self.generator_phase, action),
                                            self.generator.advance(self.generator_phase, action))
        b = self.task.action_smoothing
        if b < 1.0:  # the control actually sent to the PD servos, and observed as "last action"
            action = self.last_action + b * (action - self.last_action)
        joints_before = self.joint_angles().copy()
        aligned_before = self.alignment()
        self.applied_aid = self.aid.copy()
        rep = self.batch.step(self.action_to_targets(action), self.applied_aid)
        self.aid[:] = 0.0  # the aid is a per-step hook
        self.q, self.v, self.com, self.com_velocity = rep["q"], rep["v"], rep["com"], rep["com_velocity"]
        self.last_action = action
        self.steps += 1
        if self.speed_control:  # the rate of the step just taken: that step's desired speed
            self.clock_phase += self.clock_rate() * self.control_dt
        diverged = np.asarray(rep["diverged"], bool)
        # Averaged COM velocity over the last second (fewer frames right after a reset).
        w = self.task.velocity_window
        self.vel_hist[np.arange(self.num_envs), self.steps % w] = self.com_velocity
        self.vel_count = np.minimum(self.vel_count + 1, w)
        v_avg = self.vel_hist.sum(axis=1) / self.vel_count[:, None]
        c, s = self._rotation()
        forward = np.stack([c, s], axis=1)
        v_root = self.v_layout.get(self.v, L.ROOT_LINEAR_VELOCITY)
        root_vel_world = np.stack([c * v_root[:, 0] - s * v_root[:, 1], s * v_root[:, 0] + c * v_root[:, 1]], axis=1)
        r_velocity = np.sum(v_avg * forward, 1) + np.sum(root_vel_world * self.target, 1)
        if self.speed_control:
            over = np.maximum(0.0, r_velocity - 2.0 * self.desired_speed)
            r_velocity = r_velocity - (1.0 + self.task.speed_overshoot) * over
        aligned = self.alignment()
        r_direction = direction_term(aligned)
        power = np.asarray(rep["power"], float)
        r_energy = np.where(power >= self.energy_bound, -self.task.w_energy * (power - self.energy_bound), 0.0)
        if self.task.energy_per_metre:  # W / (m/s) = J/m: the same price per metre at every requested pace
            r_energy = r_energy / self.desired_speed
        r_explore = self.task.w_exploration * np.abs(self.joint_angles() - joints_before).sum(1)
        r_beat = self.task.w_beat * self.beat_locking() if self.task.w_beat > 0 else np.zeros(self.num_envs)
        if self.task.beat_gate > 0:
            r_beat = r_beat * r_direction ** self.task.beat_gate
        if self.task.heading_measure == "angle":   # error angles in [0, pi]: the same pay per degree turned
            gained = np.arccos(np.clip(aligned_before, -1.0, 1.0)) - np.arccos(np.clip(aligned, -1.0, 1.0))
            r_heading = self.task.w_heading * gained / (0.5 * np.pi)
        else:
            r_heading = self.task.w_heading * (aligned - aligned_before)
        measure, k = self.task.facing_measure, self.task.facing_exponent
        if measure == "heading":
            r_facing = self.task.w_facing * r_direction ** k
        else:
            pace = np.linalg.norm(v_avg, axis=1)
            travel = np.sum(v_avg * self.target, 1) / np.maximum(pace, 1e-9)
            r_travel = direction_term(travel) ** k * np.minimum(1.0, pace / self.desired_speed)
            r_facing = self.task.w_facing * (r_travel if measure == "travel" else 0.5 * (r_direction + r_travel))
        reward = r_velocity * r_direction + r_energy + r_explore + r_beat + r_heading + r_facing
        # A diverged simulation ends its episode; its numbers are replaced so no NaN leaves the env.
        obs = self.observe()
        bad = diverged | ~np.all(np.isfinite(obs), axis=1) | ~np.isfinite(reward)
        obs[bad] = 0.0
        reward = np.where(bad, 0.0, reward)
        terminated = bad
        truncated = (self.steps >= self.task.max_episode_steps) & ~terminated
        info = {
            "root_position": self.q_layout.get(self.q, L.ROOT_POSITION).copy(),
            "root_heading": self.heading(),
            "com_position": self.com.copy(),
            "aid_velocity": self.applied_aid.copy(),
            "forward_speed": v_root[:, 0].copy(),
            "speed_toward_target": np.sum(self.com_velocity * self.target, 1),
            "target_direction": self.target.copy(),
            "desired_speed": self.desired_speed.copy(),
            "reward_velocity": r_velocity, "reward_direction": r_direction,
            "reward_energy": r_energy, "reward_exploration": r_explore, "reward_beat": r_beat,
            "reward_heading": r_heading, "reward_facing": r_facing,
            "power": power,
            "substeps": np.asarray(rep["substeps"]),
            "solver_iters": np.asarray(rep["solver_iters_mean"]),
            "diverged": [rep["reason"][i] if bad[i] else "" for i in range(self.num_envs)],
        }
        for i in np.nonzero(bad)[0]:
            if not info["diverged"][i]:
                info["diverged"][i] = "non-finite observation or reward"
        return obs, reward.astype(np.float64), terminated, truncated, info
