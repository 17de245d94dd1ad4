"""Shared by the evaluation tests: a fixed teacher, the runtime's reference controller, and a tiny
dataset with a DD controller trained on it."""
from pathlib import Path

import pytest

from swimkit.dataset import schema as DS
from swimkit.dataset.generate import DatasetSettings, generate
from swimkit.distil.direct import export_dd
from swimkit.distil.train_dd import DDConfig, load_model, train
from swimkit.simulate.swimmer_config import load_swimmer

from evaluate_helpers import TEACHER


@pytest.fixture(scope="session")
def tiny(tmp_path_factory):
    """A five_link dataset of 400 frames in a 24² fluid and a DD controller trained 30 steps on it."""
    tmp = tmp_path_factory.mktemp("tiny")
    generate(DatasetSettings("five_link", str(TEACHER), grid=24, frames=400, shard_frames=400, sims=2,
                             min_episode_s=2.0, max_episode_s=3.0, seed=3), tmp / "ds", threads=2, progress=False)
    train(DDConfig(str(tmp / "ds"), str(tmp / "run"), hidden=16, encoder=16, window=20, warmup=4, tbptt=8,
                   batch=8, steps=30, eval_every=10, seed=1), progress=False)
    ds = DS.load_dataset(tmp / "ds")
    path = export_dd(load_model(tmp / "run"), load_swimmer("five_link"), ds.frames[DS.STATE], str(tmp / "dd.onnx"), nominal_speed=0.2,
                     control_rate_hz=30.0, speed_range=ds.speed_range)
    return tmp, Path(path)


