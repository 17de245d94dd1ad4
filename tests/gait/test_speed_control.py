"""The desired-speed input (task, reward, clock), starting a run from a trained policy, the gait policy's
export with a speed input, and the fluid evaluation's numbers on a small grid."""
import math

import numpy as np
import pytest

from swimkit import layouts as L
from swimkit.export import contract as C
from swimkit.export.checker import check_controller
from swimkit.evaluate.assess import AssessSettings, _travel_error, assess, eval_speeds
from swimkit.evaluate.body import stroke_amplitude, stroke_frequency
from swimkit.gait.config import RunConfig
from swimkit.gait.drivers import task_settings_for
from swimkit.gait.export import FrozenPolicy, export_onnx
from swimkit.gait.options import ConfigError
from swimkit.gait.train import build_learner
from swimkit.simulate import SwimVecEnv, TaskSettings

SOURCE = "models/five_link/gait_policy_simplified.pt"


def _env(n=2, **kw):
    return SwimVecEnv(n, swimmer="five_link", hydro="simplified", threads=1, seed=0,
                      task_settings=TaskSettings(clock_hz=1.0, speed_range=(0.1, 0.3), **kw))


def test_desired_speed_is_observed_drawn_in_range_and_settable():
    env = _env(8)
    lay = env.observation_layout
    assert lay.names[-3:] == [L.TARGET_DIRECTION, L.DESIRED_SPEED, L.GAIT_CLOCK]
    obs, _ = env.reset(seed=1)
    v = lay.get(obs, L.DESIRED_SPEED)[:, 0]
    assert np.all((v >= 0.1) & (v <= 0.3)) and np.ptp(v) > 0.02
    obs = env.reset_env(0, {"desired_speed": 0.25})
    assert lay.get(obs, L.DESIRED_SPEED)[0] == pytest.approx(0.25)
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="desired speed"):
            env.set_desired_speed([bad] * 8)
    plain = SwimVecEnv(1, swimmer="five_link", hydro="simplified", threads=1)
    assert L.DESIRED_SPEED not in plain.observation_layout
    with pytest.raises(ValueError, match="no speed control"):
        plain.set_desired_speed([0.2])
    with pytest.raises(ValueError, match="speed_range"):
        SwimVecEnv(1, swimmer="five_link", hydro="simplified", task_settings=TaskSettings(speed_range=(0.3, 0.1)))
    with pytest.raises(ValueError, match="speed_overshoot"):
        _env(1, speed_overshoot=-1.0)


def test_the_clock_runs_at_a_rate_that_follows_the_desired_speed():
    env = _env(2)
    env.reset(seed=0)
    env.set_desired_speed([0.2, 0.1])   # the middle of the range, and half of it
    for _ in range(15):
        obs, *_ = env.step(np.full((2, 4), 0.5))
    sin_cos = env.observation_layout.get(obs, L.GAIT_CLOCK)
    for k, f in enumerate((1.0, 0.5)):  # after 0.5 s: phase pi (1 Hz) and pi/2 (0.5 Hz)
        phase = 2 * math.pi * f * 15 / 30
        np.testing.assert_allclose(sin_cos[k], [math.sin(phase), math.cos(phase)], atol=1e-6)


