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
