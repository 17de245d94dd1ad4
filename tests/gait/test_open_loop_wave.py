"""studies/gait/open_loop_wave.py: a prescribed travelling wave measured like a policy, on a tiny grid."""
import json
import subprocess
import sys
from pathlib import Path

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


def test_limb_strokes_mirror_left_and_right_and_hold_the_tail():
    import numpy as np
    from swimkit.simulate.swimmer_config import load_swimmer

    study = _study()
    legs = study.limb_layout(load_swimmer("four_legged"))   # hip, knee per leg: FL, FR, BL, BR
    np.testing.assert_array_equal(legs[0], [0, 1] * 4)
    np.testing.assert_array_equal(legs[1], [0, 0, 0, 0, 1, 1, 1, 1])
    np.testing.assert_array_equal(legs[2], [1, 1, -1, -1] * 2)
    one = np.ones(1)
    a = study.stroke_actions(0.5 * one, one, 0.8 * one, 3.0 * one, legs, 0.7)[0]
    np.testing.assert_allclose(a[2:4], 1 - a[0:2])                  # the right front leg mirrors the left
    np.testing.assert_allclose(a[0], 0.5 + 0.5 * np.sin(2 * np.pi * 0.5 * 0.7))
    np.testing.assert_allclose(a[1], 0.5 + 0.5 * np.sin(2 * np.pi * 0.5 * 0.7 - 0.8))   # the knee lags its hip
    np.testing.assert_allclose(a[4], 0.5 + 0.5 * np.sin(2 * np.pi * 0.5 * 0.7 - 3.0))   # the back pair lags
    arms = study.limb_layout(load_swimmer("alien"))         # shoulders, elbows, then the midline tail
    b = study.stroke_actions(one, one, one, one, arms, 0.3)[0]
    np.testing.assert_allclose(b[4:], 0.5)
    np.testing.assert_allclose(b[2:4], 1 - b[0:2])


def test_stroke_pattern_is_refused_for_a_body_without_limbs():
    p = subprocess.run([sys.executable, str(STUDY), "five_link", "--pattern", "stroke"], capture_output=True,
                       text=True, cwd=ROOT)
    assert p.returncode != 0 and "--pattern stroke" in p.stderr and "five_link" in p.stderr


def test_lopsided_stroke_scales_the_right_limbs_and_turns_are_measured_unwrapped():
    import numpy as np
    from swimkit.simulate.swimmer_config import load_swimmer

    study = _study()
    legs = study.limb_layout(load_swimmer("four_legged"))
    one = np.ones(1)
    args = (0.5 * one, one, 0.8 * one, 3.0 * one, legs, 0.7)
    sym, held, same = (study.stroke_actions(*args, right_amp=r * one)[0] for r in (1.0, 0.0, -1.0))
    np.testing.assert_allclose(sym, study.stroke_actions(*args)[0])   # 1 is the mirrored default
    np.testing.assert_allclose(held[2:4], 0.5)                         # 0 holds the right front leg
    np.testing.assert_allclose(held[:2], sym[:2])                      # and leaves the left one alone
    np.testing.assert_allclose(same[2:4], same[0:2])                   # -1: the left stroke, unmirrored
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