def test_a_clock_base_keeps_a_share_of_the_beat_at_any_pace():
    """clock_base c: rate = clock_hz (c + (1 - c) v_d / v_mid); the middle of the range still beats at clock_hz."""
    env = _env(3, clock_base=0.4)
    env.reset(seed=0)
    env.set_desired_speed([0.2, 0.1, 0.3])
    for _ in range(15):
        obs, *_ = env.step(np.full((3, 4), 0.5))
    sin_cos = env.observation_layout.get(obs, L.GAIT_CLOCK)
    for k, f in enumerate((1.0, 0.4 + 0.6 * 0.5, 0.4 + 0.6 * 1.5)):
        phase = 2 * math.pi * f * 15 / 30
        np.testing.assert_allclose(sin_cos[k], [math.sin(phase), math.cos(phase)], atol=1e-6)
    for bad in (-0.1, 1.0, float("nan")):
        with pytest.raises(ValueError, match="clock_base"):
            _env(1, clock_base=bad)
    with pytest.raises(ValueError, match="clock_base.*speed_range"):
        SwimVecEnv(1, swimmer="five_link", hydro="simplified", task_settings=TaskSettings(clock_hz=1.0, clock_base=0.3))
    rc = RunConfig(swimmer="five_link", hydro="simplified", clock_hz=1.0, speed_range=(0.1, 0.3), clock_base=0.25)
    assert task_settings_for(rc).clock_base == 0.25
    assert task_settings_for({"clock_hz": 1.0}).clock_base == 0.0   # older run folders: the proportional clock


def test_the_velocity_reward_peaks_at_the_desired_speed():
    """Same states, two desired speeds: below the request the thesis term is unchanged, above it each
    m/s over costs speed_overshoot (default 1: a symmetric tent)."""
    env = _env(2)
    env.reset(seed=3)
    for i in range(2):
        env.reset_env(i, {"heading": 0.0, "target_direction": (1.0, 0.0), "desired_speed": 0.1,
                          "velocity": np.array([0.4, 0.0, 0.0, 0, 0, 0, 0]), "joint_angles": np.zeros(4)})
    env.set_desired_speed([0.1, 0.3])
    _, _, _, _, info = env.step(np.full((2, 4), 0.5))
    plain = SwimVecEnv(1, swimmer="five_link", hydro="simplified", threads=1, seed=0,
                       task_settings=TaskSettings(clock_hz=1.0))
    plain.reset(seed=3)
    plain.reset_env(0, {"heading": 0.0, "target_direction": (1.0, 0.0),
                        "velocity": np.array([0.4, 0.0, 0.0, 0, 0, 0, 0]), "joint_angles": np.zeros(4)})
    _, _, _, _, raw = plain.step(np.full((1, 4), 0.5))
    u = float(raw["reward_velocity"][0])
    assert u > 0.6   # both parts of the thesis term near 0.4 m/s
    want = [u - 2.0 * (u - 2 * v) if u > 2 * v else u for v in (0.1, 0.3)]
    np.testing.assert_allclose(info["reward_velocity"], want, rtol=1e-6)
    assert info["reward_velocity"][0] < info["reward_velocity"][1]


def _config(**kw):
    rc = RunConfig(swimmer="five_link", hydro="simplified", clock_hz=1.0, action_smoothing=0.2,
                   speed_range=(0.1, 0.5), init_from=SOURCE, **kw).resolved()
    return rc.replace(ppo=rc.ppo.replace(num_envs=4, num_steps=32), max_episode_steps=32)


def test_warm_start_keeps_the_source_policy_and_adds_the_speed_input_at_zero_weight():
    lr = build_learner(_config())
    assert lr.warm_start_info["new_inputs"] == [L.DESIRED_SPEED]
    src = FrozenPolicy.load(SOURCE)
    lay = lr.driver.obs_layout
    obs = lr.driver.reset(seed=0)
    obs[:, lay[L.DESIRED_SPEED].slice] = np.array([[0.1], [0.2], [0.4], [0.5]])
    shared = np.concatenate([np.arange(s.start, s.stop) for s in lay if s.name != L.DESIRED_SPEED])
    np.testing.assert_allclose(FrozenPolicy.from_learner(lr).act(obs), src.act(obs[:, shared]), atol=1e-5)
    assert lr.obs_rms.mean[lay[L.DESIRED_SPEED].start] == pytest.approx(0.3)
    with pytest.raises(ConfigError, match="swimmer 'five_link'"):
        build_learner(_config().replace(swimmer="four_link"))
    with pytest.raises(ConfigError, match="no such policy"):
        build_learner(_config().replace(init_from="models/nowhere.pt"))


