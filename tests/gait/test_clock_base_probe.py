"""studies/gait/clock_base_probe.py: a trained policy swum on a clock with another base, on a tiny grid."""
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
STUDY = ROOT / "studies" / "gait" / "clock_base_probe.py"


def _run(*args):
    return subprocess.run([sys.executable, str(STUDY), *args], capture_output=True, text=True, cwd=ROOT)


def test_each_base_offers_the_slow_request_a_faster_clock_and_the_middle_the_same():
    out = _run("models/four_link/gait_policy.pt", "--bases", "0", "0.5", "--grid", "16", "--seconds", "1",
               "--directions", "4")
    assert out.returncode == 0, out.stderr
    rows = {(r["clock_base"], r["speed_name"]): r for r in map(json.loads, out.stdout.split("\n")[:-1])}
    assert len(rows) == 6
    # four_link: clock 1 Hz, speeds 0.1-0.5 m/s, so slow / cruise / fast ask 0.5 / 1 / 1.5 x the middle.
    assert [rows[0.0, s]["clock_hz"] for s in ("slow", "cruise", "fast")] == [0.5, 1.0, 1.5]
    assert [rows[0.5, s]["clock_hz"] for s in ("slow", "cruise", "fast")] == [0.75, 1.0, 1.25]
    for r in rows.values():
        assert r["worst_direction_speed_m_s"] <= r["best_direction_speed_m_s"]
        assert 0 <= r["turned_in_time"] <= 4


def test_a_policy_without_a_speed_input_is_refused_by_name():
    out = _run("models/four_link/gait_policy_simplified.pt", "--grid", "16")
    assert out.returncode != 0 and "gait_policy_simplified.pt" in out.stderr and "speed input" in out.stderr
