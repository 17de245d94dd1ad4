"""Paths and the staged candidate the evaluation tests share."""
import shutil
from pathlib import Path

from swimkit.evaluate.model import EvaluateSettings

ROOT = Path(__file__).resolve().parents[2]
TEACHER = ROOT / "models" / "five_link" / "gait_policy_simplified.pt"   # a fixed teacher of five_link
REFERENCE_DD = ROOT / "build" / "runtime" / "models" / "dd.onnx"       # make runtime-models
# a DD candidate's root-path summary, its files as publish-dd stages them, a miniature evaluation
DD_ROOT = {"speed_within_10pct": 12, "converge_within_1p2x": 10, "heading_error_below_15deg": 14,
           "long_projection_ok": True}
FILES = ("direct_distillation.onnx", "dd.domain", "direct_distillation.json",
         "direct_distillation_eval.png")
MINI = EvaluateSettings(grid=24, scene_seconds=3.0, school_seconds=3.0, school_members=2, strips=False)


def stage_candidate(tmp_path):
    """The runtime's reference DD staged as publish-dd stages a candidate, and an empty models folder."""
    stage, dst = tmp_path / "run" / "publish", tmp_path / "models" / "five_link"
    stage.mkdir(parents=True)
    dst.mkdir(parents=True)
    shutil.copy(REFERENCE_DD, stage / "direct_distillation.onnx")
    shutil.copy(REFERENCE_DD.with_suffix(".domain"), stage / "dd.domain")   # the name its metadata gives
    (stage / "direct_distillation_eval.png").write_bytes(b"png")
    return stage, dst
