"""The weighted average of two gait policies of one lineage, as a run folder that gait-eval and gait-publish take.

    .venv/bin/python studies/gait/average_policies.py studies/gait/stages/alien_K1 studies/gait/stages/alien_L2 \
        --weight 0.5 --out runs/gait_fluid/alien_S2

Takes two policies (run folders, checkpoint.pt or gait_policy.pt) of the same swimmer, network shape and
action map, and a weight w. Hands on ``OUT/checkpoint.pt`` (B's learner state and run config, every weight (1 − w) A + w B),
``OUT/config.json`` (that run config) and ``OUT/averaged_from.json`` (both sources, their hashes and w).

Stages trained one from another (an ``--init-from`` line) stay close in weight space, so the average is a
policy between them, not a new one (Wortsman et al. 2022, "model soups"). The one care: each policy's
input passes through its own observation normaliser first, so the first layers are averaged as the maps
of the raw observation they are (weights / σ, bias − weights · μ / σ) and put back over B's normaliser.
The result is then exactly the average of the two first-layer maps on any raw observation inside the
normaliser's clip; the later layers and the action log-std are averaged as they are.
"""
import argparse
import copy
import hashlib
import json
from pathlib import Path

import numpy as np
import torch

from swimkit.files import atomic_torch_save, atomic_write_bytes
from swimkit.gait.export import FrozenPolicy, checkpoint_file

FIRST_LAYERS = ("actor.0", "critic.0")  # the layers that read the normalised observation (ActorCritic)
SAME = ("hidden_sizes", "activation", "norm_obs", "obs_clip")  # PPOConfig fields the two must share


def checkpoint_load(source: str | Path) -> tuple[Path, dict]:
    """(file, state) of a run folder's checkpoint.pt, a checkpoint or a gait_policy.pt; errors name the path."""
    try:
        path = checkpoint_file(source)
    except FileNotFoundError as e:
        raise SystemExit(str(e)) from None
    state = torch.load(path, map_location="cpu", weights_only=False)
    if "learner" not in state or "model" not in state["learner"]:
        raise SystemExit(f"{path}: not a gait policy checkpoint (no learner state)")
    return path, state


def mismatch(a: dict, b: dict) -> str | None:
    """Why two checkpoints cannot be averaged (swimmer, network shape, action map), or None."""
    ra, rb = a.get("run_config") or {}, b.get("run_config") or {}
    if ra.get("swimmer") != rb.get("swimmer"):
        return f"swimmers differ: {ra.get('swimmer')} and {rb.get('swimmer')}"
    la, lb = a["learner"], b["learner"]
    for k in SAME:
        if la["config"].get(k) != lb["config"].get(k):
            return f"PPOConfig.{k} differs: {la['config'].get(k)} and {lb['config'].get(k)}"
    if la["model"].keys() != lb["model"].keys():
        return "network layers differ"
    for k in la["model"]:
        if la["model"][k].shape != lb["model"][k].shape:
            return f"layer {k} is {tuple(la['model'][k].shape)} and {tuple(lb['model'][k].shape)}"
    for k in ("low", "high", "expand", "offset"):
        if not np.allclose(np.asarray(la["action_map"][k]), np.asarray(lb["action_map"][k])):
            return f"action maps differ ({k})"
    return None


def average(a: dict, b: dict, weight: float) -> dict:
    """B's checkpoint with every weight (1 − weight) A + weight B, first layers averaged on the raw observation."""
    why = mismatch(a, b)
    if why:
        raise ValueError(f"cannot average these policies: {why}")
    out = copy.deepcopy(b)
    ma, mb, mo = a["learner"]["model"], b["learner"]["model"], out["learner"]["model"]
    for k in mb:
        mo[k] = ((1.0 - weight) * ma[k].double() + weight * mb[k].double()).to(mb[k].dtype)
    mu_a, sd_a = FrozenPolicy.from_state(a).input_normaliser()
    mu_b, sd_b = FrozenPolicy.from_state(b).input_normaliser()
    for layer in FIRST_LAYERS:
        w_key, b_key = f"{layer}.weight", f"{layer}.bias"
        wa = ma[w_key].double().numpy() / sd_a[None, :]     # the map of the raw observation: W (x − μ) / σ + b
        wb = mb[w_key].double().numpy() / sd_b[None, :]
        raw_w = (1.0 - weight) * wa + weight * wb
        raw_b = ((1.0 - weight) * (ma[b_key].double().numpy() - wa @ mu_a)
                 + weight * (mb[b_key].double().numpy() - wb @ mu_b))
        mo[w_key] = torch.tensor(raw_w * sd_b[None, :], dtype=mb[w_key].dtype)   # back over B's normaliser
        mo[b_key] = torch.tensor(raw_b + raw_w @ mu_b, dtype=mb[b_key].dtype)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("a", help="policy A (run folder, checkpoint.pt or gait_policy.pt)")
    ap.add_argument("b", help="policy B, the same swimmer and network; its normaliser and run config are kept")
    ap.add_argument("--weight", type=float, required=True, help="B's share w in [0, 1]: (1 − w) A + w B")
    ap.add_argument("--out", required=True, help="run folder to write (checkpoint.pt, config.json)")
    args = ap.parse_args()
    if not 0.0 <= args.weight <= 1.0:
        raise SystemExit(f"--weight must be in [0, 1], got {args.weight}")
    (pa, a), (pb, b) = checkpoint_load(args.a), checkpoint_load(args.b)
    try:
        out = average(a, b, args.weight)
    except ValueError as e:
        raise SystemExit(f"{pa} and {pb}: {e}")
    provenance = {"a": str(pa), "a_sha256": hashlib.sha256(pa.read_bytes()).hexdigest(),
                  "b": str(pb), "b_sha256": hashlib.sha256(pb.read_bytes()).hexdigest(), "weight_b": args.weight}
    for key, source in (("a", a), ("b", b)):  # an average of averages keeps the whole recipe
        if source.get("averaged_from"):
            provenance[f"{key}_averaged_from"] = source["averaged_from"]
    rc = dict(out.get("run_config") or {})  # B's, which RunConfig reads back: the provenance goes beside it
    rc["out"] = args.out
    out["run_config"] = rc
    out["averaged_from"] = provenance
    folder = Path(args.out)
    folder.mkdir(parents=True, exist_ok=True)
    atomic_torch_save(out, folder / "checkpoint.pt")
    atomic_write_bytes(folder / "config.json", json.dumps(rc, indent=2).encode())
    atomic_write_bytes(folder / "averaged_from.json", json.dumps(provenance, indent=2).encode())
    print(json.dumps({"out": str(folder), **provenance}))


if __name__ == "__main__":
    main()
