"""studies/evaluate/seed_rows.py: one row per seed's card, the DD row's pass rule, and bad paths named."""
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
STUDY = ROOT / "studies" / "evaluate" / "seed_rows.py"


def dd_card(tmp_path: Path, seed: int, speed: int, converge: int, published: bool) -> Path:
    card = {"swimmer": "four_link", "kind": "direct_distillation",
            "training": {"command": f"swimkit closed-loop-dd runs/dd/x --out runs/cl/x_s{seed} --seed {seed} --quiet"},
            "evaluation": {"speed_within_10pct": speed, "converge_within_1p2x": converge,
                           "heading_error_below_15deg": 16, "policy_speed_mean": 0.28, "dd_speed_mean": 0.27},
            "publish": {"published": published, "why": "w",
                        "body_summary": {"targets_missed": 1, "scenes": {"straight_050": "miss: bend", "path": "pass"}}}}
    path = tmp_path / f"card{seed}.json"
    path.write_text(json.dumps(card))
    return path


def test_each_card_gives_its_seed_counts_and_whether_the_dd_row_passes(tmp_path):
    cards = [dd_card(tmp_path, 0, 16, 14, True), dd_card(tmp_path, 1, 16, 13, False)]
    out = subprocess.run([sys.executable, str(STUDY), *map(str, cards), "--table"], capture_output=True, text=True,
                         check=True).stdout.splitlines()
    rows = [json.loads(line) for line in out[:2]]
    assert [r["seed"] for r in rows] == ["0", "1"] and rows[1]["run"] == "runs/cl/x_s1"
    assert [r["dd_row_passes"] for r in rows] == [True, False]
    assert rows[0]["scenes_missed"] == {"straight_050": "miss: bend"}
    assert "| four_link | `runs/cl/x_s1` (1) | 16 / 13 / 16 | 1 | straight_050 (bend) | refused |" in out


def test_a_missing_card_is_named(tmp_path):
    r = subprocess.run([sys.executable, str(STUDY), str(tmp_path / "nope.json")], capture_output=True, text=True)
    assert r.returncode != 0 and "nope.json" in r.stderr