def test_a_speed_conditioned_gait_policy_exports_with_its_range(tmp_path):
    lr = build_learner(_config())
    res = export_onnx(lr, tmp_path / "g.onnx", _config())
    assert res["contract_version"] == C.CONTRACT_VERSION >= C.DESIRED_SPEED_SINCE and res["max_abs_diff"] < 1e-5
    assert check_controller(str(tmp_path / "g.onnx")) == []
    import onnx
    meta = {p.key: p.value for p in onnx.load(str(tmp_path / "g.onnx")).metadata_props}
    assert meta[C.META_SPEED_RANGE] == "0.1,0.5"
    assert L.Layout.parse(meta[C.META_CONTROL_LAYOUT]).names == [L.TARGET_DIRECTION, L.DESIRED_SPEED, L.GAIT_CLOCK]


def test_stroke_measures_recover_a_known_beat():
    dt, t = 1 / 30, np.arange(150) / 30
    angles = np.stack([0.05 * np.sin(2 * np.pi * 0.7 * t), 0.4 * np.sin(2 * np.pi * 1.3 * t + 0.3)], 1)
    assert stroke_frequency(angles, dt) == pytest.approx(1.3, abs=0.03)
    com = np.stack([0.3 * t, np.zeros_like(t)], 1)
    ends = com[:, None, :] + np.stack([np.zeros_like(t), 0.1 * np.sin(2 * np.pi * t)], 1)[:, None, :]
    assert stroke_amplitude(ends, com, np.array([1.0, 0.0])) == pytest.approx(0.2, rel=0.02)
    # a body crabbing 20 deg to the left of its goal (whichever way it points), and one going straight back
    goal = np.array([np.cos(0.5), np.sin(0.5)])
    assert _travel_error(np.array([np.cos(0.5 + np.radians(20)), np.sin(0.5 + np.radians(20))]), goal) == pytest.approx(20)
    assert _travel_error(-3 * goal, goal) == pytest.approx(180)
    assert [n for n, _ in eval_speeds((0.1, 0.5))] == ["slow", "cruise", "fast"]
    assert [v for _, v in eval_speeds((0.1, 0.5))] == pytest.approx([0.15, 0.3, 0.45])


def test_fluid_evaluation_of_the_shipped_policy_on_a_small_grid():
    """Four directions, 3 s, 32² fluid: the rows and summaries say what the policy did (it swims ahead and
    turns toward its side targets; its beat is around its 1 Hz clock)."""
    pol = FrozenPolicy.load(SOURCE)
    st = AssessSettings(grid=32, directions=4, seconds=3.0, steady_seconds=1.0, window_seconds=2.0, threads=1)
    res = assess(pol, pol.run_config, st)
    assert len(res["rows"]) == 2 * 4 and [s["start"] for s in res["summary"]] == ["rest", "steady"]
    ahead = res["rows"][0]
    assert ahead["direction_deg"] == 0 and ahead["cruise_speed_m_s"] > 0.1 and ahead["turned_in_time"]
    assert 0.5 < ahead["stroke_hz"] < 2.0 and ahead["amplitude_m"] > 0.05 and ahead["strouhal"] > 0
    assert res["rows"][1]["final_heading_error_deg"] < 60   # 90 degrees: turning toward it
    assert ahead["travel_error_deg"] < 15 and ahead["on_course"] and res["rows"][2]["travel_error_deg"] > 15  # 180
    assert res["summary"][0]["on_course"] == sum(r["on_course"] for r in res["rows"][:4])
    assert res["summary"][0]["worst_over_best"] < 1.0 and res["summary"][0]["diverged"] == 0


