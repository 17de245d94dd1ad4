import os
import signal
import numpy as np
import pytest

from swimkit.simulate import SimSettings, Simulation, SimulationBatch, lid_driven_cavity
from swimkit.simulate.gaits import traveling_wave
from swimkit.simulate.validate import GHIA_U, GHIA_Y, check_energy, check_isotropy


def _swim(sim, steps):
    for k in range(steps):
        rep = sim.step(traveling_wave(sim.spec, k / 30.0))
        assert not rep["diverged"], rep["reason"]
    return rep


def test_cavity_matches_ghia_at_coarse_resolution():
    r = lid_driven_cavity(reynolds=100, resolution=32, t_end=20.0)
    u = np.interp(GHIA_Y, r["y"], r["u_centre"])
    assert np.max(np.abs(u - GHIA_U)) < 0.02
    assert r["change_rate"] < 1e-3  # close to steady


def test_cavity_rejects_bad_parameters():
    with pytest.raises(ValueError):
        lid_driven_cavity(reynolds=-1.0, resolution=32)
    with pytest.raises(ValueError):
        lid_driven_cavity(reynolds=100.0, resolution=7)


@pytest.mark.parametrize("hydro", ["cfd", "simplified"])
def test_travelling_wave_swims_forward(hydro):
    sim = Simulation("five_link", hydro=hydro, grid=40)
    sim.reset()
    start = sim.com()[0]
    _swim(sim, 60)
    assert sim.com()[0][0] - start[0] > 0.05


@pytest.mark.parametrize("swimmer", ["five_link", "four_legged"])
def test_centre_of_mass_matches_the_link_geometry(swimmer):
    # The simulator reads the COM off its kinematics; here it is rebuilt from the link poses and the
    # capsules' own mass properties (rectangle + two half discs, centre at the segment midpoint), and
    # its velocity is checked against a central difference of the positions.
    sim = Simulation(swimmer, hydro="simplified")
    sim.reset(heading=0.7)
    coms, vels = [], []
    for k in range(40):
        sim.step(traveling_wave(sim.spec, k / 30.0) if swimmer == "five_link" else np.full(sim.spec.num_joints, 0.3 + 0.2 * np.sin(k / 5)))
        c, v = sim.com()
        coms.append(c)
        vels.append(v)
    poses = sim.link_poses()
    mass, moment = 0.0, np.zeros(2)
    for link, (x, y, th) in zip(sim.spec.links, poses):
        a, b = np.asarray(link.a, float), np.asarray(link.b, float)
        m = link.density * (2 * link.radius * np.linalg.norm(b - a) + np.pi * link.radius ** 2)
        mid = 0.5 * (a + b)
        rot = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
        mass += m
        moment += m * (np.array([x, y]) + rot @ mid)
    np.testing.assert_allclose(coms[-1], moment / mass, atol=1e-12)
    np.testing.assert_allclose(mass, sim.core.total_mass, rtol=1e-12)
    dt = 1.0 / 30.0
    fd = (np.array(coms[-1]) - np.array(coms[-3])) / (2 * dt)
    assert np.linalg.norm(fd) > 1e-3  # it moves
    np.testing.assert_allclose(vels[-2], fd, rtol=0.1, atol=2e-3)


def test_fluid_window_follows_the_swimmer():
    sim = Simulation("five_link", hydro="cfd", grid=40)
    sim.reset()
    origin0 = np.array(sim.core.fluid_origin())
    _swim(sim, 90)
    origin1 = np.array(sim.core.fluid_origin())
    com = sim.com()[0]
    extent = 40 * sim.core.dx
    assert origin1[0] > origin0[0]  # it moved along with the swimmer
    centre = origin1 + 0.5 * extent
    assert np.all(np.abs(com - centre) <= sim.core.dx)  # and re-centred to within a cell


def test_passive_glide_energy_never_grows():
    row = check_energy(grid=40, seconds=0.7)
    assert row["pass"], row
    assert row["energy_end"] < row["energy_start"]


def test_glide_is_heading_isotropic():
    # At 40 cells the capsules are about one cell thick; isotropy is a claim about the default grid.
    row = check_isotropy(grid=80, seconds=0.5, headings=(0.0, 45.0))
    assert row["spread"] < 0.05, row


def test_coupled_solver_converges_and_wake_forms():
    sim = Simulation("four_link", hydro="cfd", grid=40)
    sim.reset()
    rep = _swim(sim, 30)
    assert 0 < rep["solver_iters_mean"] < sim.settings.solver_max_iters
    w = sim.fluid_fields()["vorticity"]
    assert np.isfinite(w).all() and np.abs(w).max() > 1.0


