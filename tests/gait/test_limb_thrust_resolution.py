"""studies/gait/limb_thrust_resolution.py: a prescribed limb stroke, free and held, on a tiny grid."""
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
STUDY = ROOT / "studies" / "gait" / "limb_thrust_resolution.py"


def run(*args: str) -> list[dict]:
    out = subprocess.run([sys.executable, str(STUDY), *args], capture_output=True, text=True, check=True,
                         cwd=ROOT).stdout
    return [json.loads(line) for line in out.strip().splitlines()]


def test_thicker_limbs_on_one_cell_size_and_a_held_body_that_stays_put():
    args = ("--bodies", "four_legged_rigid", "--grids", "24", "--strokes", "2", "--hz", "2")
    rows = run(*args, "--thickness", "1", "2")
    assert [(r["body"], r["grid"], r["thickness"]) for r in rows] == [("four_legged_rigid", 24, 1.0),
                                                                       ("four_legged_rigid", 24, 2.0)]
    thin, thick = rows
    assert thin["cell_m"] == thick["cell_m"]                                  # one window for every thickness
    assert abs(thick["limb_radius_cells"] - 2 * thin["limb_radius_cells"]) < 0.02
    assert thick["free_mass_kg_per_m"] > thin["free_mass_kg_per_m"]           # same density, thicker limbs
    for r in rows:
        assert len(r["speed_per_stroke_m_s"]) == len(r["thrust_per_stroke_n_per_m"]) == 2
        assert r["held_mass_kg_per_m"] > 100 * r["free_mass_kg_per_m"]
        # the tether holds: the held body moves far less than the free one swims
        assert r["held_speed_m_s"] < 0.1 * max(abs(v) for v in r["speed_per_stroke_m_s"])
    untimed = lambda rs: [{k: v for k, v in r.items() if k != "wall_s"} for r in rs]  # noqa: E731
    assert untimed(run(*args, "--thickness", "2")) == untimed(rows[1:])      # the same numbers again


def test_a_body_without_limbs_is_refused_by_name():
    p = subprocess.run([sys.executable, str(STUDY), "--bodies", "five_link", "--grids", "24"], capture_output=True,
                       text=True, cwd=ROOT)
    assert p.returncode != 0 and "five_link" in p.stderr and "limbs" in p.stderr
