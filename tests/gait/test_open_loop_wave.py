"""studies/gait/open_loop_wave.py: a prescribed travelling wave measured like a policy, on a tiny grid."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

from swimkit.simulate.swimmer_config import config_path

ROOT = Path(__file__).resolve().parents[2]
STUDY = ROOT / "studies" / "gait" / "open_loop_wave.py"


def run(*args: str) -> list[dict]:
    out = subprocess.run([sys.executable, str(STUDY), *args], capture_output=True, text=True, check=True,
                         cwd=ROOT).stdout
    return [json.loads(line) for line in out.strip().splitlines()]


def test_wave_is_measured_at_its_own_beat_and_a_wider_wave_swims_faster():
    rows = run("five_link", "--hz", "1", "--amp", "0.2", "1", "--lag", "1.6", "--grids", "24", "--seconds", "3",
               "--threads", "1")
    assert [(r["grid"], r["hz"], r["amp"]) for r in rows] == [(24, 1.0, 0.2), (24, 1.0, 1.0)]
    small, wide = rows
    for r in rows:
        assert abs(r["stroke_hz"] - 1.0) < 0.15 and not r["diverged"]   # the spectral peak finds the prescribed beat
    assert wide["tail_joint_pp_rad"] > 3 * small["tail_joint_pp_rad"]
    assert wide["cruise_speed_m_s"] > small["cruise_speed_m_s"] and wide["amplitude_m"] > small["amplitude_m"]


def test_bad_amplitude_is_refused_by_name():
    p = subprocess.run([sys.executable, str(STUDY), "five_link", "--amp", "1.5"], capture_output=True, text=True,
                       cwd=ROOT)
    assert p.returncode != 0 and "--amp" in p.stderr


def _study():
    import importlib.util
    spec = importlib.util.spec_from_file_location("open_loop_wave", STUDY)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_stroke_pattern_is_refused_for_a_body_without_limbs():
    p = subprocess.run([sys.executable, str(STUDY), "five_link", "--pattern", "stroke"], capture_output=True,
                       text=True, cwd=ROOT)
    assert p.returncode != 0 and "--pattern stroke" in p.stderr and "five_link" in p.stderr


def test_turns_are_measured_unwrapped():
    import numpy as np

    study = _study()
    dt = 1 / 30
    t = np.arange(301) * dt
    heading = np.angle(np.exp(1j * np.radians(40.0) * t))[:, None]    # 40 deg/s left, wrapped to (-pi, pi]
    turned, rate = study.turn_measures(heading, dt, 4.0, 150)
    np.testing.assert_allclose(turned, 160.0, atol=1e-6)               # past 180 deg would need the unwrap
    np.testing.assert_allclose(rate, 40.0, atol=1e-6)
    heading = np.concatenate([heading, -heading], 1)
    assert study.turn_measures(heading, dt, 9.0, 150)[0][1] < -359


def test_right_amp_out_of_range_is_refused_by_name():
    p = subprocess.run([sys.executable, str(STUDY), "four_legged", "--pattern", "stroke", "--right-amp", "1.5"],
                       capture_output=True, text=True, cwd=ROOT)
    assert p.returncode != 0 and "--right-amp" in p.stderr


def test_a_skewed_stroke_rises_over_its_share_of_the_period():
    import numpy as np

    study = _study()
    t = np.linspace(0.0, 2.0, 401)[:, None]                 # two periods at 1 Hz
    phase = 2 * np.pi * t
    np.testing.assert_allclose(study.skewed_phase(phase, np.array([0.5])), phase, atol=1e-12)
    y = np.sin(study.skewed_phase(phase, np.array([0.25])))[:, 0]
    rising = np.diff(y) > 0
    assert abs(rising.mean() - 0.25) < 0.02                 # a quarter of the time rising, the rest falling
    assert np.max(np.abs(np.diff(y))) < 0.1                 # and no jump at the periods' ends
    assert y.max() == pytest.approx(1.0, abs=1e-3) and y.min() == pytest.approx(-1.0, abs=1e-3)


def test_scaled_limbs_are_longer_and_stronger_and_still_checked():
    study = _study()
    rigid = str(config_path("four_legged_rigid"))     # one root link: every other link is a limb's
    base = study.scaled_limbs(rigid, 1.0, 1.0)
    big = study.scaled_limbs(rigid, 1.5, 2.0)
    assert [l.length for l in big.links[1:]] == pytest.approx([1.5 * l.length for l in base.links[1:]])
    assert big.links[0].length == pytest.approx(base.links[0].length)       # the root keeps its size
    for jb, j in zip(base.joints, big.joints):
        on_root = j.parent == base.links[0].name
        assert j.torque_limit == pytest.approx((2.0 if on_root else 1.0) * jb.torque_limit)
        assert j.anchor == pytest.approx(jb.anchor if on_root else tuple(1.5 * x for x in jb.anchor))
    p = subprocess.run([sys.executable, str(STUDY), rigid, "--pattern", "stroke", "--limb-length", "3"],
                       capture_output=True, text=True, cwd=ROOT)
    assert p.returncode != 0 and "--limb-length" in p.stderr and "four_legged_rigid.yaml" in p.stderr
    p = subprocess.run([sys.executable, str(STUDY), "fourlegged", "--pattern", "stroke"], capture_output=True,
                       text=True, cwd=ROOT)
    assert p.returncode != 0 and "unknown swimmer 'fourlegged'" in p.stderr and "--limb" not in p.stderr
