"""studies/gait/reward_parts.py: the reward's terms of a policy in the fluid, on a tiny grid."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_reward_parts_reports_every_term_and_the_energy_bound():
    out = subprocess.run([sys.executable, str(ROOT / "studies" / "gait" / "reward_parts.py"),
                          "models/five_link/gait_policy_simplified.pt", "--grid", "16", "--envs", "2", "--steps", "6"],
                         capture_output=True, text=True, check=True, cwd=ROOT).stdout
    r = json.loads(out.strip().splitlines()[-1])
    from swimkit.simulate import load_swimmer
    spec = load_swimmer("five_link")
    bound = 0.5 * sum(j.torque_limit * (u - l) for j, l, u in zip(spec.joints, spec.joint_lower, spec.joint_upper))
    assert r["swimmer"] == "five_link" and r["grid"] == 16
    assert r["energy_bound_w"] == pytest.approx(bound)
    assert 0.0 <= r["fraction_of_steps_energy_penalised"] <= 1.0 and r["mean_reward_energy"] <= 0.0
    assert 0.0 <= r["mean_reward_direction"] <= 1.0 and r["mean_reward_exploration"] >= 0.0


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(ROOT / "studies" / "gait" / "reward_parts.py"), *args],
                          capture_output=True, text=True, cwd=ROOT)


def test_reward_parts_asks_one_speed_and_the_tent_caps_the_velocity_term():
    # r_velocity peaks at 2 v_d: asked for a crawl, no step can be paid more than that.
    p = _run("models/five_link/gait_policy.pt", "--grid", "16", "--envs", "2", "--steps", "6", "--speed", "0.01")
    assert p.returncode == 0, p.stderr
    r = json.loads(p.stdout.strip().splitlines()[-1])
    assert r["desired_speed"] == 0.01
    assert r["mean_reward_velocity"] <= 2 * 0.01 + 1e-9


def test_reward_parts_refuses_a_speed_for_a_policy_without_the_input():
    p = _run("models/five_link/gait_policy_simplified.pt", "--grid", "16", "--envs", "2", "--steps", "2", "--speed", "0.1")
    assert p.returncode != 0 and "--speed" in p.stderr and "gait_policy_simplified.pt" in p.stderr


def test_reward_parts_refuses_a_start_stroke_for_a_run_not_started_at_one():
    p = _run("models/five_link/gait_policy.pt", "--grid", "16", "--envs", "2", "--steps", "6", "--start-stroke")
    assert p.returncode != 0 and "generator_start_hz" in p.stderr
