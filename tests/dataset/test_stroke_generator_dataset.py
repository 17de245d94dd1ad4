"""A dataset of a stroke-generator gait policy: the generator's state and the policy's modulation are
columns of their own, the joint targets column holds what the generator gave, the phase runs on across a
chain, and a finished dataset is found complete again (the shard format and resume rules unchanged)."""
from __future__ import annotations

import numpy as np
import pytest

from swimkit import layouts as L
from swimkit.dataset import schema as S
from swimkit.dataset.generate import DatasetSettings, generate
from swimkit.gait.config import RunConfig
from swimkit.gait.ppo import PPOConfig
from swimkit.gait.train import train
from swimkit.simulate.stroke_generator import StrokeGenerator
from swimkit.simulate.swimmer_config import load_swimmer


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    run = tmp_path_factory.mktemp("run")
    ppo = PPOConfig(num_envs=4, num_steps=16, minibatch_size=32, update_epochs=1, hidden_sizes=(16, 16),
                    total_steps=64, seed=1)
    train(RunConfig(swimmer="five_link", hydro="simplified", clock_hz=1.0, action_smoothing=0.2, sim_threads=1,
                    action_space="stroke_generator", out=str(run), ppo=ppo).resolved(),
          progress=False, export=False, plot=False, log=lambda m: None)
    out = tmp_path_factory.mktemp("ds")
    settings = DatasetSettings(swimmer="five_link", policy=str(run / "checkpoint.pt"), grid=24, frames=120,
                               shard_frames=60, sims=2, min_episode_s=0.5, max_episode_s=1.0, seed=2)
    return out, settings, generate(settings, out, threads=1, progress=False)


def test_the_generator_columns_hold_its_state_and_modulation(made):
    out, _, m = made
    gen = StrokeGenerator(load_swimmer("five_link"))
    assert m["schema"]["stroke_generator_groups"] == gen.groups == 4
    ds = S.load_dataset(out, "five_link")
    state, mod = ds.frames[S.STROKE_GENERATOR], ds.frames[S.STROKE_MODULATION]
    assert state.shape == (ds.num_frames, 2 * gen.groups) and mod.shape == (ds.num_frames, 4 * gen.groups)
    phase = np.arctan2(gen.state_layout.get(state, L.STROKE_SIN), gen.state_layout.get(state, L.STROKE_COS))
    np.testing.assert_allclose(ds.frames[S.ACTION], gen.joint_actions(phase, mod), atol=1e-5)
    # along a chain, each frame's phase is the last one's advanced by the last modulation's frequency
    for idx in ds.chains():
        want = gen.advance(phase[idx[:-1]], mod[idx[:-1]])
        np.testing.assert_allclose(np.cos(phase[idx[1:]] - want), 1.0, atol=1e-6)
    assert np.any(np.abs(phase) > 0.1)   # the generator ran


def test_a_finished_generator_dataset_resumes_as_complete(made):
    out, settings, m = made
    again = generate(settings, out, threads=1, progress=False)
    assert again["complete"] and [s["sha256"] for s in again["shards"]] == [s["sha256"] for s in m["shards"]]
