"""The curriculum experiment (studies/gait/experiment.py) on Ray: two tiny arms trained as Ray tasks
of a local Ray instance land in the run folders of a local run, with the same files, bit-identical
weights and training log, a resumed partial run included, and the table follows."""
import csv
import json
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from swimkit import cluster
from swimkit.gait.config import RunConfig
from swimkit.gait.ppo import PPOConfig
from swimkit.gait.train import load_checkpoint

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "studies" / "gait"))
import experiment  # noqa: E402

ray = pytest.importorskip("ray")

BATCH = 2 * 32
# progress.csv's clock columns; every other column is a function of the seed
CLOCK_COLUMNS = {"wall_s", "steps_per_s", "collect_steps_per_s", "update_s"}


def base(updates: int) -> RunConfig:
    ppo = PPOConfig(num_envs=2, num_steps=32, minibatch_size=32, update_epochs=1, hidden_sizes=(16, 16),
                    learning_rate=3e-4, total_steps=BATCH * updates)
    return RunConfig(swimmer="four_link", hydro="simplified", sim_threads=1, clock_hz=1.0, action_smoothing=0.2,
                     checkpoint_every=1, ppo=ppo)


def run(root: Path, updates: int, **kw):
    return experiment.run_experiment(base(updates), ["four_link"], [0], root, eval_episodes=1, **kw)


@pytest.fixture(scope="module")
def local_ray():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


def assert_same(a, b, where=""):
    """Equal down to the bit: tensors, arrays, containers; the learner's wall clock left out."""
    if isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for k in a:
            if k != "wall_s":
                assert_same(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{where}[{i}]")
    elif isinstance(a, torch.Tensor):
        assert torch.equal(a, b), where
    elif isinstance(a, np.ndarray):
        assert np.array_equal(a, b), where
    else:
        assert a == b or (a != a and b != b), where  # NaN == NaN here


def learned_columns(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        return [{k: v for k, v in row.items() if k not in CLOCK_COLUMNS} for row in csv.DictReader(f)]


def files(folder: Path) -> set[str]:
    """The run folder's files, TensorBoard event files (named by time, host and pid) as one name."""
    return {"tb/<events>" if p.startswith("tb/") else p for p in cluster.folder_files(folder)}


def test_ray_arms_match_a_local_run_and_resume(tmp_path, local_ray):
    local = run(tmp_path / "local", updates=3)
    # on Ray: first a partial run (a killed experiment), then the full budget resumes it from the folder
    partial = run(tmp_path / "ray", updates=1, ray="local")
    assert partial["failed"] == []
    assert load_checkpoint(tmp_path / "ray/four_link/plain/s0/checkpoint.pt")["learner"]["global_step"] == BATCH
    on_ray = run(tmp_path / "ray", updates=3, ray="local")
    assert local["failed"] == on_ray["failed"] == []

    for cond in experiment.CONDITIONS:
        a, b = tmp_path / "local/four_link" / cond / "s0", tmp_path / "ray/four_link" / cond / "s0"
        assert files(a) == files(b) and {"checkpoint.pt", "config.json", "progress.csv", "summary.json",
                                         "policy.onnx", "learning_curve.png", "train.log", "tb/<events>"} <= files(a)
        ca, cb = load_checkpoint(a / "checkpoint.pt"), load_checkpoint(b / "checkpoint.pt")
        assert cb["learner"]["global_step"] == 3 * BATCH
        assert_same(ca["learner"], cb["learner"], cond)
        # the files name their run folder as a local run's do
        assert cb["run_config"]["out"] == str(b) and json.loads((b / "config.json").read_text())["out"] == str(b)
        assert json.loads((b / "summary.json").read_text())["run"] == str(b)
        assert learned_columns(a / "progress.csv") == learned_columns(b / "progress.csv")
        assert len(learned_columns(b / "progress.csv")) == 3
        assert (a / "policy.onnx").read_bytes() == (b / "policy.onnx").read_bytes()
        assert "resumed" in (b / "train.log").read_text()
    table = json.loads((tmp_path / "ray/table.json").read_text())
    assert table["table"] == json.loads((tmp_path / "local/table.json").read_text())["table"]
    assert set(table["table"]) == {"four_link w/o", "four_link w/"}


def test_ray_task_errors_name_the_call(local_ray):
    def half(x):
        if x < 0:
            raise ValueError(f"negative: {x}")
        return x / 2

    got = {k: (v, e) for k, v, e in cluster.results(half, {"two": (2,), "minus": (-1,)})}
    assert got["two"] == (1.0, None)
    assert got["minus"][0] is None and "negative: -1" in str(got["minus"][1])


def test_jobs_and_ray_together_are_refused(tmp_path):
    with pytest.raises(experiment.ConfigError, match="--jobs"):
        run(tmp_path, updates=1, jobs=2, ray="local")


def test_run_folder_files_round_trip_and_stay_inside(tmp_path):
    src = tmp_path / "src"
    (src / "tb").mkdir(parents=True)
    (src / "a.txt").write_bytes(b"a")
    (src / "tb" / "events.1").write_bytes(b"\x00\x01")
    (src / ".a.txt.tmp123").write_bytes(b"half")   # an interrupted atomic write
    got = cluster.folder_files(src)
    assert got == {"a.txt": b"a", "tb/events.1": b"\x00\x01"}
    cluster.write_files(tmp_path / "dst", got)
    assert cluster.folder_files(tmp_path / "dst") == got
    with pytest.raises(ValueError, match="not a path inside"):
        cluster.write_files(tmp_path / "dst", {"../escape": b"x"})
    assert cluster.folder_files(tmp_path / "missing") == {}
