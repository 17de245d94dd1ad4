"""The SB3 comparison study (studies/gait/): pairing by seed, the statistics, the non-inferiority
verdict, and the per-seed lines compare.py keeps."""
import json
import math
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "studies" / "gait"))
import compare  # noqa: E402
import compare_stats  # noqa: E402
from compare_stats import paired_summary, read_results  # noqa: E402


def _line(seed, ours, sb3, steps=1000, overrides=("learning_rate=3e-4",), rate=(200.0, 100.0)):
    d = {"env": "swimkit/Swim-v0:five_link:simplified", "steps": steps, "seed": seed,
         "ours": {"eval_return_mean": ours, "env_steps_per_s": rate[0]},
         "sb3": {"eval_return_mean": sb3, "env_steps_per_s": rate[1]}}
    if overrides is not None:
        d["overrides"] = list(overrides)
    return json.dumps(d)


def test_seeds_pair_up_and_a_later_line_replaces_an_earlier_one(tmp_path):
    f = tmp_path / "log.txt"
    f.write_text("\n".join([
        "make: echo", _line(1, 10.0, 9.0, overrides=None), _line(0, 5.0, 1.0),
        '{"cut off', _line(1, 12.0, 9.0), _line(2, 3.0, 3.0)]) + "\n")
    r = read_results([f])
    assert [x["seed"] for x in r] == [0, 1, 2]
    assert r[1]["ours"]["eval_return_mean"] == 12.0


def test_mixed_budgets_or_overrides_are_refused(tmp_path):
    f = tmp_path / "a.jsonl"
    f.write_text(_line(0, 1.0, 1.0) + "\n" + _line(1, 1.0, 1.0, steps=2000) + "\n")
    with pytest.raises(ValueError, match="a.jsonl:2"):
        read_results([f])
    f.write_text(_line(0, 1.0, 1.0) + "\n" + _line(1, 1.0, 1.0, overrides=["vf_coef=1.0"]) + "\n")
    with pytest.raises(ValueError, match="overrides"):
        read_results([f])


def test_statistics_match_the_formulas():
    # Differences 1, 2, 3, 4: mean 2.5, sd sqrt(5/3), t = 2.5 / (sd / 2).
    r = [json.loads(_line(s, 10.0 + s + 1, 10.0)) for s in range(4)]
    s = paired_summary(r, margin=0.0)
    sd = math.sqrt(5.0 / 3.0)
    assert s["diff_mean"] == 2.5 and s["diff_sd"] == pytest.approx(sd, abs=1e-3)
    assert s["t"] == pytest.approx(2.5 / (sd / 2.0), abs=1e-3)
    assert s["ours_ahead_seeds"] == 4 and s["faster_seeds"] == 4
    assert s["non_inferior"]


def test_non_inferiority_needs_the_lower_bound_inside_the_margin():
    # Ours 1 point behind on every seed but one, SB3 at 50: a 5 % margin is 2.5 points.
    diffs = [-1.0, -1.5, -0.5, -1.2, -0.8, -1.0, 0.2, -1.1]
    r = [json.loads(_line(s, 50.0 + d, 50.0)) for s, d in enumerate(diffs)]
    assert paired_summary(r, margin=0.05)["non_inferior"]
    assert not paired_summary(r, margin=0.01)["non_inferior"]
    with pytest.raises(ValueError, match="at least 3 seeds"):
        paired_summary(r[:2])


def test_cli_prints_one_json_line_and_reports_bad_input(tmp_path, capsys):
    f = tmp_path / "results.jsonl"
    f.write_text("\n".join(_line(s, 50.0 + s % 2, 50.0) for s in range(5)) + "\n")
    assert compare_stats.main([str(f)]) == 0
    out = json.loads(capsys.readouterr().out.strip())
    assert out["n"] == 5 and out["seeds"] == [0, 1, 2, 3, 4]
    with pytest.raises(SystemExit, match="No such file"):
        compare_stats.main([str(tmp_path / "missing.jsonl")])


def test_compare_keeps_every_seed_line_with_its_runs(tmp_path, monkeypatch, capsys):
    # The trainers themselves are exercised elsewhere; here the config compare.py hands them and
    # what it does with their result.
    seen = []

    def fake(rc, side, overrides):
        seen.append((rc, side, overrides))
        return json.loads(_line(rc.ppo.seed, 50.0 + rc.ppo.seed, 50.0))

    monkeypatch.setattr(compare, "run_compare", fake)
    out = tmp_path / "cmp"
    for seed in (0, 1, 2):
        assert compare.main(["--swimmer", "five_link", "--seed", str(seed), "--out", str(out),
                             "--set", "learning_rate=3e-4"]) == 0
    rc, side, overrides = seen[-1]
    assert (rc.ppo.total_steps, rc.ppo.learning_rate, rc.out, side) == (200_000, 3e-4, str(out / "five_link_ours_s2"), "both")
    assert overrides == ["learning_rate=3e-4"]
    printed = [json.loads(x) for x in capsys.readouterr().out.split("\n") if x.strip()]
    kept = read_results([out / "results.jsonl"])
    assert [d["seed"] for d in printed] == [0, 1, 2] and kept == printed
