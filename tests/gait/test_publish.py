import json

import pytest

from swimkit.gait.cli import build_parser, run_config_from_args
from swimkit.gait.publish import _check_run_folder, _reject_folder_options

BASE = ["train-gait", "--swimmer", "five_link", "--hydro", "simplified", "--steps", "65536", "--seed", "0",
        "--out", "RUN", "--resume", "--no-eval", "--no-progress"]


def _saved_run(tmp_path, extra):
    a = build_parser().parse_args(BASE + extra)
    run = tmp_path / "five_link_s0"
    run.mkdir()
    (run / "config.json").write_text(json.dumps(run_config_from_args(a, a.steps, a.seed, str(run)).to_dict()))
    return run


def test_publish_resumes_only_a_run_with_the_same_settings(tmp_path):
    run = _saved_run(tmp_path, ["--no-curriculum", "--clock-hz", "1.0"])
    _check_run_folder(run, BASE + ["--no-curriculum", "--clock-hz", "1.0"])  # a crashed publish resumes
    _check_run_folder(run, [t if t != "65536" else "131072" for t in BASE] + ["--no-curriculum", "--clock-hz", "1.0"])
    with pytest.raises(SystemExit, match="other settings"):
        _check_run_folder(run, BASE + ["--clock-hz", "1.0"])  # curriculum on: a different run


def test_publish_refuses_its_own_folder_options(tmp_path):
    for args in (["--out", "elsewhere"], ["--out=elsewhere"], ["--resume"]):
        with pytest.raises(SystemExit, match="--out/--resume"):
            _reject_folder_options(["--no-curriculum", *args])
    _reject_folder_options(["--no-curriculum", "--clock-hz", "1.0"])
    _check_run_folder(tmp_path / "none", BASE)  # no folder yet: a new run