@pytest.mark.parametrize("grid, most", [(40, 16), (41, 30), (80, 16)])
def test_multigrid_keeps_iterations_low_on_any_grid(grid, most):
    # 40² and 80² coarsen to 5²; 41² is odd and has a single level, which the coarsest-level
    # smoother then carries alone (with too few sweeps it took 39-46 iterations instead of 18-24).
    sim = Simulation("five_link", hydro="cfd", grid=grid)
    sim.reset(heading=0.4)
    iters = [sim.step(traveling_wave(sim.spec, k / 30.0))["solver_iters_mean"] for k in range(10)]
    assert 0 < np.mean(iters) <= most


def test_simd_kernels_give_the_scalar_numbers():
    # The AVX2 advection does the scalar code's operations in the same order: identical results,
    # whichever kernel the CPU gets (a reordered sum or an FMA would show here within a few steps).
    runs = []
    for simd in (True, False):
        sim = Simulation("five_link", SimSettings(grid=80, simd=simd))
        sim.reset(heading=0.4)
        _swim(sim, 90)
        runs.append((sim.q, sim.fluid_fields()["u"], sim.fluid_fields()["v"]))
    for a, b in zip(*runs):
        np.testing.assert_array_equal(a, b)
    assert np.abs(runs[0][1]).max() > 0.01  # a flow worth comparing


def test_reset_clears_fluid_on_demand():
    sim = Simulation("four_link", hydro="cfd", grid=40)
    sim.reset()
    _swim(sim, 10)
    assert np.abs(sim.fluid_fields()["u"]).max() > 0
    sim.clear_fluid()
    assert np.abs(sim.fluid_fields()["u"]).max() == 0


def test_batch_equals_sequential_and_is_deterministic():
    sims = [Simulation("four_link", hydro="cfd", grid=40) for _ in range(3)]
    ref = [Simulation("four_link", hydro="cfd", grid=40) for _ in range(3)]
    for i, (a, b) in enumerate(zip(sims, ref)):
        a.reset(heading=0.4 * i)
        b.reset(heading=0.4 * i)
    batch = SimulationBatch(sims, threads=2)
    for k in range(12):
        targets = np.tile(traveling_wave(sims[0].spec, k / 30.0), (3, 1))
        out = batch.step(targets)
        for b in ref:
            b.step(targets[0])
    for i in range(3):
        np.testing.assert_array_equal(out["q"][i], ref[i].q)
        np.testing.assert_array_equal(sims[i].fluid_fields()["u"], ref[i].fluid_fields()["u"])


def test_batch_keeps_stepping_in_a_forked_child():
    # The batch's worker threads exist only in the process that started them; a forked child (as
    # multiprocessing's fork start method makes) must step with threads of its own, not hang.
    sims = [Simulation("four_link", hydro="simplified") for _ in range(4)]
    batch = SimulationBatch(sims, threads=2)
    targets = np.zeros((4, sims[0].spec.num_joints))
    batch.step(targets)
    pid = os.fork()
    if pid == 0:  # child: exit 0 only if two more steps complete; a hang is cut off by the alarm
        signal.alarm(60)
        try:
            batch.step(targets)
            batch.step(targets)
            os._exit(0)
        except BaseException:
            os._exit(1)
    _, status = os.waitpid(pid, 0)
    assert os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0
    batch.step(targets)  # the parent's pool is untouched


def test_batch_rejects_wrong_shapes():
    sims = [Simulation("four_link", hydro="simplified") for _ in range(2)]
    batch = SimulationBatch(sims, threads=2)
    with pytest.raises(ValueError, match="hinge_targets"):
        batch.step(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="aid_velocity"):
        batch.step(np.zeros((2, 3)), np.zeros(5))


def test_settings_are_checked():
    with pytest.raises(ValueError, match="hydro"):
        Simulation("four_link", hydro="lattice_boltzmann")
    with pytest.raises(TypeError, match="unknown simulation setting"):
        Simulation("four_link", warp_speed=9)
    with pytest.raises(ValueError, match="grid"):
        Simulation("four_link", SimSettings(grid=2))


def test_divergence_is_reported_not_crashed():
    sim = Simulation("five_link", hydro="simplified", divergence_speed=0.01)
    sim.reset()
    rep = sim.step(traveling_wave(sim.spec, 0.25))
    assert rep["diverged"] and "divergence" in rep["reason"]
