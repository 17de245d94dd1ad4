"""studies/gait/spine_turn.py (four_legged with a spine) and the warm start that grafts a policy onto a
body with an added joint (``gait/warm_start.py``)."""
import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml

from swimkit import layouts as L
from swimkit.gait.config import RunConfig
from swimkit.gait.export import FrozenPolicy
from swimkit.gait.options import ConfigError
from swimkit.gait.train import build_learner, train
from swimkit.gait.stroke_prior import limb_layout
from swimkit.gait.warm_start import _action_names
from swimkit.simulate.swimmer_config import config_path, load_swimmer

ROOT = Path(__file__).resolve().parents[2]
STUDY = ROOT / "studies" / "gait" / "spine_turn.py"
RIGID = config_path("four_legged_rigid")      # the body the study changes


def _study():
    sys.path.insert(0, str(STUDY.parent))      # the study imports its sibling open_loop_wave
    try:
        spec = importlib.util.spec_from_file_location("spine_turn", STUDY)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
    finally:
        sys.path.remove(str(STUDY.parent))
    return mod


def test_the_spined_body_keeps_the_legs_and_passes_the_checker(tmp_path):
    out = subprocess.run([sys.executable, str(STUDY), "--spine-limit", "1.5", "--write-config", str(tmp_path / "s.yaml")],
                         capture_output=True, text=True, check=True, cwd=ROOT).stdout
    spec, rigid = load_swimmer(tmp_path / "s.yaml"), load_swimmer(RIGID)
    assert json.loads(out)["name"] == spec.name == "four_legged_spine"
    assert [n for n in spec.joint_names if n != "spine"] == list(rigid.joint_names)
    spine = spec.joints[spec.joint_names.index("spine")]
    assert (spine.lower, spine.upper) == (-1.5, 1.5) and spine.anchor == (0.0, 0.0)
    assert all(j.parent == "body_rear" for j in spec.joints if j.name.startswith("back_") and j.name.endswith("hip"))
    assert sum(l.length for l in spec.links[:2]) == pytest.approx(rigid.links[0].length)
    bad = subprocess.run([sys.executable, str(STUDY), "--spine-bias", "2"], capture_output=True, text=True, cwd=ROOT)
    assert bad.returncode != 0 and "--spine-bias" in bad.stderr


def test_a_spine_turns_the_rowing_body_further(tmp_path):
    """24² fluid, 4 s: legs rowing against each other, spine held straight, then bent and flapping."""
    out = subprocess.run([sys.executable, str(STUDY), "--spine-limit", "1.5", "--spine-bias", "0", "-0.5",
                          "--spine-amp", "0", "1", "--grid", "24", "--threads", "1"],
                         capture_output=True, text=True, check=True, cwd=ROOT).stdout
    rows = {(r["spine_bias"], r["spine_amp"]): r for r in map(json.loads, out.strip().splitlines())}
    assert set(rows) == {(0.0, 0.0), (0.0, 1.0), (-0.5, 0.0), (-0.5, 1.0)}   # phase rows only with a flap
    straight, bent = rows[(0.0, 0.0)], rows[(-0.5, 1.0)]
    assert not straight["diverged"] and not bent["diverged"]
    assert bent["turned_deg_by_deadline"] > straight["turned_deg_by_deadline"] + 20
    assert bent["turned_deg_by_deadline"] > bent["axis_turned_deg_by_deadline"]  # the head points further round


def _turned(*args: str) -> tuple[list[float], list[dict]]:
    """The study's per-rollout turns by the deadline, and its summary lines (several start phases only)."""
    out = subprocess.run([sys.executable, str(STUDY), "--spine-limit", "1.5", "--spine-amp", "1", "--grid", "24",
                          "--threads", "1", *args], capture_output=True, text=True, check=True, cwd=ROOT).stdout
    lines = [json.loads(line) for line in out.strip().splitlines()]
    return [r["turned_deg_by_deadline"] for r in lines if "turned_deg_by_deadline" in r], \
        [r for r in lines if "turned_deg_by_deadline" not in r]