def test_publish_if_better_publishes_a_first_policy_and_refuses_a_tie(tmp_path, monkeypatch):
    from swimkit.evaluate.gait_publish import publish_if_better
    from swimkit.gait.train import train

    rc = _config().replace(out=str(tmp_path / "run"), ppo=_config().ppo.replace(total_steps=2 * 4 * 32))
    train(rc, progress=False, plot=True, log=lambda m: None)
    st = AssessSettings(grid=24, directions=2, seconds=1.0, steady_seconds=0.3, window_seconds=0.5, threads=1)
    models = tmp_path / "models"
    first = publish_if_better(tmp_path / "run", models, st, video=False, log=lambda m: None)
    assert first["published"] and first["score_shipped"] is None
    card = __import__("json").loads((models / "five_link" / "gait_eval.json").read_text())
    assert [s["speed_name"] for s in card["summary"]] == ["slow", "cruise", "fast"] * 2
    assert (models / "five_link" / "targets16.png").is_file() and (models / "five_link" / "gait_policy.onnx").is_file()
    table = (models / "five_link" / "gait_eval.md").read_text().splitlines()
    rows = [r for r in table if r.startswith("| rest") or r.startswith("| steady")]
    assert len(rows) == 6 and f"{card['summary'][1]['mean_cruise_speed_m_s']:.3f}" in rows[1]
    met = card["verdict"]["targets"]["worst_over_best_ge_0.5"]
    assert f"- worst_over_best_ge_0.5: {'met' if met else 'not met'}" in table
    # the per-direction tables of this evaluation: one line per direction in each of the four
    per = table[table.index("## Per direction"):]
    assert sum(1 for r in per if r.startswith("| 0 |") or r.startswith("| 180 |")) == 2 * 4
    again = publish_if_better(tmp_path / "run", models, st, video=False, log=lambda m: None)
    assert not again["published"] and again["score_new"] == again["score_shipped"]
    # A redrawn body (the config's geometry no longer that of the shipped file): the shipped policy is
    # still evaluated for the record, but it cannot hold its place.
    import onnx
    from swimkit.export import contract as C
    path = models / "five_link" / "gait_policy.onnx"
    model = onnx.load(str(path))
    joints = next(p for p in model.metadata_props if p.key == C.META_JOINTS)
    joints.value = joints.value[:-1] + ("8" if joints.value[-1] != "8" else "9")   # the last joint's limit
    onnx.save(model, str(path))
    third = publish_if_better(tmp_path / "run", models, st, video=False, log=lambda m: None)
    assert third["published"] and third["score_new"] == third["score_shipped"]
    assert "swimkit.joints differ" in third["shipped_body_changed"] and "five_link.yaml" in third["shipped_body_changed"]
    assert "shipped_score_recorded" not in third
    # A body with other joints (a spine added): the shipped policy cannot run on it, so it is not evaluated
    # again; its published score stands for the record.
    import json
    import swimkit.evaluate.gait_publish as P
    model = onnx.load(str(path))
    prop = next(p for p in model.metadata_props if p.key == C.META_JOINTS)
    prop.value = prop.value + ";x"
    onnx.save(model, str(path))
    card = json.loads((models / "five_link" / "gait_eval.json").read_text())
    card["verdict"]["score"] = [0, 0, -0.5]
    (models / "five_link" / "gait_eval.json").write_text(json.dumps(card))
    monkeypatch.setattr(P, "fits_body", lambda policy, swimmer: False)
    (tmp_path / "run" / "shipped_eval" / "assess.json").unlink()     # evaluating it again would write this
    fourth = P.publish_if_better(tmp_path / "run", models, st, video=False, log=lambda m: None)
    assert fourth["published"] and fourth["score_shipped"] == [0, 0, -0.5] and "shipped_score_recorded" in fourth
    assert not (tmp_path / "run" / "shipped_eval" / "assess.json").exists()
    assert json.loads((models / "five_link" / "gait_eval.json").read_text())["replaced"] == [0, 0, -0.5]


def test_a_policy_fits_a_body_with_as_many_joints():
    from swimkit.evaluate.gait_publish import fits_body
    policy = "models/five_link/gait_policy.pt"
    assert fits_body(policy, "five_link") and not fits_body(policy, "four_link")


