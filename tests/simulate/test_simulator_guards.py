"""The C++ core defends itself: bad bodies and states raise ValueError, broken runs report divergence."""
import copy
import dataclasses
import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest
import yaml

from swimkit.layouts import ROOT_POSITION, body_q_layout
from swimkit.simulate import Simulation, SwimEnv, load_swimmer
from swimkit.simulate.swimmer_config import MAX_LENGTH, MIN_LENGTH, parse_swimmer

# four_legged as it was, rigid: its rest pose fits a 0.85 m window that its lowest joint limits leave
RIGID = "four_legged_rigid"


def _with_link(spec, i, **change):
    links = list(spec.links)
    links[i] = dataclasses.replace(links[i], **change)
    return dataclasses.replace(spec, links=tuple(links))


def _with_joint(spec, i, **change):
    joints = list(spec.joints)
    joints[i] = dataclasses.replace(joints[i], **change)
    return dataclasses.replace(spec, joints=tuple(joints))


@pytest.mark.parametrize("hydro", ["cfd", "simplified"])
@pytest.mark.parametrize("change, words", [
    (lambda s: _with_link(s, 0, radius=1e300), "total mass is not a positive finite number"),
    (lambda s: _with_link(s, 1, density=1e300, radius=1e10), "total mass is not a positive finite number"),
    (lambda s: _with_joint(s, 0, anchor=(1e300, 0.0)), "mass matrix is not finite and positive definite"),
    (lambda s: _with_link(s, 2, radius=0.0), "capsule radius must be positive"),
    (lambda s: _with_link(s, 2, a=(math.nan, 0.0)), "capsule end points must be finite"),
    (lambda s: _with_link(s, 0, density=-1.0), "density must be positive"),
    (lambda s: _with_joint(s, 1, kd=-1.0), "kp and kd must be finite and >= 0"),
    (lambda s: _with_joint(s, 1, lower=1.0, upper=-1.0), "limits must be finite with lower <= upper"),
])
def test_bodies_built_in_code_are_checked_by_the_core(hydro, change, words):
    spec = change(load_swimmer("alien"))  # bypasses the loader's bounds
    with pytest.raises(ValueError, match=words):
        Simulation(spec, hydro=hydro, grid=40)


def test_a_window_too_small_for_the_body_is_refused():
    with pytest.raises(ValueError, match="does not fit the fluid window"):
        Simulation("alien", hydro="cfd", grid=40, extent=0.5)
    Simulation("alien", hydro="simplified", extent=0.5)  # no grid, no window


def test_a_pose_that_leaves_the_window_ends_its_step_as_diverged():
    spec = load_swimmer(RIGID)
    sim = Simulation(spec, hydro="cfd", grid=40, extent=0.85)  # holds the rest pose (legs splayed), not every pose
    lower = np.array(spec.joint_lower)
    sim.reset(joint_angles=lower)
    report = sim.step(lower)
    assert report["diverged"] and report["reason"] == "body outside the fluid window"


def test_non_finite_reset_and_state_are_refused():
    sim = Simulation("five_link", hydro="cfd", grid=40)
    with pytest.raises(ValueError, match="must be finite"):
        sim.reset(position=(math.nan, 0.0))
    with pytest.raises(ValueError, match="must be finite"):
        sim.reset(joint_angles=[0.0, math.inf, 0.0, 0.0])
    q = sim.q
    body_q_layout(sim.spec).set(q, ROOT_POSITION, [math.nan, 0.0])
    with pytest.raises(ValueError, match="must be finite"):
        sim.set_state(q, sim.v)


def test_stepping_on_after_a_divergence_reports_it_and_never_crashes():
    # In a subprocess, so a crash fails this test instead of ending the suite.
    script = textwrap.dedent("""
        import numpy as np
        from swimkit.layouts import JOINT_VELOCITIES, ROOT_LINEAR_VELOCITY, body_v_layout
        from swimkit.simulate import Simulation
        for hydro in ("cfd", "simplified"):
            for big in (1e3, 1e10, 1e150, 1e300):
                sim = Simulation("five_link", hydro=hydro, grid=40)
                sim.reset()
                v, layout = np.zeros(sim.core.nv), body_v_layout(sim.spec)
                layout.set(v, ROOT_LINEAR_VELOCITY, [big, 0.0])
                layout.set(v, JOINT_VELOCITIES, [-big, 0.0, 0.0, 0.0])
                sim.set_state(sim.q, v)
                first = sim.step(np.zeros(4))
                assert first["diverged"] and first["reason"], (hydro, big, first)
                for _ in range(5):  # each later step either diverges again, with a reason, or is finite
                    r = sim.step(np.zeros(4))
                    assert r["reason"] if r["diverged"] else np.all(np.isfinite(sim.q)) and np.all(np.isfinite(sim.v))
    """)
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]


def _scaled(name, length=None, density=None, gains=None):
    data = yaml.safe_load(open(load_swimmer(name).source))
    if length is not None:
        f = length / load_swimmer(name).total_length
        for link in data["links"]:
            cap = link["capsule"]
            cap.update({"from": [x * f for x in cap["from"]], "to": [x * f for x in cap["to"]], "radius": cap["radius"] * f})
        for j in data["joints"]:
            j["anchor"] = [x * f for x in j["anchor"]]
    if density is not None:
        data["density"] = density
        for link in data["links"]:
            link.pop("density", None)
    if gains is not None:
        for j in data["joints"]:
            j.update(zip(("kp", "kd", "torque_limit"), gains))
    return parse_swimmer(copy.deepcopy(data), f"{name}-edited.yaml")


@pytest.mark.parametrize("name", ["five_link", "alien"])
@pytest.mark.parametrize("length, density, gains", [
    (MIN_LENGTH * 1.001, 10.0, None), (MIN_LENGTH * 1.001, 30000.0, (1e7, 1e6, 1e7)),
    (MAX_LENGTH * 0.999, 30000.0, (1e7, 1e6, 1e7)), (MAX_LENGTH * 0.999, 10.0, (0.0, 0.0, 1e-4)),
    (None, 10.0, (1e7, 0.0, 1e7)),
])
def test_swimmers_at_the_bounds_simulate(name, length, density, gains):
    spec = _scaled(name, length, density, gains)
    for hydro in ("cfd", "simplified"):
        env = SwimEnv(spec, hydro=hydro, grid=40, max_episode_steps=30)
        obs, _ = env.reset(seed=0)
        assert np.all(np.isfinite(obs))
        rng = np.random.default_rng(0)
        for _ in range(30):
            obs, reward, terminated, truncated, info = env.step(rng.uniform(0, 1, env.action_space.shape))
            assert np.all(np.isfinite(obs)) and np.isfinite(reward)
            if terminated:
                assert info["diverged"]
                break
