"""gait-publish trains the RunConfig the command line builds and records it whole next to the model."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

from swimkit.gait.cli import main
from swimkit.gait.config import read_config

TINY = ["--swimmer", "four_link", "--steps", "32", "--num-envs", "2", "--num-steps", "16", "--sim-threads", "1",
        "--set", "hidden_sizes=8,8", "--no-curriculum", "--clock-hz", "1.0", "--models", "published", "--no-video"]


def test_publish_records_the_run_config_and_refuses_a_folder_with_other_settings(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["gait-publish", *TINY]) == 0
    info = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    run = tmp_path / "runs/models/four_link_s0"
    rc = read_config(run)
    assert (rc.clock_hz, rc.ppo.hidden_sizes, rc.aids.curriculum, rc.ppo.total_steps) == (1.0, (8, 8), False, 32)
    published = tmp_path / "published/four_link/gait_policy.json"
    assert info["run_config"] == rc.to_dict() == json.loads(published.read_text())["run_config"]
    assert read_config(published) == rc == read_config(published.with_suffix(".pt"))
    assert info["command"] == f"swimkit train-gait --config {published.relative_to(tmp_path)}"
    assert info["env_steps"] == 32 and (published.parent / "gait_policy.onnx").exists()
    # other settings would resume (and publish) a different run: refused, naming the field
    with pytest.raises(SystemExit, match=r"clock_hz: 1\.0 -> 2\.0"):
        main(["gait-publish", *[t if t != "1.0" else "2.0" for t in TINY]])
    with pytest.raises(SystemExit, match="--from-run publishes that folder's recorded run"):
        main(["gait-publish", "--from-run", str(run), "--seed", "1"])
    assert main(["gait-publish", "--from-run", str(run), "--models", "again", "--no-video"]) == 0
    assert read_config(tmp_path / "again/four_link/gait_policy.json") == rc


def test_a_published_average_records_its_recipe_and_drops_the_shipped_learning_curve(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["gait-publish", *TINY]) == 0
    shipped = tmp_path / "published/four_link"
    assert (shipped / "learning_curve.png").is_file()
    run = Path("runs/models/four_link_s0")
    script = Path(__file__).resolve().parents[2] / "studies" / "gait" / "average_policies.py"
    subprocess.run([sys.executable, str(script), str(run), str(run), "--weight", "0.5", "--out", "avg"],
                   check=True, capture_output=True, cwd=tmp_path)
    assert main(["gait-publish", "--from-run", "avg", "--models", "published", "--no-video"]) == 0
    card = json.loads((shipped / "gait_policy.json").read_text())
    ckpt = run / "checkpoint.pt"
    assert card["command"] == f"studies/gait/average_policies.py {ckpt} {ckpt} --weight 0.5 --out avg"
    assert card["averaged_from"]["weight_b"] == 0.5 and card["averaged_from"]["a"] == str(ckpt)
    assert not (shipped / "learning_curve.png").exists()   # the trained policy's curve is not this one's
