"""gait-publish trains the RunConfig the command line builds and records it whole next to the model."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

from swimkit.evaluate.cli import main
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


def _record(policy: Path, st, turned: int, on_course: int = 4) -> dict:
    """An evaluation record as ``assess_run`` writes it, for ``policy`` under settings ``st``: every
    request held and every worst/best 0.6, ``turned`` of the directions faced in time."""
    import hashlib
    from dataclasses import asdict

    summary = [{"start": start, "speed_name": name, "directions": st.directions, "desired_speed_m_s": v,
                "mean_cruise_speed_m_s": v, "speed_error": 0.0, "worst_over_best": 0.6, "turned_in_time": turned,
                "on_course": on_course, "strouhal": 0.3}
               for start in ("rest", "steady") for name, v in (("slow", 0.05), ("cruise", 0.1), ("fast", 0.15))]
    return {"policy": str(policy), "policy_sha256": hashlib.sha256(policy.read_bytes()).hexdigest(),
            "grid_trained": 80, "speed_range": [0.03, 0.17], "summary": summary,
            "verdict": {"settings": asdict(st), "frequency_rises_with_speed": True}}


def test_if_better_refuses_a_candidate_that_loses_on_the_held_out_directions(tmp_path, monkeypatch):
    """The 16-direction score favours the candidate, the 15 held-out directions the shipped policy: a
    candidate picked on the 16 can fit them, so it is refused; scoring as well on both, it is published
    and its card keeps both held-out scores. (The evaluations are cached records: ``_assessment`` reuses
    a record made for exactly this file and these settings.)"""
    from swimkit.evaluate.assess import AssessSettings
    from swimkit.evaluate.gait_publish import held_out_settings, publish_if_better

    monkeypatch.chdir(tmp_path)
    assert main(["gait-publish", *TINY]) == 0
    shipped = tmp_path / "published/four_link"
    script = Path(__file__).resolve().parents[2] / "studies" / "gait" / "average_policies.py"
    run = Path("runs/models/four_link_s0")
    subprocess.run([sys.executable, str(script), str(run), str(run), "--weight", "0.5", "--out", "cand"],
                   check=True, capture_output=True, cwd=tmp_path)
    st = AssessSettings(directions=16)
    ho = held_out_settings(st)
    assert ho.directions == 15 and held_out_settings(AssessSettings(directions=1)).directions == 1

    def cache(folder: str, policy: Path, s, turned: int) -> None:
        Path(folder).mkdir(exist_ok=True)
        (Path(folder) / "assess.json").write_text(json.dumps(_record(policy, s, turned)))

    cand, old = Path("cand/checkpoint.pt"), shipped / "gait_policy.pt"
    cache("cand", cand, st, 15)                                  # all five targets on the 16 directions
    cache("cand/shipped_eval", old, st, 13)                      # four
    cache("cand/held_out_eval", cand, ho, 14)                    # four (15 of 15 are needed)
    cache("cand/shipped_held_out_eval", old, ho, 15)             # five
    res = publish_if_better(Path("cand"), Path("published"), st, video=False, log=lambda m: None)
    assert res["score_new"][0] == 5 and res["score_shipped"][0] == 4 and not res["published"]
    assert res["score_held_out_new"][0] == 4 and res["score_held_out_shipped"][0] == 5
    assert "on 15 held-out directions" in res["why"]
    assert json.loads((shipped / "gait_policy.json").read_text())["command"].startswith("swimkit train-gait")

    cache("cand/held_out_eval", cand, ho, 15)                    # as good as the shipped one there
    res = publish_if_better(Path("cand"), Path("published"), st, video=False, log=lambda m: None)
    assert res["published"]
    card = json.loads((shipped / "gait_eval.json").read_text())
    assert card["held_out"] == {"new": res["score_held_out_new"], "shipped": res["score_held_out_shipped"]}
    assert card["held_out"]["new"] == card["held_out"]["shipped"] and card["held_out"]["new"][0] == 5
    assert json.loads((shipped / "gait_policy.json").read_text())["averaged_from"]["weight_b"] == 0.5