def test_bench_train_in_the_fluid_reports_its_ratio_to_the_simulator_batch(tmp_path):
    """The CFD row of make bench-train, on a tiny grid and batch: the simulator's batch rate is measured
    twice in the same run and the training rate is given as a ratio of their mean."""
    from swimkit.gait.bench import run_bench

    rc = RunConfig(swimmer="five_link", hydro="cfd", grid=16, clock_hz=1.0, action_smoothing=0.2, sim_threads=1,
                   out=str(tmp_path / "bench")).resolved()
    rc = rc.replace(ppo=rc.ppo.replace(num_envs=2, num_steps=16, total_steps=64), max_episode_steps=16)
    res = run_bench(rc, max_wall=0)
    assert len(res["sim_batch_steps_per_s"]) == 2 and all(x > 0 for x in res["sim_batch_steps_per_s"])
    # the ratio is rounded to 3 decimals: on a loaded host it can be ~0.05, where that is 1 %
    assert res["ratio_to_sim_batch"] == pytest.approx(
        res["env_steps_per_s"] / np.mean(res["sim_batch_steps_per_s"]), rel=0.01, abs=5.1e-4)
    assert "time_to_speed_s" not in res and res["grid"] == 16


def test_the_publish_score_counts_held_speeds_only_when_the_speed_follows_the_request():
    from swimkit.evaluate.assess import score

    def summary(reached, requests=(0.15, 0.3, 0.45)):
        return [{"start": "rest", "speed_name": n, "worst_over_best": 0.6, "mean_cruise_speed_m_s": r,
                 "speed_error": abs(r - v) / v} for n, r, v in zip(("slow", "cruise", "fast"), reached, requests)]
    met = {"a": True, "b": False}
    assert score(met, summary((0.16, 0.31, 0.40))) == (1, 3, 0.6)
    assert score(met, summary((0.16, 0.40, 0.46))) == (1, 2, 0.6)
    assert score(met, summary((0.16, 0.16, 0.16))) == (1, 0, 0.6)  # one speed for every request holds none


def test_the_cruise_target_asks_a_quarter_body_length_a_second_from_rest():
    from swimkit.evaluate.assess import targets_met

    def summary(bl_per_s):
        return [{"start": start, "speed_name": "cruise", "directions": 16, "worst_over_best": 0.6,
                 "turned_in_time": 16, "desired_speed_m_s": 0.2, "speed_error": 0.05, "strouhal": 0.3,
                 "body_lengths_per_s": bl} for start, bl in (("rest", bl_per_s), ("steady", 0.5))]
    key = "cruise_0.25_body_lengths_per_s"
    assert targets_met(summary(0.26), {}, "alien")[key] is True
    assert targets_met(summary(0.249), {}, "alien")[key] is False      # the steady start's 0.5 does not count
    assert targets_met(summary(None), {}, "alien")[key] is False


def test_a_higher_score_that_loses_the_course_at_cruise_does_not_replace_the_shipped_policy():
    from swimkit.evaluate.assess import course_lost

    def summary(on_course, start="rest", name="cruise", steady=0):
        return [{"start": "steady", "speed_name": "cruise", "directions": 16, "on_course": steady},
                {"start": start, "speed_name": name, "directions": 16, "on_course": on_course}]
    assert "14 of 16" in course_lost(summary(14), summary(16)) and "policy to 16" in course_lost(summary(14), summary(16))
    assert course_lost(summary(15), summary(16)) is None     # still 15 of 16: the heading check holds
    assert course_lost(summary(9), summary(12)) is None      # the shipped policy did not hold it either
    assert course_lost(summary(9, name="own"), summary(15, name="own")) is not None   # no speed input: its own pace
    older = [{k: v for k, v in s.items() if k != "on_course"} for s in summary(16)]
    assert course_lost(summary(3), older) is None            # a card from before the count never refuses
    # From a steady start too (alien's average, 2026-12-18: 15 from rest, 9 from steady; the shipped 15 and 16)
    lost = course_lost(summary(15, steady=9), summary(15, steady=16))
    assert lost is not None and "from steady" in lost and "9 of 16" in lost
    assert course_lost(summary(15, steady=15), summary(15, steady=16)) is None
    assert "from rest" in course_lost(summary(14, steady=16), summary(16, steady=16))


