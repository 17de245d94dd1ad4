"""studies/distil/teacher_mirror.py on the tiny dataset in a 24² fluid: the teacher restarted from states
and from their mirror images."""
import importlib.util
from pathlib import Path

from swimkit.dataset import schema as DS

STUDY = Path(__file__).resolve().parents[2] / "studies" / "distil" / "teacher_mirror.py"
spec = importlib.util.spec_from_file_location("teacher_mirror", STUDY)
study = importlib.util.module_from_spec(spec)
spec.loader.exec_module(study)


def test_the_mirrored_restart_starts_as_the_mirror_image_and_the_bias_is_counted(tiny):
    tmp, _ = tiny
    row = study.mirror_gap(DS.load_dataset(tmp / "ds"), starts=3, steps=6, grid=24, threads=1)
    assert list(row["joint_gap_per_spread"]) == ["1", "5", "6"] and len(row["heading_bias_rad"]) == 3
    # one step on, a reflected start's joints are still the reflection of the original's (a servo step)
    assert row["joint_gap_per_spread"]["1"] < 0.1
    assert row["heading_bias_above_0"] == sum(v > 0 for v in row["heading_bias_rad"])
    assert row["restart_obs_gap"] < 1e-5          # a mirrored start is observed as the reflected observation
    assert abs(row["heading_bias_mean_rad"] - sum(row["heading_bias_rad"]) / 3) < 1e-3
