"""Gait policies are contract controllers of kind gait_policy: the shipped files pass the checker, a
re-export from the checkpoint gives the torch policy's actions, and the checker rejects what breaks the
kind's rules."""
import json
from pathlib import Path

import numpy as np
import onnx
import onnxruntime as ort
import pytest

from swimkit import layouts as L
from swimkit.layouts import Layout
from swimkit.export import contract as C
from swimkit.export.checker import check_controller, main as checker_main
from swimkit.gait.export import FrozenPolicy, export_onnx
from swimkit.gait.drivers import task_settings_for
from swimkit.simulate import SwimEnv
from swimkit.simulate.swimmer_config import load_swimmer

MODELS = Path(__file__).resolve().parents[2] / "models"
SHIPPED = sorted(MODELS.glob("*/gait_policy.onnx"))


def _meta(path):
    return {p.key: p.value for p in onnx.load(str(path)).metadata_props}


def test_six_gait_policies_are_shipped():
    assert {p.parent.name for p in SHIPPED} == {"four_link", "five_link", "goldfish", "alien", "four_legged",
                                                "four_legged_rigid"}


@pytest.mark.parametrize("profile", ["barracuda", "sentis"])
def test_shipped_gait_policies_pass_the_checker(profile, capsys):
    assert checker_main([str(p) for p in SHIPPED] + ["--profile", profile]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out == [f"{p}: conforms ({profile})" for p in SHIPPED]


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.parent.name)
def test_shipped_file_matches_its_checkpoint(path):
    pol = FrozenPolicy.load(path.with_suffix(".pt"))
    meta = _meta(path)
    rc = pol.run_config
    # shipped files keep the version they were written with while readers accept it
    assert meta[C.META_KIND] == C.KIND_GAIT_POLICY
    assert C.GAIT_POLICY_SINCE <= int(meta[C.META_CONTRACT_VERSION]) <= C.CONTRACT_VERSION
    assert meta[C.META_SWIMMER] == rc["swimmer"] and meta[C.META_HYDRO] == rc["hydro"]
    control = Layout.parse(meta[C.META_CONTROL_LAYOUT])
    speed_range = rc.get("speed_range")
    assert (L.DESIRED_SPEED in control) == (speed_range is not None)
    if speed_range is not None:
        assert [float(x) for x in meta[C.META_SPEED_RANGE].split(",")] == pytest.approx(list(speed_range))
    assert float(meta[C.META_GAIT_CLOCK_HZ]) == float(rc.get("clock_hz", 0.0))
    assert float(meta[C.META_ACTION_SMOOTHING]) == float(rc.get("action_smoothing", 1.0))
    assert float(meta[C.META_CONTROL_RATE]) == pytest.approx(30.0)


def test_reexport_gives_the_torch_actions_on_visited_observations(tmp_path):
    """five_link: observations from a real rollout of the policy, fed to the ONNX file as the contract's
    state and control, give the checkpoint's actions."""
    pol = FrozenPolicy.load(MODELS / "five_link" / "gait_policy.pt")
    res = export_onnx(pol, tmp_path / "gait_policy.onnx")
    assert res["max_abs_diff"] < 1e-5 and check_controller(str(tmp_path / "gait_policy.onnx")) == []
    rc = pol.run_config
    env = SwimEnv(rc["swimmer"], hydro=rc["hydro"], grid=rc["grid"], task_settings=task_settings_for(rc))
    obs, _ = env.reset(seed=4, options={"target_direction": [0.0, 1.0]})
    seen = []
    for _ in range(40):
        seen.append(obs)
        obs, *_ = env.step(pol.act(obs)[0])
    seen = np.array(seen, np.float32)
    meta = _meta(tmp_path / "gait_policy.onnx")
    state, control = L.Layout.parse(meta[C.META_STATE_LAYOUT]), L.Layout.parse(meta[C.META_CONTROL_LAYOUT])
    O = env.observation_layout
    feeds = {C.INPUT_STATE: state.pack({k: O.get(seen, k) for k in state.names}),
             C.INPUT_CONTROL: control.pack({k: O.get(seen, k) for k in control.names})}
    sess = ort.InferenceSession(str(tmp_path / "gait_policy.onnx"), providers=["CPUExecutionProvider"])
    onnx_actions = sess.run([C.OUTPUT_ACTION], feeds)[0]
    torch_actions = pol.act(seen)
    assert onnx_actions.shape == (40, env.action_space.shape[0])
    np.testing.assert_allclose(onnx_actions, torch_actions, atol=1e-5)
    assert np.ptp(torch_actions, axis=0).max() > 0.1  # the policy does move its joints: the check has teeth
    # The shipped file is the same graph: it gives the same actions too.
    shipped = ort.InferenceSession(str(MODELS / "five_link" / "gait_policy.onnx"), providers=["CPUExecutionProvider"])
    np.testing.assert_allclose(shipped.run([C.OUTPUT_ACTION], feeds)[0], torch_actions, atol=1e-5)


