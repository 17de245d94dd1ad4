"""Every vector layout in swimkit, by name: the one place where a slice offset is written.

Takes a swimmer (a ``SwimmerSpec`` from ``swimkit.simulate.swimmer_config``, or just its joint count)
and hands on ``Layout``s, ordered named ``Slice``s whose sizes follow from the swimmer:

    body_q_layout          generalized position of the planar-root body (the C++ core's order)
    body_v_layout          generalized velocity (root velocity in the root frame, as Pinocchio's planar joint)
    gait_observation_layout  the gait policy's observation = gait state ++ gait control
    controller_state_layout / controller_control_layout / action_layout
                           the vectors of each controller contract kind (docs/controller_contract.md)
    phase_recurrent_layout motion matching's recurrent phase state

A layout reads (``get``), writes (``set``) and assembles (``pack``) its slices on the last axis of numpy
arrays and torch tensors, and converts to and from the contract's metadata text ``name:offset:size;...``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterator, Mapping, NamedTuple, Tuple, Union

# -- slice names (shared by the simulator, the gait task, the contract and the runtime) --------------
ROOT_POSITION = "root_position"                  # 2: world x, y (m)
ROOT_ROTATION = "root_rotation"                  # 2: cos, sin of the heading
ROOT_LINEAR_VELOCITY = "root_linear_velocity"    # 2: root frame, m/s
ROOT_ANGULAR_VELOCITY = "root_angular_velocity"  # 1: rad/s
COM_VELOCITY = "com_velocity"                    # 2: centre-of-mass velocity, root frame, m/s
JOINT_ANGLES = "joint_angles"                    # n: hinge angles, rad, joint order of the swimmer config
JOINT_VELOCITIES = "joint_velocities"            # n: rad/s
LAST_ACTION = "last_action"                      # n: actuator control last sent, in [0, 1]
TARGET_DIRECTION = "target_direction"            # 2: unit vector, root frame
DESIRED_SPEED = "desired_speed"                  # 1: m/s the swimmer is asked to hold (contract 3)
GAIT_CLOCK = "gait_clock"                        # 2: sin, cos of 2 pi f t, t from the episode start
JOINT_TARGETS = "joint_targets"                  # n: action in [0, 1], PD target lower + a (upper - lower)
PAST_TRAJECTORY = "past_trajectory"              # 4 per past sample
DESIRED_TRAJECTORY = "desired_trajectory"        # 4 per future sample
SAMPLE_POSITION = "position"                     # 2: one trajectory sample's root position, current root frame
SAMPLE_VELOCITY = "velocity"                     # 2: its root velocity
PHASE_SIN = "phase_sin"                          # C: A sin 2πψ per periodic-autoencoder channel
PHASE_COS = "phase_cos"                          # C: A cos 2πψ
PHASE_FREQUENCY = "phase_frequency"              # C: Hz, the rate ψ advances at
STROKE_GENERATOR = "stroke_generator"            # 2G: the stroke generator's state, stroke_generator_layout
STROKE_SIN = "stroke_sin"                        # G: sin of each joint group's oscillator phase
STROKE_COS = "stroke_cos"                        # G: cos of it
STROKE_MODULATION = "stroke_modulation"          # 4G: a stroke-generator policy's action, stroke_modulation_layout
STROKE_AMPLITUDE = "stroke_amplitude"            # G: in [0, 1], share of the group's half range
STROKE_FREQUENCY = "stroke_frequency"            # G: in [0, 1], share of the generator's top frequency
STROKE_PHASE_OFFSET = "stroke_phase_offset"      # G: in [0, 1], -pi .. pi added to the oscillator's phase
STROKE_BIAS = "stroke_bias"                      # G: in [0, 1], -1 .. 1 of the half range, the swing's centre

KIND_DIRECT_DISTILLATION = "direct_distillation"
KIND_MOTION_MATCHING = "motion_matching"
KIND_GAIT_POLICY = "gait_policy"
KINDS = (KIND_DIRECT_DISTILLATION, KIND_MOTION_MATCHING, KIND_GAIT_POLICY)


class Slice(NamedTuple):
    """``size`` entries from ``start`` on the last axis (a tuple: equal to ``(name, start, size)``)."""
    name: str
    start: int
    size: int

    @property
    def stop(self) -> int:
        return self.start + self.size

    @property
    def slice(self) -> slice:
        return slice(self.start, self.stop)


def _is_torch(x: Any) -> bool:
    return type(x).__module__.split(".")[0] == "torch"


@dataclass(frozen=True)
class Layout:
    """Named slices of a vector, in order. Built contiguous by ``of``; ``parse`` keeps what a file says
    so that the contract checker can report gaps and overlaps."""
    slices: Tuple[Slice, ...] = ()

    @staticmethod
    def of(*sizes: Tuple[str, int]) -> "Layout":
        out, start = [], 0
        for name, size in sizes:
            if size < 0:
                raise ValueError(f"slice {name!r} has negative size {size}")
            out.append(Slice(name, start, int(size)))
            start += int(size)
        names = [s.name for s in out]
        if len(set(names)) != len(names):
            raise ValueError(f"duplicate slice names in {names}")
        return Layout(tuple(out))

    @staticmethod
    def parse(text: str) -> "Layout":
        """The contract's ``name:offset:size;...`` (ValueError when an item is not three fields)."""
        out = []
        for item in filter(None, text.split(";")):
            name, start, size = item.split(":")
            out.append(Slice(name, int(start), int(size)))
        return Layout(tuple(out))

    def to_metadata(self) -> str:
        return ";".join(f"{s.name}:{s.start}:{s.size}" for s in self.slices)

    def __add__(self, other: "Layout") -> "Layout":
        """This layout followed by ``other`` (its slices shifted to start after this one)."""
        return Layout.of(*[(s.name, s.size) for s in self.slices + other.slices])

    @property
    def total(self) -> int:
        return max((s.stop for s in self.slices), default=0)

    @property
    def names(self) -> list[str]:
        return [s.name for s in self.slices]

    def __iter__(self) -> Iterator[Slice]:
        return iter(self.slices)

    def __len__(self) -> int:
        return len(self.slices)

    def __contains__(self, name: object) -> bool:
        return any(s.name == name for s in self.slices)

    def __getitem__(self, key: Union[str, int]) -> Slice:
        if isinstance(key, int):
            return self.slices[key]
        for s in self.slices:
            if s.name == key:
                return s
        raise KeyError(f"no slice {key!r} in layout ({', '.join(self.names) or 'empty'})")

    def size(self, name: str, default: int = -1) -> int:
        return self[name].size if name in self else default

    def get(self, vec: Any, name: str) -> Any:
        """``vec[..., slice]``: a view for numpy, a Slice node in an exported torch graph."""
        return vec[..., self[name].slice]

    def set(self, vec: Any, name: str, value: Any) -> None:
        vec[..., self[name].slice] = value

    def pack(self, parts: Mapping[str, Any]) -> Any:
        """One vector from every slice's value (numpy arrays or torch tensors, same leading shape)."""
        missing = [n for n in self.names if n not in parts]
        extra = [n for n in parts if n not in self]
        if missing or extra:
            raise ValueError(f"pack: missing slices {missing}, unknown slices {extra}")
        values = [parts[s.name] for s in self.slices]
        torch_values = bool(values) and _is_torch(values[0])
        if torch_values:
            import torch
        # While torch traces a graph for export the widths are fixed by the traced inputs; reading them
        # would only put constants into the trace.
        if not (torch_values and torch.jit.is_tracing()):
            for s, v in zip(self.slices, values):
                if v.shape[-1] != s.size:
                    raise ValueError(f"pack: slice {s.name!r} has size {s.size}, got a value of width {v.shape[-1]}")
        if torch_values:
            return torch.cat(values, dim=-1)
        import numpy as np
        return np.concatenate(values, axis=-1)


