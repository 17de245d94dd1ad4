"""Stage 1: swimmer simulation (C++ core), the gymnasium environment and its pictures."""
from swimkit.simulate.simulation import SimSettings, Simulation, SimulationBatch, lid_driven_cavity
from swimkit.simulate.swimmer_config import SwimmerConfigError, SwimmerSpec, available_swimmers, load_swimmer

__all__ = [
    "SimSettings", "Simulation", "SimulationBatch", "lid_driven_cavity",
    "SwimmerConfigError", "SwimmerSpec", "available_swimmers", "load_swimmer",
]