def test_the_full_evaluation_swims_another_body_only_with_as_many_joints(tmp_path, monkeypatch):
    """``gait-eval --full --swimmer``: the policy's recorded swimmer is replaced by the given body, and a
    body with other joints is refused by name before anything swims."""
    import shutil

    import swimkit.evaluate.assess as A
    from swimkit.evaluate.cli import main

    class Swam(Exception):
        pass

    seen: dict = {}

    def swim(policy, rc, st, progress=None):
        seen.update(rc)
        raise Swam

    monkeypatch.setattr(A, "assess", swim)
    body = tmp_path / "five_link_copy.yaml"
    shutil.copy("configs/swimmers/five_link.yaml", body)
    with pytest.raises(Swam):
        list(A.assess_run("models/five_link/gait_policy.pt", out_dir=tmp_path, video=False, swimmer=str(body)))
    assert seen["swimmer"] == str(body)
    seen.clear()
    with pytest.raises(ValueError, match="--swimmer four_link: 3 joints, but the policy .* moves 4"):
        list(A.assess_run("models/five_link/gait_policy.pt", out_dir=tmp_path, video=False, swimmer="four_link"))
    assert not seen
    with pytest.raises(SystemExit, match="--swimmer swims another body in the full evaluation: add --full"):
        main(["gait-eval", "models/five_link/gait_policy.pt", "--swimmer", "five_link"])


def test_the_per_direction_tables_put_each_row_under_its_start_speed_and_direction():
    """``assess.md``'s per-direction tables: a cell per start x speed x direction, in the rows' order,
    the value formatted by its field, and a goal never faced shown as –."""
    from swimkit.evaluate.assess import DIRECTION_COLUMNS, direction_tables_markdown

    rows = [{"start": start, "speed_name": name, "direction_deg": d, "speed_toward_target_m_s": 0.01 * i + k,
             "stroke_hz": 0.5 + k, "turn_time_s": None if d == 180.0 else 1.25, "travel_error_deg": 7.4}
            for k, (start, name) in enumerate([("rest", "slow"), ("rest", "fast"), ("steady", "slow")])
            for i, d in enumerate((180.0, 0.0, 90.0))]
    md = direction_tables_markdown(rows)
    assert md.count("| direction ° | rest slow | rest fast | steady slow |") == len(DIRECTION_COLUMNS)
    speed = md.split("stroke Hz:")[0]
    lines = [ln for ln in speed.splitlines() if ln.startswith("| ") and "direction" not in ln]
    assert [ln.split(" | ")[0] for ln in lines] == ["| 0", "| 90", "| 180"]          # sorted by direction
    assert lines[0] == "| 0 | 0.010 | 1.010 | 2.010 |" and lines[2] == "| 180 | 0.000 | 1.000 | 2.000 |"
    turn = md.split("time to face the target, s:")[1].split("travel off")[0]
    assert "| 180 | – | – | – |" in turn and "| 0 | 1.2 | 1.2 | 1.2 |" in turn


