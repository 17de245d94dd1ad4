"""The run folder of a distillation training (``distil-mm``; laid out as ``distil-dd``'s): checkpoint and logs.

Takes the run folder, the configuration (a dict, compared on ``--resume``) and the log's column names;
hands on ``RunFolder``, which

    refuses to start over an existing run without ``resume`` and to resume with other settings or
    another dataset (its manifest's hash) — or, with ``restart_stale``, moves such a run aside to
    ``<out>.stale-N`` and starts over; the run folder itself may have moved; options added after a
    checkpoint was written count with the ``legacy`` values the run trained with,
    restores model, optimiser, scheduler and both RNG states from ``checkpoint.pt`` (exact resume),
    keeps ``train.csv`` consistent with the checkpoint (rows logged after it are dropped, since the
    resumed run logs them again) and mirrors every row to TensorBoard (``tb/``),
    writes the checkpoint atomically (``swimkit.files.atomic_torch_save``), and removes the temporary
    files killed writes of its own files (``WRITTEN``) left there (``swimkit.files.remove_stale_temporaries``);

and ``require_positive``, the configurations' check of their sizes, and ``run_dataset``, the dataset
a finished run was trained on, read as its training read it.
"""
from __future__ import annotations

import csv
import sys
from pathlib import Path
from typing import Any, Dict, Sequence, Tuple

import numpy as np
import torch

from swimkit.files import atomic_torch_save, atomic_write_bytes, remove_stale_temporaries

# The files a distillation run writes atomically into its folder: a killed write leaves ``.<name>.tmp<pid>``.
WRITTEN = ("checkpoint.pt", "model.pt", "config.json", "train.csv")


def run_dataset(meta: Dict[str, Any]) -> Any:
    """The dataset of a run's config.json (``meta``), for what is made from the run (export, checks):
    an incomplete one only where the run's training was asked to use one (its ``allow_incomplete``)."""
    from swimkit.dataset.schema import load_dataset
    return load_dataset(meta["config"]["dataset"], allow_incomplete=bool(meta.get("allow_incomplete", False)))


def require_positive(cfg: Any, names: Sequence[str]) -> None:
    """ValueError naming the option of every ``cfg`` field in ``names`` below 1."""
    for name in names:
        if getattr(cfg, name) < 1:
            raise ValueError(f"--{name.replace('_', '-')}: must be at least 1, got {getattr(cfg, name)}")


class RunFolder:
    def __init__(self, out: str | Path, config: Dict[str, Any], fields: Sequence[str], resume: bool,
                 dataset_sha256: str = "", restart_stale: bool = False, legacy: Dict[str, Any] | None = None):
        self.out = Path(out)
        self.dataset_sha256 = dataset_sha256
        self.restart_stale, self.legacy = restart_stale, dict(legacy or {})
        self.out.mkdir(parents=True, exist_ok=True)
        self.ckpt = self.out / "checkpoint.pt"
        self.config, self.fields, self.resume = config, list(fields), resume
        if self.ckpt.exists() and not resume:
            raise ValueError(f"{self.ckpt}: a run is already there; pass --resume to continue it or another --out")
        remove_stale_temporaries(self.out, WRITTEN.__contains__)
        self.tb = None

    def restore(self, model: torch.nn.Module, opt: Any, sched: Any, rng: np.random.Generator,
                gen: torch.Generator) -> Tuple[int, float]:
        """(step, wall seconds) of the checkpoint, loaded into the objects; (0, 0) for a new run."""
        if not (self.resume and self.ckpt.is_file()):
            return 0, 0.0
        ck = torch.load(self.ckpt, map_location="cpu", weights_only=False)
        stored = {**self.legacy, **ck["config"]}
        diff = [k for k in stored if k != "out" and stored[k] != self.config.get(k)]  # a run may move
        # "dataset_manifest_sha256": the key distil-dd checkpoints used before they shared this module
        stored_sha = ck.get("dataset_sha256", ck.get("dataset_manifest_sha256", self.dataset_sha256))
        if stored_sha != self.dataset_sha256:
            diff.append("the dataset (its manifest changed)")
        if diff and self.restart_stale:
            k = 1
            while self.out.with_name(f"{self.out.name}.stale-{k}").exists():
                k += 1
            self.out.rename(self.out.with_name(f"{self.out.name}.stale-{k}"))
            self.out.mkdir(parents=True)
            print(f"{self.out} was made with other settings ({', '.join(diff)}); moved to "
                  f"{self.out.name}.stale-{k}, starting over", file=sys.stderr)
            return 0, 0.0
        if diff:
            raise ValueError(f"{self.ckpt}: --resume with other settings ({', '.join(diff)} differ)")
        model.load_state_dict(ck["model"])
        opt.load_state_dict(ck["optimizer"])
        sched.load_state_dict(ck["scheduler"])
        rng.bit_generator.state = ck["numpy_rng"]
        gen.set_state(ck["torch_gen"])
        return ck["step"], ck["wall_s"]

    def open_logs(self, step: int) -> None:
        """train.csv (new, or trimmed to the checkpoint's step) and the TensorBoard writer."""
        from torch.utils.tensorboard import SummaryWriter
        csv_path = self.out / "train.csv"
        if step == 0 or not csv_path.is_file():
            csv_path.write_text(",".join(self.fields) + "\n")
        else:
            rows = csv_path.read_text().splitlines()
            keep = [rows[0]] + [r for r in rows[1:] if r and int(r.split(",")[0]) <= step]
            atomic_write_bytes(csv_path, ("\n".join(keep) + "\n").encode())
        self.tb = SummaryWriter(str(self.out / "tb"), purge_step=step or None)

    def log(self, row: Dict[str, Any]) -> None:
        with (self.out / "train.csv").open("a") as f:
            csv.DictWriter(f, self.fields).writerow({k: f"{v:.6g}" if isinstance(v, float) else v for k, v in row.items()})
        for k in self.fields[1:]:
            self.tb.add_scalar(k, row[k], row["step"])
        self.tb.flush()

    def checkpoint(self, model: torch.nn.Module, opt: Any, sched: Any, rng: np.random.Generator,
                   gen: torch.Generator, step: int, wall: float) -> None:
        atomic_torch_save({"config": self.config, "model": model.state_dict(), "optimizer": opt.state_dict(),
                           "scheduler": sched.state_dict(), "numpy_rng": rng.bit_generator.state,
                           "torch_gen": gen.get_state(), "step": step, "wall_s": wall,
                           "dataset_sha256": self.dataset_sha256}, self.ckpt)

    def close(self) -> None:
        if self.tb is not None:
            self.tb.close()
