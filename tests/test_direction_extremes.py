"""studies/gait/direction_extremes.py: the worst and best direction of each evaluation, and the ceiling over many."""
import json
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "studies" / "gait" / "direction_extremes.py"


def evaluation_write(folder: Path, speeds: dict[float, float]) -> None:
    """A 16-direction assess.jsonl at one request (cruise, from rest) with the given speed per direction."""
    folder.mkdir()
    lines = [{"swimmer": "s", "start": "rest", "speed_name": "cruise", "desired_speed_m_s": 0.1,
              "direction_deg": 22.5 * k, "speed_toward_target_m_s": speeds.get(22.5 * k, 0.05),
              "turn_time_s": 0.1 * k, "cruise_speed_m_s": 0.06} for k in range(16)]
    lines.append({"verdict": {}})
    (folder / "assess.jsonl").write_text("".join(json.dumps(x) + "\n" for x in lines))


def test_direction_extremes_names_each_evaluations_extremes_and_the_highest_worst(tmp_path):
    evaluation_write(tmp_path / "a", {0.0: 0.08, 180.0: 0.02})
    evaluation_write(tmp_path / "b", {45.0: 0.06, 247.5: 0.03})
    (tmp_path / "c").mkdir()  # no evaluation: skipped, named
    done = subprocess.run([sys.executable, str(SCRIPT), str(tmp_path / "a"), str(tmp_path / "b"), str(tmp_path / "c")],
                          capture_output=True, text=True, check=True)
    lines = [json.loads(x) for x in done.stdout.splitlines()]
    a, b, over = lines
    assert (a["best"]["direction_deg"], a["worst"]["direction_deg"]) == (0.0, 180.0)
    assert a["worst_over_best"] == 0.25 and a["worst_needed_m_s"] == 0.04
    assert a["worst"]["turn_time_s"] == 0.8
    assert (b["best"]["direction_deg"], b["worst"]["direction_deg"]) == (45.0, 247.5)
    assert over["over_folders"] == 2 and over["highest_worst_m_s"] == 0.03
    assert over["highest_worst_folder"] == str(tmp_path / "b") and over["best_m_s_range"] == [0.06, 0.08]
    assert "c: no assess.jsonl" in done.stderr
