import json

import pytest

from swimkit.gait.cli import build_parser, run_config_from_args
from swimkit.gait.publish import _check_run_folder, _reject_folder_options, aid_arguments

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


@pytest.mark.parametrize("extra", [
    [],
    ["--no-curriculum", "--no-slerp"],
    ["--aid", "aid_mode=push", "--aid", "goal_spread=0", "--no-retry", "--aid", "stage_steps=16384"],
    ["--aid", "aid_clip=true", "--no-init-variation", "--no-gait-priors", "--aid", "forward_axis=0,1"],
])
def test_recorded_command_recreates_the_aids(extra):
    # The training command written next to a published model must rebuild the same AidConfig.
    a = build_parser().parse_args(BASE + extra)
    rc = run_config_from_args(a, a.steps, a.seed, "RUN")
    saved = json.loads(json.dumps(rc.to_dict()))
    args = aid_arguments(saved["aids"], a.steps, rc.ppo.batch_size)
    b = build_parser().parse_args(BASE + args)
    assert run_config_from_args(b, b.steps, b.seed, "RUN").aids == rc.aids
    assert ("--aid" in args) == ("--aid" in extra)  # defaults and the automatic stage_steps stay implicit


def test_bad_aid_values_stop_the_command_line_with_a_message():
    for bad, field in (("aid_mode=pull", "aid_mode"), ("goal_spread=-1", "goal_spread")):
        a = build_parser().parse_args(BASE + ["--aid", bad])
        with pytest.raises(SystemExit, match=field):
            run_config_from_args(a, a.steps, a.seed, "RUN")