def test_the_rowing_turn_mirrors_but_its_side_depends_on_where_in_the_cycle_it_starts():
    """24² fluid, 4 s: the fastest turning stroke, its mirror image, and the same stroke begun half a cycle on."""
    (ahead, half_on), (by_start, sweep) = _turned("--legs-left-amp", "1", "--legs-right-amp", "-1", "--spine-bias",
                                                  "-0.5", "--spine-phase", "0", "--start-phase", "0", "3.14159")
    (mirror,), none = _turned("--legs-left-amp", "-1", "--legs-right-amp", "1", "--spine-bias", "0.5",
                              "--spine-phase", "3.14159", "--start-phase", "0")
    assert ahead > 90 and mirror == pytest.approx(-ahead, abs=15)       # the fluid is isotropic
    assert half_on < 0                                                  # the same stroke, turned the other way
    assert none == []                                                   # one start: no summary
    row = by_start["by_start"]
    assert row["turned_deg_by_deadline"] == [ahead, half_on] and (row["worst_deg"], row["best_deg"]) == (half_on, ahead)
    assert sweep["sweep"]["strokes"] == 1 and sweep["sweep"]["best_worst_deg"] == half_on
    assert sweep["sweep"]["median_spread_deg"] == pytest.approx(ahead - half_on, abs=0.05)
    assert sweep["sweep"]["reach_137_5_from_every_start"] == 0


def _tiny(rc: RunConfig) -> RunConfig:
    return rc.replace(ppo=rc.ppo.replace(num_envs=4, num_steps=32, total_steps=256), max_episode_steps=32)


def test_warm_start_grafts_a_policy_onto_a_body_with_an_added_joint(tmp_path):
    # The source: two updates of a policy on the rigid body (their log sigma no longer all equal).
    src_rc = _tiny(RunConfig(swimmer=str(RIGID), hydro="simplified", clock_hz=0.5, action_smoothing=0.2,
                             speed_range=(0.03, 0.15), sim_threads=1, out=str(tmp_path / "src")).resolved())
    train(src_rc, progress=False, export=False, plot=False, log=lambda *_: None)
    source = tmp_path / "src" / "checkpoint.pt"
    path = tmp_path / "four_legged_spine.yaml"
    path.write_text(yaml.safe_dump(_study().spined_config(1.5, 60.0), sort_keys=False))
    rc = _tiny(src_rc.replace(swimmer=str(path), init_from=str(source), out=str(tmp_path / "dst")))
    lr = build_learner(rc)
    assert lr.warm_start_info["new_joints"] == ["spine"] and lr.warm_start_info["source_swimmer"] == str(RIGID)
    src = FrozenPolicy.load(source)
    names = list(lr.driver.spec.joint_names)
    spine = names.index("spine")
    lay = lr.driver.obs_layout
    obs = lr.driver.reset(seed=0)
    obs[:, lay[L.JOINT_ANGLES].start + spine] = 0.7         # a bent spine the source never saw: no effect yet
    keep = [k for k in range(lay.total) if k not in
            {lay[s].start + spine for s in (L.JOINT_ANGLES, L.JOINT_VELOCITIES, L.LAST_ACTION)}]
    got, want = FrozenPolicy.from_learner(lr).act(obs), src.act(obs[:, keep])
    np.testing.assert_allclose(np.delete(got, spine, axis=1), want, atol=1e-5)
    np.testing.assert_allclose(got[:, spine], 0.5, atol=1e-6)   # the new joint is sent mid-range: straight
    sigma = lr.model.log_std.detach().numpy()
    src_sigma = torch.load(source, map_location="cpu", weights_only=False)["learner"]["model"]["log_std"].numpy()
    assert sigma[_action_names(lr.driver.spec).index("spine")] == pytest.approx(src_sigma.mean())  # and explores
    with pytest.raises(ConfigError, match="lacks its joints"):
        build_learner(rc.replace(swimmer="five_link"))


def test_limbs_hung_on_the_rear_half_are_still_limbs_and_the_spine_is_midline():
    """``stroke_prior.limb_layout`` on the spined body: every leg keeps the rigid body's place (depth, pair,
    side); the spine is a midline joint."""
    spec = _study().midline_body("spine", 1.5, 60.0, 0.2)
    depth, pair, side = limb_layout(spec)
    rigid = limb_layout(load_swimmer(RIGID))
    spine = list(spec.joint_names).index("spine")
    legs = [k for k in range(len(spec.joints)) if k != spine]
    for got, want in zip((depth, pair, side), rigid):
        np.testing.assert_array_equal(got[legs], want)
    assert (pair[spine], side[spine]) == (-1, 0)