def test_export_refuses_a_run_config_that_does_not_fit_the_checkpoint(tmp_path):
    pol = FrozenPolicy.load(MODELS / "five_link" / "gait_policy.pt")
    assert pol.run_config["clock_hz"] > 0
    with pytest.raises(ValueError, match="run config and checkpoint disagree"):
        export_onnx(pol, tmp_path / "x.onnx", {**pol.run_config, "clock_hz": 0.0})
    assert not (tmp_path / "x.onnx").exists()
    skipped = export_onnx(pol, tmp_path / "y.onnx", {**pol.run_config, "env_id": "Pendulum-v1"})
    assert "skipped" in skipped and not (tmp_path / "y.onnx").exists()


def _with_meta(path, **changes):
    m = onnx.load(str(path))
    meta = {p.key: p.value for p in m.metadata_props}
    meta.update({k: v for k, v in changes.items() if v is not None})
    for k in [k for k, v in changes.items() if v is None]:
        del meta[k]
    del m.metadata_props[:]
    for k, v in meta.items():
        p = m.metadata_props.add()
        p.key, p.value = k, v
    return m


def test_checker_rejects_broken_gait_policy_files():
    good = MODELS / "five_link" / "gait_policy.onnx"
    text = lambda **kw: " | ".join(map(str, check_controller(_with_meta(good, **kw))))  # noqa: E731
    assert "defined from version 2" in text(**{C.META_CONTRACT_VERSION: "1"})
    assert "is not one of 1, 2, 3, 4" in text(**{C.META_CONTRACT_VERSION: "5"})
    assert "a share in [0, 1)" in text(**{C.META_GAIT_CLOCK_BASE: "1"})
    assert "defined from version 4" in text(**{C.META_GAIT_CLOCK_BASE: "0.3", C.META_CONTRACT_VERSION: "3"})
    assert text(**{C.META_GAIT_CLOCK_BASE: "0.3", C.META_CONTRACT_VERSION: "4"}) == ""
    assert text(**{C.META_CONTRACT_VERSION: "3"}) == ""   # a version-3 file without the key still reads
    assert f"missing '{C.META_ACTION_SMOOTHING}'" in text(**{C.META_ACTION_SMOOTHING: None})
    assert "present exactly when" in text(**{C.META_GAIT_CLOCK_HZ: "0"})
    assert "(0, 1]" in text(**{C.META_ACTION_SMOOTHING: "1.5"})
    assert "'joint_targets' must have size 4" in text(**{C.META_ACTION_LAYOUT: "joint_targets:0:3"})
    short_last_action = L.body_state_layout(4) + L.Layout.of((L.LAST_ACTION, 2))
    assert "'last_action' must have size 4" in text(**{C.META_STATE_LAYOUT: short_last_action.to_metadata()})


def test_a_clock_base_travels_in_the_exported_file(tmp_path):
    """The run's clock_base is written as swimkit.gait_clock_base; 0 leaves the key out (the version-3 rule)."""
    pol = FrozenPolicy.load(MODELS / "five_link" / "gait_policy.pt")
    for base, want in ((0.3, "0.3"), (0.0, None)):
        path = tmp_path / f"g{base}.onnx"
        export_onnx(pol, path, {**pol.run_config, "clock_base": base})
        meta = {p.key: p.value for p in onnx.load(str(path)).metadata_props}
        assert meta.get(C.META_GAIT_CLOCK_BASE) == want
        assert meta[C.META_CONTRACT_VERSION] == str(C.CONTRACT_VERSION) and check_controller(str(path), "sentis") == []
    with pytest.raises(ValueError, match="clock_base"):
        C.gait_policy_metadata(load_swimmer("five_link"), 30.0, clock_hz=1.0, clock_base=0.3)  # no speed range


def test_reexport_command_line(tmp_path, capsys):
    from swimkit.gait.export import main
    assert main([str(MODELS / "four_link" / "gait_policy.pt"), "--out", str(tmp_path / "g.onnx")]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["contract_version"] == C.CONTRACT_VERSION and res["max_abs_diff"] < 1e-5
    assert check_controller(str(tmp_path / "g.onnx"), "sentis") == []