def _joints(swimmer: Any) -> int:
    """The joint count of a ``SwimmerSpec`` (or anything with ``num_joints``) or an int."""
    n = swimmer if isinstance(swimmer, int) else getattr(swimmer, "num_joints", None)
    if not isinstance(n, int) or n < 0:
        raise ValueError(f"need a swimmer spec or a joint count, got {swimmer!r}")
    return n


# -- the planar-root body (swimkit._sim: Pinocchio's planar root joint, then one hinge per joint) -----
def body_q_layout(swimmer: Any) -> Layout:
    """q = (x, y, cos θ, sin θ, joint angles in the config's joint order); the C++ core places hinge k at
    q index 4 + k (tests/test_layouts.py checks it against the binding's hinge q indices)."""
    return Layout.of((ROOT_POSITION, 2), (ROOT_ROTATION, 2), (JOINT_ANGLES, _joints(swimmer)))


def body_v_layout(swimmer: Any) -> Layout:
    """v = (root vx, vy in the root frame, ω, joint rates)."""
    return Layout.of((ROOT_LINEAR_VELOCITY, 2), (ROOT_ANGULAR_VELOCITY, 1), (JOINT_VELOCITIES, _joints(swimmer)))


# -- controller contract vectors -----------------------------------------------------------------------
def body_state_layout(swimmer: Any) -> Layout:
    """The contract's state: what every controller kind sees of the body (all in the root frame)."""
    n = _joints(swimmer)
    return Layout.of((ROOT_LINEAR_VELOCITY, 2), (ROOT_ANGULAR_VELOCITY, 1), (COM_VELOCITY, 2),
                     (JOINT_ANGLES, n), (JOINT_VELOCITIES, n))


