"""Crash-safe files, shared by every stage that writes results (gait checkpoints, dataset shards,
distillation checkpoints): a file is either absent, its old content, or all of its new content.

A write goes to ``.<name>.tmp<pid>`` beside the file and is renamed into place; a write killed before
the rename leaves that temporary file. ``remove_stale_temporaries`` removes them when a run resumes.
"""
from __future__ import annotations

import io
import os
import re
from pathlib import Path
from typing import Any, Callable, List

_TEMPORARY = re.compile(r"\.(?P<name>.+)\.tmp(?P<pid>[0-9]+)")


def temporary_path(path: Path) -> Path:
    """Where ``atomic_write_bytes`` writes ``path``'s new content before renaming it into place."""
    path = Path(path)
    return path.with_name(f".{path.name}.tmp{os.getpid()}")


def _running(pid: int) -> bool:
    """Whether ``pid`` is a running process other than this one (whose writes are not under way while
    it removes temporaries)."""
    if pid == os.getpid():
        return False
    try:
        os.kill(pid, 0)
    except (ProcessLookupError, OverflowError):   # no such process (or no such process id)
        return False
    except PermissionError:                        # another user's
        return True
    return True


def remove_stale_temporaries(folder: Path, written: Callable[[str], bool]) -> List[Path]:
    """Remove, from ``folder`` itself (not its sub-folders), the temporary files killed writes left:
    names ``.<name>.tmp<pid>`` of an ``atomic_write_bytes`` whose ``<name>`` satisfies ``written`` (the
    files that folder's stage writes) and whose writer ``<pid>`` is not a running process. Nothing else
    is touched. Returns the removed paths; a folder that does not exist holds none."""
    folder = Path(folder)
    if not folder.is_dir():
        return []
    removed = []
    for p in sorted(folder.iterdir()):
        m = _TEMPORARY.fullmatch(p.name)
        if m is None or not written(m["name"]) or not p.is_file() or p.is_symlink() or _running(int(m["pid"])):
            continue
        try:
            p.unlink()
        except FileNotFoundError:
            continue
        removed.append(p)
    return removed


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` so that ``path`` always holds either the old or the new complete content."""
    path = Path(path)
    tmp = temporary_path(path)
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    try:
        dfd = os.open(path.parent, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)
    except OSError:
        pass


def atomic_torch_save(obj: Any, path: Path) -> None:
    import torch
    buf = io.BytesIO()
    torch.save(obj, buf)
    atomic_write_bytes(path, buf.getvalue())
