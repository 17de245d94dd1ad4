"""Python face of the C++ simulation core: one swimmer in water, and batches stepped on threads."""
from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from swimkit import _sim
from swimkit.layouts import JOINT_ANGLES, body_q_layout, body_v_layout
from swimkit.simulate.swimmer_config import SwimmerSpec, load_swimmer

HYDRO_MODELS = ("cfd", "simplified")


@dataclass
class SimSettings:
    """Numerical settings. The defaults are the ones validated by `make validate-sim` and used by
    `make bench-sim`; change them and re-run both."""

    hydro: str = "cfd"                # "cfd": grid fluid, two-way coupled; "simplified": surface drag only
    grid: int = 80                    # cells per side
    extent: float | None = None       # domain side (m); default 3x the swimmer's length
    fluid_density: float = 1000.0     # kg/m^2 (2D)
    viscosity: float = 1e-6           # m^2/s (water)
    control_dt: float = 1.0 / 30.0    # s
    cfl: float = 1.0                  # every fluid sub-step keeps max speed * dt <= cfl * dx
    max_substeps: int = 64            # per control step (the last one takes what remains)
    min_face_fraction: float = 0.1    # water fractions below this count as solid (cut-cell slivers)
    advection: str = "maccormack"     # or "semi_lagrangian"
    solver_tol: float = 1e-6          # relative residual of the coupled pressure solve
    solver_max_iters: int = 200
    simplified_substeps: int = 4
    drag_normal: float = 1.0
    drag_tangent: float = 0.05
    divergence_speed: float = 100.0
    simd: bool = True                 # AVX2 advection where the CPU has it; False: scalar (same numbers)
    trace: bool = False               # per-sub-step diagnostics in each step's report["trace"]

    def to_core(self, spec: SwimmerSpec):
        if self.hydro not in HYDRO_MODELS:
            raise ValueError(f"hydro must be one of {HYDRO_MODELS}, got {self.hydro!r}")
        if self.advection not in ("maccormack", "semi_lagrangian"):
            raise ValueError(f"advection must be 'maccormack' or 'semi_lagrangian', got {self.advection!r}")
        if int(self.grid) < 8:
            raise ValueError(f"grid must be at least 8 cells per side, got {self.grid}")
        s = _sim.SimSettings()
        for key, value in asdict(self).items():
            if key in ("hydro", "advection", "extent"):
                continue
            setattr(s, key, value)
        s.hydro = _sim.Hydro.cfd if self.hydro == "cfd" else _sim.Hydro.simplified
        s.advection = getattr(_sim.Advection, self.advection)
        s.extent = float(self.extent) if self.extent else 3.0 * spec.total_length
        return s


class Simulation:
    """One swimmer. Hinge targets are joint angles (rad) for the stable PD controllers. ``q`` and ``v``
    are the body's generalized position and velocity, laid out as ``q_layout`` and ``v_layout``."""

    def __init__(self, swimmer: str | SwimmerSpec = "five_link", settings: SimSettings | None = None, **overrides):
        self.spec = swimmer if isinstance(swimmer, SwimmerSpec) else load_swimmer(swimmer)
        self.settings = settings or SimSettings()
        for k, v in overrides.items():
            if not hasattr(self.settings, k):
                raise TypeError(f"unknown simulation setting {k!r}")
            setattr(self.settings, k, v)
        self.core = _sim.Simulation(self.spec.to_core(), self.settings.to_core(self.spec))
        self.q_layout = body_q_layout(self.spec)
        self.v_layout = body_v_layout(self.spec)
        self.last_report: dict = {}

    # -- state -------------------------------------------------------------------------------
    def reset(self, position=(0.0, 0.0), heading=0.0, joint_angles=None, velocity=None, clear_fluid=True):
        n = self.spec.num_joints
        angles = np.zeros(n) if joint_angles is None else np.asarray(joint_angles, float)
        vel = np.zeros(self.core.nv) if velocity is None else np.asarray(velocity, float)
        self.core.reset(np.array([position[0], position[1], heading], float), angles, vel, clear_fluid)

    def step(self, hinge_targets, aid_velocity: float = 0.0) -> dict:
        self.last_report = self.core.step(np.asarray(hinge_targets, float), float(aid_velocity))
        return self.last_report

    @property
    def q(self) -> np.ndarray:
        return np.array(self.core.q)

    @property
    def v(self) -> np.ndarray:
        return np.array(self.core.v)

    def set_state(self, q, v):
        self.core.set_state(np.asarray(q, float), np.asarray(v, float))

    def clear_fluid(self):
        self.core.clear_fluid()

    def root_pose(self) -> np.ndarray:
        return np.array(self.core.root_pose())

    def joint_angles(self) -> np.ndarray:
        return self.q_layout.get(self.q, JOINT_ANGLES)

    def link_poses(self) -> np.ndarray:
        return self.core.link_poses()

    def com(self) -> tuple[np.ndarray, np.ndarray]:
        p, v = self.core.com()
        return np.array(p), np.array(v)

    def kinetic_energy(self) -> dict:
        return {"body": self.core.body_energy(), "fluid": self.core.fluid_energy()}

    # -- fluid fields for plotting ---------------------------------------------------------
    def fluid_fields(self) -> dict:
        """MAC velocities u (nx+1, ny), v (nx, ny+1), corner vorticity (nx+1, ny+1), indexed [i, j]."""
        ox, oy = self.core.fluid_origin()
        return {
            "origin": (ox, oy),
            "dx": self.core.dx,
            "u": self.core.fluid_u(),
            "v": self.core.fluid_v(),
            "vorticity": self.core.vorticity(),
            "pressure": self.core.pressure(),
        }


class SimulationBatch:
    """N independent simulations stepped together by C++ threads with the GIL released."""

    def __init__(self, sims: list[Simulation], threads: int = 2):
        self.sims = sims
        self.core = _sim.SimBatch([s.core for s in sims], int(threads))

    def step(self, hinge_targets: np.ndarray, aid_velocity: np.ndarray | None = None) -> dict:
        n, j = len(self.sims), self.sims[0].spec.num_joints
        targets = np.asarray(hinge_targets, float)
        if targets.shape != (n, j):
            raise ValueError(f"hinge_targets must have shape ({n}, {j}) (simulations, joints), got {targets.shape}")
        aid = np.zeros(n) if aid_velocity is None else np.asarray(aid_velocity, float)
        if aid.shape != (n,):
            raise ValueError(f"aid_velocity must have shape ({n},), got {aid.shape}")
        return self.core.step(targets, aid)


def lid_driven_cavity(reynolds: float = 100.0, resolution: int = 64, t_end: float = 30.0, cfl: float = 0.5,
                      advection: str = "maccormack", tol: float = 1e-6) -> dict:
    """Runs the unit lid-driven cavity to steady state with the swimmers' fluid solver."""
    return _sim.cavity_run(int(resolution), float(reynolds), float(t_end), float(cfl), getattr(_sim.Advection, advection), tol)
