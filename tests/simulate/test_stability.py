"""The stability suite's seeded miniature, its traces and its deterministic replay."""
import numpy as np
import pytest

from swimkit.simulate import SimSettings, Simulation, stability

SWIMMERS = ["five_link", "four_link", "goldfish", "alien", "four_legged", "four_legged_rigid"]


@pytest.mark.parametrize("swimmer", SWIMMERS)
def test_random_actuation_miniature_has_no_divergence(swimmer):
    row = stability.random_actuation(swimmer, grid=40, sims=4, steps=150, seed=3)
    assert row["control_steps"] == 600
    assert row["divergences"] == 0, row["failures"][:1]
    assert row["unconverged_substeps"] == 0
    assert 0.0 < row["max_cfl"] <= 1.0 + 1e-9  # sub-steps keep every sub-step within CFL 1


@pytest.mark.parametrize("grid, steps", [(80, 150), (160, 40)])
def test_four_legged_on_finer_grids_has_no_divergence(grid, steps):
    # its legs overlap the torso: the slivers between them were what diverged
    row = stability.random_actuation("four_legged", grid=grid, sims=4, steps=steps, seed=1)
    assert row["divergences"] == 0, row["failures"][:1]
    assert row["max_cfl"] <= 1.0 + 1e-9


@pytest.mark.parametrize("swimmer", ["five_link", "four_legged"])
def test_passive_energy_never_grows(swimmer):
    row = stability.passive_energy(swimmer, grid=40, seconds=1.0, seed=2)
    assert row["initial_energy"] > 0.0
    assert row["final_energy"] < row["initial_energy"]  # water takes energy from the kicked body
    assert row["passed"], row


def test_trace_reports_each_substep_consistently():
    sim = Simulation("five_link", SimSettings(grid=40, trace=True))
    sim.reset(joint_angles=[0.3, -0.3, 0.3, -0.3], velocity=[0.5, 0.0, 1.0, 9.0, -9.0, 9.0, -9.0])
    rep = sim.step([-0.3, 0.3, -0.3, 0.3])
    trace = rep["trace"]
    assert len(trace) == rep["substeps"] >= 2
    dx = sim.core.dx
    for before, t in zip(trace, trace[1:]):
        # a sub-step's CFL is taken from the speeds the previous one left
        assert t["cfl"] * dx / t["dt"] >= max(before["water_speed"], before["solid_speed"]) - 1e-12
    for t in trace:
        assert 0.0 < t["cfl"] <= sim.settings.cfl + 1e-9
        assert t["solver_converged"] == (t["solver_residual"] <= sim.settings.solver_tol)
        assert 0.0 < t["min_fraction"] <= 1.0 and t["min_pivot"] > 0.0 and t["mt_condition"] >= 1.0
    assert sum(t["dt"] for t in trace) == pytest.approx(sim.settings.control_dt)
    plain = Simulation("five_link", SimSettings(grid=40))
    plain.reset(joint_angles=[0.3, -0.3, 0.3, -0.3], velocity=[0.5, 0.0, 1.0, 9.0, -9.0, 9.0, -9.0])
    plain.step([-0.3, 0.3, -0.3, 0.3])
    np.testing.assert_array_equal(plain.q, sim.q)  # tracing observes, it does not change the numbers


def test_replay_reproduces_a_recorded_divergence():
    # A divergence limit far below real speeds makes every run "diverge": the record must replay it.
    row = stability.random_actuation("four_link", grid=40, sims=2, steps=30, seed=5,
                                     overrides={"divergence_speed": 0.05})
    assert row["divergences"] >= 1
    rec = row["failures"][0]
    rows = stability.replay(rec)
    assert rows[-1]["control_step"] == rec["control_step"]
    assert rows[-1]["diverged"] == rec["reason"]
