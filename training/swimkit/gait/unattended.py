"""A gait run that nobody watches, one of many (the studies' arms): in its run folder, or as a Ray task.

Takes a ``RunConfig``; hands on whether the run finished. The run resumes what its folder holds,
logs to the folder's ``train.log`` (the final summary as its last line) and, should it fail, writes
the traceback there instead of raising, so one failed run does not stop the others.

``train_shipped`` is the same run as a task on a cluster machine that may not share the file system:
it takes the run folder's files so far as bytes (``swimkit.cluster.folder_files``; empty for a new
run), trains in a scratch folder filled with them, and hands back ``(finished, files)`` with every
file the folder then holds, for the caller to write into ``rc.out`` (``swimkit.cluster.write_files``).
The files name ``rc.out`` as their run folder, as a run trained there would.
"""
from __future__ import annotations

import json
import tempfile
import traceback
from pathlib import Path

from .config import RunConfig


def train_logged(rc: RunConfig, folder: str | Path | None = None) -> bool:
    """Train (or resume) ``rc`` in ``folder`` (default ``rc.out``), logging to its train.log; False if
    it failed (the log says why)."""
    from .train import train

    where = Path(rc.out if folder is None else folder)
    where.mkdir(parents=True, exist_ok=True)
    with open(where / "train.log", "a") as log:
        try:
            summary = train(rc, resume=True, progress=False, folder=where,
                            log=lambda m: print(m, file=log, flush=True))
        except Exception:  # noqa: BLE001 - one failed run must not stop the others; its log has why
            traceback.print_exc(file=log)
            return False
        print(json.dumps(summary, default=str), file=log)
    return True


def train_shipped(rc: RunConfig, files: dict[str, bytes]) -> tuple[bool, dict[str, bytes]]:
    """``train_logged`` in a scratch folder holding ``files``; whether it finished, and the folder's files."""
    from swimkit import cluster

    with tempfile.TemporaryDirectory(prefix="swimkit-run-") as scratch:
        cluster.write_files(Path(scratch), files)
        ok = train_logged(rc, scratch)
        return ok, cluster.folder_files(Path(scratch))
