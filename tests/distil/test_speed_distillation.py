"""The desired speed through the dataset and direct distillation: a speed-conditioned gait policy (the
shipped simplified-water policy warm-started with a speed input) -> a tiny dataset in simplified water
that records the desired speed -> a few DD training steps -> an export with a desired-speed input and
its range -> the C++ runtime loads it as speed-capable.

The full-size runs are `make datasets` and `make distil-all` (docs/dataset.md, docs/distillation.md).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import onnx
import pytest
import torch

from swimkit import layouts as L
from swimkit.dataset import schema as DS
from swimkit.dataset.generate import DatasetSettings, generate, load_policy, make_shard
from swimkit.dataset.report import write_report
from swimkit.distil.direct import dataset_controls, export_dd
from swimkit.distil.export import onnx_vs_torch
from swimkit.distil.train_dd import DDConfig, load_model, train
from swimkit.export import contract as C
from swimkit.export.checker import check_controller
from swimkit.gait.config import RunConfig
from swimkit.gait.train import build_learner
from swimkit.simulate.swimmer_config import load_swimmer

ROOT = Path(__file__).resolve().parents[2]
SOURCE = str(ROOT / "models" / "five_link" / "gait_policy_simplified.pt")
LIB = ROOT / "build" / "runtime" / "libswimkit.so"
SPEEDS = (0.1, 0.5)


def settings(policy: str) -> DatasetSettings:
    """Two shards of 150 frames, episodes of 0.5-1 s in simplified water."""
    return DatasetSettings(swimmer="five_link", policy=policy, hydro="simplified", frames=300, shard_frames=150,
                           sims=2, min_episode_s=0.5, max_episode_s=1.0, seed=4)


@pytest.fixture(scope="module")
def chain(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("speed")
    rc = RunConfig(swimmer="five_link", hydro="simplified", clock_hz=1.0, action_smoothing=0.2,
                   speed_range=SPEEDS, init_from=SOURCE).resolved()
    rc = rc.replace(ppo=rc.ppo.replace(num_envs=2, num_steps=32), max_episode_steps=32)
    learner = build_learner(rc)
    policy = tmp / "speed_policy.pt"
    torch.save({"run_config": rc.to_dict(), "learner": learner.state_dict()}, policy)
    generate(settings(str(policy)), tmp / "ds", threads=1, progress=False)
    cfg = DDConfig(str(tmp / "ds"), str(tmp / "run"), hidden=16, encoder=16, window=12, warmup=2, tbptt=6,
                   batch=4, steps=6, eval_every=3, seed=1)
    train(cfg, progress=False)
    return tmp, str(policy)


def test_the_dataset_records_one_desired_speed_per_episode_in_range(chain):
    tmp, _ = chain
    ds = DS.load_dataset(tmp / "ds")
    assert ds.speed_range == SPEEDS and ds.manifest["schema"]["version"] == DS.SCHEMA_VERSION
    v = ds.frames[DS.DESIRED_SPEED]
    assert v.dtype == np.float32 and v.shape == (ds.num_frames,)
    ep_v = ds.episodes[DS.EP_DESIRED_SPEED]
    assert np.all((ep_v >= SPEEDS[0]) & (ep_v <= SPEEDS[1])) and np.unique(ep_v).size == ep_v.size
    kept = ds.episodes[DS.EP_ID][ds.episodes[DS.EP_KEPT]]
    assert kept.size >= 4
    for eid, want in zip(ds.episodes[DS.EP_ID], ep_v):
        rows = ds.frames[DS.EPISODE] == eid
        if rows.any():
            assert np.all(v[rows] == np.float32(want))
    # DD's control: the goal direction, then the desired speed, by name
    lay = L.controller_control_layout(L.KIND_DIRECT_DISTILLATION, speed=True)
    u = dataset_controls(ds)
    assert np.array_equal(lay.get(u, L.DESIRED_SPEED)[:, 0], v)
    assert np.array_equal(lay.get(u, L.TARGET_DIRECTION), ds.frames[DS.TARGET])


def test_shards_are_deterministic_and_the_clock_runs_on_across_a_chain(chain, monkeypatch):
    """Every observation made while a shard was made: the gait clock's phase advances each step by
    2 pi f dt v_d / v_mid (v_d: that step's desired speed), is 0 after a reset that starts a new chain and
    stays where it was across the reset of a chained episode."""
    from swimkit.simulate.task import SwimTask
    tmp, policy = chain
    _, pb = load_policy(policy, "five_link")
    s = settings(policy)
    events = []
    observe, reset_one, step = SwimTask.observe, SwimTask.reset_one, SwimTask.step

    def logged_observe(self):
        obs = observe(self)
        events.append(("obs", obs.copy()))
        return obs

    def logged_reset(self, i, options=None):
        reset_one(self, i, options)
        events.append(("reset", i, "body_state" in (options or {})))

    def logged_step(self, action):
        events.append(("step",))
        return step(self, action)

    for name, fn in (("observe", logged_observe), ("reset_one", logged_reset), ("step", logged_step)):
        monkeypatch.setattr(SwimTask, name, fn)
    data = make_shard(s, 1, pb)
    monkeypatch.undo()
    assert data == make_shard(s, 1, pb) == (tmp / "ds" / DS.shard_name(1)).read_bytes()

    lay = L.gait_observation_layout(load_swimmer("five_link"), clock=True, speed=True)
    rate = 2 * np.pi * 1.0 * (1 / 30) / (0.5 * sum(SPEEDS))   # clock_hz 1, control 30 Hz, per m/s
    prev = {}            # sim -> (phase, desired speed) at its last observation
    reset = {}           # sim -> "chained" / "new" when reset since its last observation
    stepped = set()      # sims stepped since their last observation
    seen = {"chained": 0, "new": 0, "steps": 0}
    for ev in events:
        if ev[0] == "step":
            stepped = set(prev)
            continue
        if ev[0] == "reset":
            reset[ev[1]] = "chained" if ev[2] else "new"
            continue
        sc = lay.get(ev[1], L.GAIT_CLOCK)
        phase = np.arctan2(sc[:, 0], sc[:, 1]).astype(np.float64)
        v = lay.get(ev[1], L.DESIRED_SPEED)[:, 0].astype(np.float64)
        for i in range(len(phase)):
            how = reset.pop(i, None)
            if how == "new" or i not in prev:
                assert abs(phase[i]) < 1e-6, "a new chain's clock starts at 0"
                seen["new"] += 1
            else:
                want = prev[i][0] + (rate * prev[i][1] if i in stepped else 0.0)
                assert abs(np.angle(np.exp(1j * (phase[i] - want)))) < 1e-4, (how, i)
                seen["chained"] += how == "chained"
                seen["steps"] += i in stepped
            stepped.discard(i)
            prev[i] = (phase[i], v[i])
    assert seen["chained"] >= 1 and seen["new"] >= 2 and seen["steps"] > 100


def test_dataset_report_tracks_the_desired_speed(chain):
    tmp, _ = chain
    ds = DS.load_dataset(tmp / "ds")
    res = write_report(tmp / "ds", tmp / "report")
    bins = res["speed_tracking"]
    kept = ds.episodes[DS.EP_KEPT]
    assert len(bins) == 5 and sum(b["episodes"] for b in bins) == int(kept.sum())
    # kept_fraction: per bin of width 0.08 m/s, the kept share of the episodes the discard rule decided
    ep = ds.episodes
    judged = DS.judged(ep)
    which = np.minimum(((ep[DS.EP_DESIRED_SPEED] - SPEEDS[0]) / 0.08).astype(int), 4)
    for b, row in enumerate(bins):
        j = judged & (which == b)
        assert row["kept_fraction"] == (round(float(kept[j].mean()), 3) if j.any() else None), b
    assert any(row["kept_fraction"] is not None and row["kept_fraction"] < 1 for row in bins)
    assert bins[0]["desired_m_s"] == pytest.approx(SPEEDS[0] + 0.04) and (tmp / "report" / "speed_tracking.png").is_file()
    ep_v, ep_s = ds.episodes[DS.EP_DESIRED_SPEED][kept], ds.episodes[DS.EP_SPEED][kept]
    slowest = min((b for b in bins if b["episodes"]), key=lambda b: b["desired_m_s"])
    lo = slowest["desired_m_s"] - 0.04
    sel = (ep_v >= lo) & (ep_v < lo + 0.08)
    assert slowest["mean_speed_toward_goal_m_s"] == pytest.approx(float(ep_s[sel].mean()), abs=1e-4)


def test_dd_takes_the_desired_speed_exports_its_range_and_conforms(chain, tmp_path):
    tmp, _ = chain
    ds = DS.load_dataset(tmp / "ds")
    model = load_model(tmp / "run")
    assert model.control_layout.names == [L.TARGET_DIRECTION, L.DESIRED_SPEED]
    spec = load_swimmer("five_link")
    with pytest.raises(ValueError, match="speed_range"):
        export_dd(model, spec, ds.frames[DS.STATE], str(tmp_path / "no_range.onnx"), nominal_speed=0.3,
                  control_rate_hz=30.0)
    path = export_dd(model, spec, ds.frames[DS.STATE], str(tmp_path / "dd.onnx"), nominal_speed=0.3,
                     control_rate_hz=30.0, speed_range=ds.speed_range)
    m = onnx.load(path)
    for profile in ("barracuda", "sentis"):
        assert check_controller(m, profile) == []
    meta = {p.key: p.value for p in m.metadata_props}
    assert meta[C.META_SPEED_RANGE] == "0.1,0.5"
    assert L.Layout.parse(meta[C.META_CONTROL_LAYOUT]).names == [L.TARGET_DIRECTION, L.DESIRED_SPEED]
    assert onnx_vs_torch(model, path, ds.frames[DS.STATE][0], dataset_controls(ds)[0], steps=50) <= 1e-5


@pytest.mark.skipif(not LIB.is_file(), reason="the runtime library is built by make runtime-build (make test does)")
def test_the_runtime_loads_it_as_speed_capable_and_eval_dd_runs_three_speeds(chain, tmp_path):
    from swimkit.evaluate.controller import evaluate
    from swimkit.evaluate.assess import eval_speeds
    from swimkit.runtime import Controller, World
    tmp, policy = chain
    ds = DS.load_dataset(tmp / "ds")
    path = export_dd(load_model(tmp / "run"), load_swimmer("five_link"), ds.frames[DS.STATE],
                     str(tmp_path / "dd.onnx"), nominal_speed=0.3, control_rate_hz=30.0, speed_range=ds.speed_range)
    ctrl = Controller.load(path)
    assert ctrl.info["contract_version"] == C.CONTRACT_VERSION and ctrl.metadata(C.META_SPEED_RANGE) == "0.1,0.5"
    assert {"direction", "goal", "path", "speed"} <= set(ctrl.info["capabilities"])
    world = World()
    a = world.add_swimmer(ctrl, 0.0, 0.0, 0.0)
    world.set_direction(a, 1.0, 0.0, 0.4)
    for _ in range(30):
        world.step(1.0 / 30.0)
    assert "speed_ignored" not in world.status(a)["flags"] and np.all(np.isfinite(world.roots()))
    world.close()
    ctrl.close()
    # eval-dd: teacher and student at the slow, cruise and fast requests, the speed reached per request
    rows, paths = evaluate(path, policy, directions=2, seconds=1.5, grid=16, long_frames=0, threads=1)
    want = eval_speeds(SPEEDS)
    speed_rows = [r for r in rows if r["row"] == "speed"]
    assert [(r["speed_name"], r["desired_speed_m_s"]) for r in speed_rows if r["controller"] == "gait_policy"] == want
    assert len([r for r in rows if r["row"] == "direction"]) == 2 * 2 * 3
    for name in ("gait_policy", "direct_distillation"):   # the request reaches both (speed input, clock rate)
        reached = [r["speed_mean"] for r in speed_rows if r["controller"] == name]
        assert all(np.isfinite(reached)) and reached[0] != reached[-1]
    summary = rows[-1]
    assert summary["desired_speed_m_s"] == want[1][1] and set(summary["speed_reached_m_s"]) == {"slow", "cruise", "fast"}
    assert paths["direct_distillation"].root.shape == paths["direct_distillation"].centre.shape == (2, 46, 2)


def test_speed_weight_weighs_slow_frames_more_and_is_checked(chain):
    from swimkit.distil.train_dd import Windows, frame_weights, rollout_loss

    tmp, _ = chain
    model = load_model(tmp / "run")
    ds = DS.load_dataset(tmp / "ds")
    s, u = Windows(ds, 12, 0.05, 0).batch(np.random.default_rng(0), 8)
    assert frame_weights(model, u, 0.0) is None
    w = frame_weights(model, u, 1.0)
    v = u[..., model.control_layout[L.DESIRED_SPEED].slice].squeeze(-1)
    assert w.shape == v.shape and float(w.mean()) == pytest.approx(1.0, abs=1e-5)
    np.testing.assert_allclose((w * v).numpy(), float((w * v).mean()), rtol=1e-4)   # weight x speed is constant
    if float(v.max() - v.min()) > 0.05:
        assert float(w[v == v.min()].mean()) > float(w[v == v.max()].mean())
    # All frames alike weigh as no weighting; a plain MSE is the uniform case.
    plain = rollout_loss(model, s, u, warmup=2, prob=0.0, gen=None)
    same = rollout_loss(model, s, u, warmup=2, prob=0.0, gen=None, frames=torch.ones(v.shape))
    assert same == pytest.approx(plain, rel=1e-6)
    assert rollout_loss(model, s, u, warmup=2, prob=0.0, gen=None, frames=w) != pytest.approx(plain, rel=1e-3)
    with pytest.raises(ValueError, match="--speed-weight"):
        DDConfig(str(tmp / "ds"), str(tmp / "x"), speed_weight=-1).check()