def test_the_tailed_body_keeps_the_rigid_body_and_hangs_the_tail_on_its_rear_tip(tmp_path):
    out = subprocess.run([sys.executable, str(STUDY), "--midline", "tail", "--tail-length", "0.3", "--spine-limit", "1.0",
                          "--write-config", str(tmp_path / "t.yaml")], capture_output=True, text=True, check=True,
                         cwd=ROOT).stdout
    spec, rigid = load_swimmer(tmp_path / "t.yaml"), load_swimmer(RIGID)
    assert json.loads(out)["name"] == spec.name == "four_legged_tail"
    assert list(spec.joint_names) == [*rigid.joint_names, "tail"]
    tail = spec.joints[-1]
    assert tail.parent == "body" and (tail.lower, tail.upper) == (-1.0, 1.0)
    assert tail.anchor == pytest.approx((-rigid.links[0].length / 2, 0.0))     # the body capsule's rear tip
    assert spec.links[-1].length == pytest.approx(0.3) and spec.links[0].length == pytest.approx(rigid.links[0].length)
    (pair, side) = limb_layout(spec)[1:]
    assert (pair[-1], side[-1]) == (-1, 0)                                     # a midline joint, not a limb
    bad = subprocess.run([sys.executable, str(STUDY), "--midline", "tail", "--tail-length", "0"],
                         capture_output=True, text=True, cwd=ROOT)
    assert bad.returncode != 0 and "--tail-length" in bad.stderr


def test_a_tail_bent_toward_the_turn_turns_the_rowing_body_further():
    """24² fluid, 10 s: legs rowing against each other, the tail straight, then held bent to one side and the other."""
    out = subprocess.run([sys.executable, str(STUDY), "--midline", "tail", "--spine-limit", "1.0", "--spine-bias", "0",
                          "-1", "1", "--grid", "24", "--threads", "1"], capture_output=True, text=True, check=True,
                         cwd=ROOT).stdout
    rows = {r["spine_bias"]: r for r in map(json.loads, out.strip().splitlines())}
    assert {r["midline"] for r in rows.values()} == {"tail"} and not any(r["diverged"] for r in rows.values())
    straight, toward, away = (rows[b]["turned_deg_by_deadline"] for b in (0.0, -1.0, 1.0))
    assert toward > straight + 15 > away + 15                    # a rudder: it adds to the turn or takes from it
    assert rows[0.0]["axis_turned_deg_by_deadline"] == rows[0.0]["turned_deg_by_deadline"]   # a rigid body's axis


def test_the_spined_and_tailed_body_hangs_the_tail_on_the_rear_half(tmp_path):
    """``--midline both``: the spined body, and the tail on the rear half's rear tip; both are midline
    joints with the range given, the legs keep their places."""
    out = subprocess.run([sys.executable, str(STUDY), "--midline", "both", "--tail-length", "0.25", "--spine-limit", "1.2",
                          "--write-config", str(tmp_path / "b.yaml")], capture_output=True, text=True, check=True,
                         cwd=ROOT).stdout
    spec, spined = load_swimmer(tmp_path / "b.yaml"), _study().midline_body("spine", 1.2, 60.0, 0.25)
    assert json.loads(out)["name"] == spec.name == "four_legged_spine_tail"
    assert list(spec.joint_names) == [*spined.joint_names, "tail"]
    tail, rear = spec.joints[-1], spec.links[list(spec.link_names).index("body_rear")]
    assert tail.parent == "body_rear" and (tail.lower, tail.upper) == (-1.2, 1.2)
    assert tail.anchor == pytest.approx((-rear.length, 0.0))               # the rear half's tip (frame at the spine)
    pair, side = limb_layout(spec)[1:]
    for j in ("spine", "tail"):
        k = list(spec.joint_names).index(j)
        assert (pair[k], side[k]) == (-1, 0)
    rigid = limb_layout(load_swimmer(RIGID))
    legs = [k for k, j in enumerate(spec.joint_names) if j not in ("spine", "tail")]
    np.testing.assert_array_equal(limb_layout(spec)[1][legs], rigid[1])


def test_the_shipped_four_legged_is_the_studys_spined_and_tailed_body(tmp_path):
    """configs/swimmers/four_legged.yaml is the body ``--midline both --tail-length 0.35 --spine-limit 1.0``
    writes, all but its name and description: the stages that trained its policy ran on that file."""
    subprocess.run([sys.executable, str(STUDY), "--midline", "both", "--tail-length", "0.35", "--spine-limit", "1.0",
                    "--write-config", str(tmp_path / "b.yaml")], capture_output=True, text=True, check=True, cwd=ROOT)
    written = yaml.safe_load((tmp_path / "b.yaml").read_text())
    shipped = yaml.safe_load(open(load_swimmer("four_legged").source))
    for key in ("density", "links", "joints", "gait_priors"):
        assert shipped[key] == written[key], key
    assert [k for k in shipped if k not in ("name", "description")] == ["density", "links", "joints", "gait_priors"]
