"""studies/gait/average_policies.py: two alien policies of one lineage averaged weight by weight, normalisers folded."""
import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from swimkit.gait.config import read_config
from swimkit.gait.export import FrozenPolicy

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "studies" / "gait" / "average_policies.py"
A = ROOT / "models" / "alien" / "gait_policy.pt"
B = ROOT / "studies" / "gait" / "stages" / "alien_K1" / "checkpoint.pt"


def study():
    spec = importlib.util.spec_from_file_location("average_policies", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def first_layer(state: dict, raw: np.ndarray) -> np.ndarray:
    """The actor's first pre-activation of raw observations, through the state's own normaliser."""
    mu, sd = FrozenPolicy.from_state(state).input_normaliser()
    m = state["learner"]["model"]
    return ((raw - mu) / sd) @ m["actor.0.weight"].double().numpy().T + m["actor.0.bias"].double().numpy()


def load(path):
    return torch.load(path, map_location="cpu", weights_only=False)


def test_the_ends_are_the_two_policies_and_the_first_layer_is_averaged_on_the_raw_observation():
    mod, a, b = study(), load(A), load(B)
    pa, pb = FrozenPolicy.load(A), FrozenPolicy.load(B)
    rng = np.random.default_rng(0)
    mu, sd = pb.input_normaliser()
    raw = mu + rng.normal(size=(32, mu.size)) * sd   # inside both normalisers' clip
    mu_a, sd_a = pa.input_normaliser()
    assert np.abs((raw - mu_a) / sd_a).max() < 10
    for w, ref in ((0.0, pa), (1.0, pb)):
        got = FrozenPolicy.from_state(mod.average(a, b, w))
        np.testing.assert_allclose(got.act(raw), ref.act(raw), atol=1e-5)
    assert np.abs(pa.act(raw) - pb.act(raw)).max() > 1e-2   # the two differ, so the ends test something
    half = mod.average(a, b, 0.5)
    np.testing.assert_allclose(first_layer(half, raw), 0.5 * first_layer(a, raw) + 0.5 * first_layer(b, raw),
                               rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(half["learner"]["model"]["actor.2.weight"].numpy(),
                               0.5 * (a["learner"]["model"]["actor.2.weight"] + b["learner"]["model"]["actor.2.weight"]).numpy(),
                               atol=1e-7)


def test_policies_of_other_swimmers_are_refused():
    mod = study()
    with pytest.raises(ValueError, match="swimmers differ: alien and goldfish"):
        mod.average(load(A), load(ROOT / "models" / "goldfish" / "gait_policy.pt"), 0.5)


def test_the_command_writes_a_run_folder_that_loads_and_records_its_recipe(tmp_path):
    def run(a, b, w, out):
        return subprocess.run([sys.executable, str(SCRIPT), str(a), str(b), "--weight", str(w), "--out", str(out)],
                              capture_output=True, text=True, cwd=ROOT)
    first = run(A, B, 0.5, tmp_path / "half")
    assert first.returncode == 0, first.stderr
    assert read_config(tmp_path / "half").swimmer == "alien"
    FrozenPolicy.load(tmp_path / "half")
    rec = json.loads((tmp_path / "half" / "averaged_from.json").read_text())
    assert rec["weight_b"] == 0.5 and rec["a"] == str(A) and len(rec["b_sha256"]) == 64
    second = run(tmp_path / "half", B, 0.25, tmp_path / "quarter")
    assert second.returncode == 0, second.stderr
    nested = load(tmp_path / "quarter" / "checkpoint.pt")["averaged_from"]
    assert nested["weight_b"] == 0.25 and nested["a_averaged_from"]["weight_b"] == 0.5
    bad = run(A, tmp_path / "nowhere", 0.5, tmp_path / "x")
    assert bad.returncode != 0 and "nowhere: no such policy" in bad.stderr
    assert "--weight must be in [0, 1]" in run(A, B, 1.5, tmp_path / "y").stderr