def test_evaluation_rows_are_given_only_for_the_evaluation_they_belong_to(tmp_path):
    """A published card's per-direction tables come from the run's assess.jsonl only when its summaries and
    settings are those of the evaluation being published; another evaluation's rows give no tables."""
    import json

    from swimkit.evaluate.assess import evaluation_rows, speed_table_markdown

    row = {"start": "rest", "speed_name": "cruise", "direction_deg": 0.0, "speed_toward_target_m_s": 0.2,
           "stroke_hz": 1.0, "turn_time_s": 0.1, "travel_error_deg": 2.0}
    summary = {"start": "rest", "speed_name": "cruise", "desired_speed_m_s": 0.2, "directions": 1,
               "mean_cruise_speed_m_s": 0.21, "speed_error": 0.05}
    verdict = {"settings": {"grid": 24, "directions": 1, "seconds": 1.0}, "targets": {}, "score": [0, 0, 0.0]}
    (tmp_path / "assess.jsonl").write_text("".join(json.dumps(x) + "\n" for x in
                                                   (row, {"summary": summary}, {"verdict": verdict})))
    record = {"summary": [summary], "verdict": verdict}
    assert evaluation_rows(tmp_path, record) == [row]
    assert "## Per direction" in speed_table_markdown(record, "t", evaluation_rows(tmp_path, record))
    other = {"summary": [{**summary, "mean_cruise_speed_m_s": 0.3}], "verdict": verdict}
    assert evaluation_rows(tmp_path, other) is None
    assert evaluation_rows(tmp_path, {**record, "verdict": {**verdict, "settings": {"grid": 80}}}) is None
    threads = {**verdict, "settings": {**verdict["settings"], "threads": 2}}   # cores only split the episodes
    assert evaluation_rows(tmp_path, {**record, "verdict": threads}) == [row]
    assert "## Per direction" not in speed_table_markdown(other, "t", evaluation_rows(tmp_path, other))
    assert evaluation_rows(tmp_path / "missing", record) is None


def test_gait_card_adds_the_tables_of_its_own_evaluation_only(tmp_path, capsys):
    """``swimkit gait-card`` rewrites a published card's gait_eval.md with the per-direction tables of an
    evaluation whose summaries are the card's, and refuses another evaluation's or a missing card, naming
    the files."""
    import json

    from swimkit.evaluate.cli import main

    row = {"start": "rest", "speed_name": "cruise", "direction_deg": 22.5, "speed_toward_target_m_s": 0.123,
           "stroke_hz": 1.0, "turn_time_s": 0.1, "travel_error_deg": 2.0}
    summary = {"start": "rest", "speed_name": "cruise", "desired_speed_m_s": 0.2, "directions": 1,
               "mean_cruise_speed_m_s": 0.21, "speed_error": 0.05}
    verdict = {"settings": {"grid": 24, "directions": 1, "seconds": 1.0, "threads": 2}, "targets": {}, "score": [0, 0, 0.0]}
    (tmp_path / "models" / "fish").mkdir(parents=True)
    (tmp_path / "models" / "fish" / "gait_eval.json").write_text(json.dumps({"summary": [summary], "verdict": verdict}))
    ev = tmp_path / "ev"
    ev.mkdir()
    lines = (row, {"summary": summary}, {"verdict": {**verdict, "settings": {**verdict["settings"], "threads": 1}}})
    (ev / "assess.jsonl").write_text("".join(json.dumps(x) + "\n" for x in lines))
    models = ["--models", str(tmp_path / "models")]
    assert main(["gait-card", "fish", str(ev)] + models) == 0
    assert json.loads(capsys.readouterr().out)["rows"] == 1
    md = (tmp_path / "models" / "fish" / "gait_eval.md").read_text()
    assert "## Per direction" in md and "| 22.5 | 0.123 |" in md
    other = tmp_path / "other"
    other.mkdir()
    (other / "assess.jsonl").write_text("".join(json.dumps(x) + "\n" for x in
                                                (row, {"summary": {**summary, "speed_error": 0.5}}, lines[2])))
    with pytest.raises(SystemExit, match="other/assess.jsonl is missing or is not the evaluation in"):
        main(["gait-card", "fish", str(other)] + models)
    assert (tmp_path / "models" / "fish" / "gait_eval.md").read_text() == md   # a refused card keeps its tables
    with pytest.raises(SystemExit, match="eel/gait_eval.json: no published evaluation"):
        main(["gait-card", "eel", str(ev)] + models)
    bare = tmp_path / "bare"   # its summaries, but no episode rows to tabulate
    bare.mkdir()
    (bare / "assess.jsonl").write_text("".join(json.dumps(x) + "\n" for x in lines[1:]))
    with pytest.raises(SystemExit, match="bare/assess.jsonl holds no per-direction rows"):
        main(["gait-card", "fish", str(bare)] + models)
