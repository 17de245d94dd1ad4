"""Paths the evaluation tests share."""
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
TEACHER = ROOT / "models" / "five_link" / "gait_policy_simplified.pt"   # a fixed teacher of five_link
REFERENCE_DD = ROOT / "build" / "runtime" / "models" / "dd.onnx"       # make runtime-models