def gait_state_layout(swimmer: Any, last_action: bool = True) -> Layout:
    """A gait policy's state: the body state and (thesis) the last actuator control."""
    extra = [(LAST_ACTION, _joints(swimmer))] if last_action else []
    return body_state_layout(swimmer) + Layout.of(*extra)


def steering_control_layout(speed: bool = False) -> Layout:
    """The target direction and, for a speed-conditioned controller, the desired speed."""
    return Layout.of((TARGET_DIRECTION, 2), *([(DESIRED_SPEED, 1)] if speed else []))


def gait_control_layout(clock: bool = False, speed: bool = False) -> Layout:
    """A gait policy's control: the steering control and, with a gait clock, its (sin, cos)."""
    return steering_control_layout(speed) + Layout.of(*([(GAIT_CLOCK, 2)] if clock else []))


def gait_observation_layout(swimmer: Any, clock: bool = False, last_action: bool = True,
                            speed: bool = False, generator: int = 0) -> Layout:
    """What the gait policy observes (swimkit.simulate.task): its state followed by its control, so the
    exported graph's input is ``concat(state, control)``; a stroke-generator policy (``generator``
    joint groups, 0: none) also observes the generator's state, last, its graph's ``recurrent_in``."""
    extra = Layout.of((STROKE_GENERATOR, stroke_generator_layout(generator).total)) if generator else Layout()
    return gait_state_layout(swimmer, last_action) + gait_control_layout(clock, speed) + extra


def stroke_generator_layout(groups: int) -> Layout:
    """The stroke generator's state (``swimkit.simulate.stroke_generator``): per joint group the sine and
    cosine of its oscillator's phase."""
    return Layout.of((STROKE_SIN, groups), (STROKE_COS, groups))


def stroke_modulation_layout(groups: int) -> Layout:
    """A stroke-generator policy's action: per joint group, four numbers in [0, 1]."""
    return Layout.of((STROKE_AMPLITUDE, groups), (STROKE_FREQUENCY, groups), (STROKE_PHASE_OFFSET, groups),
                     (STROKE_BIAS, groups))


TRAJECTORY_SAMPLE = Layout.of((SAMPLE_POSITION, 2), (SAMPLE_VELOCITY, 2))


def controller_state_layout(kind: str, swimmer: Any, last_action: bool = True) -> Layout:
    _check_kind(kind)
    return gait_state_layout(swimmer, last_action) if kind == KIND_GAIT_POLICY else body_state_layout(swimmer)


def controller_control_layout(kind: str, clock: bool = False, past_samples: int = 0,
                              future_samples: int = 0, speed: bool = False) -> Layout:
    """Control of a contract kind: motion matching takes its past and desired trajectories (4 numbers a
    sample, ``TRAJECTORY_SAMPLE``), the other kinds a target direction and, speed-conditioned, a desired
    speed (gait policies also the clock)."""
    _check_kind(kind)
    if kind == KIND_MOTION_MATCHING:
        if future_samples < 1:
            raise ValueError("motion matching needs at least one future trajectory sample")
        w = TRAJECTORY_SAMPLE.total
        return Layout.of(*([(PAST_TRAJECTORY, w * past_samples)] if past_samples else []),
                         (DESIRED_TRAJECTORY, w * future_samples))
    return gait_control_layout(clock, speed) if kind == KIND_GAIT_POLICY else steering_control_layout(speed)


def phase_recurrent_layout(channels: int) -> Layout:
    """A motion-matching controller's recurrent state: its periodic-autoencoder phase features and
    frequencies (``swimkit.distil.phase``), advanced by the graph itself every control step."""
    if channels < 1:
        raise ValueError(f"need at least one phase channel, got {channels}")
    return Layout.of((PHASE_SIN, channels), (PHASE_COS, channels), (PHASE_FREQUENCY, channels))


def action_layout(swimmer: Any) -> Layout:
    """A gait policy's action: one normalised PD target per joint."""
    return Layout.of((JOINT_TARGETS, _joints(swimmer)))


def _check_kind(kind: str) -> None:
    if kind not in KINDS:
        raise ValueError(f"unknown controller kind {kind!r}; one of {', '.join(KINDS)}")

