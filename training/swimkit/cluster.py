"""Ray, for the stages that can fan their work out over a cluster (dataset shards, gait experiment arms).

Takes a Ray address (``"local"``: start a Ray instance on this machine; else ``HOST:PORT`` of a
running cluster's head, as ``ray start --head`` prints it), a function and the arguments of each
call; hands on each call's result as its task finishes (``results``). A cluster's machines need not
share a file system, so a task gets the files it needs, and hands back the files it makes, as bytes:
``folder_files`` reads a folder into ``{relative path: bytes}``, ``write_files`` writes them back
under another folder (each file atomically, ``swimkit.files.atomic_write_bytes``).
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Callable, Dict, Hashable, Iterator, Optional, Tuple

from swimkit.files import atomic_write_bytes


def available_cores() -> int:
    """The cores this process may run on (the affinity mask where the OS has one)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


class ClusterError(RuntimeError):
    """No Ray to run on: the package is missing, or the address is empty, unreachable or refuses us."""


# What Ray says, somewhere in the chain of a failed connection, when the cluster wants a token this
# process did not send (Ray 2.60: the driver's ConnectionError comes from a RuntimeError whose text
# holds the GCS client's ray.exceptions.AuthenticationError, "InvalidAuthToken").
_AUTH_SIGNS = ("AuthenticationError", "InvalidAuthToken", "Unauthenticated", "UNAUTHENTICATED",
               "authentication token")

AUTH_HELP = ("Ray 2.60 turns token authentication on by default (a head started by `ray start --head` "
             "where ~/.ray/auth_token exists, or by ray.init), and a process that joins by address sends "
             "no token unless told. On a trusted local network set RAY_AUTH_MODE=disabled on every node "
             "before `ray start` and for this command; or keep the tokens: RAY_AUTH_MODE=token and the head's "
             "token (`ray get-auth-token` there) as RAY_AUTH_TOKEN or in ~/.ray/auth_token, on every node and "
             "here (docs/dataset.md, Ray)")


def _refused_authentication(error: BaseException) -> bool:
    """Whether a failed connection's error, or one it came from, is Ray's authentication error."""
    seen = set()
    e: Optional[BaseException] = error
    while e is not None and id(e) not in seen:
        seen.add(id(e))
        if type(e).__name__ == "AuthenticationError" or any(s in str(e) for s in _AUTH_SIGNS):
            return True
        e = e.__cause__ or e.__context__
    return False


def connect(address: str, num_cpus: Optional[int] = None) -> Any:
    """The ``ray`` module, connected: ``address`` ``"local"`` starts a local instance of ``num_cpus``
    CPUs (default: every available core), another address joins that cluster. A Ray already
    initialised in this process (e.g. by a test or a notebook) is used as it is. ClusterError when it
    cannot join: a cluster that refused this process's authentication token says so and how to fix it
    (``AUTH_HELP``); note that Ray retries an address nothing answers at for minutes before giving up."""
    if not address:
        raise ClusterError("--ray: give 'local' or the HOST:PORT of a Ray cluster's head")
    try:
        import ray
    except ImportError:
        raise ClusterError("--ray needs the ray package (pip install 'swimkit[learn]')") from None
    if not ray.is_initialized():
        if address == "local":
            ray.init(num_cpus=num_cpus or available_cores(), include_dashboard=False, log_to_driver=False)
        else:
            try:
                ray.init(address=address, log_to_driver=False)
            except (ConnectionError, RuntimeError, ray.exceptions.RayError) as e:
                if _refused_authentication(e):
                    raise ClusterError(f"--ray {address}: the Ray cluster there did not authenticate this "
                                       f"process (no or another token). {AUTH_HELP}") from None
                raise ClusterError(f"--ray {address}: no Ray cluster reachable there ({e})") from None
            except ValueError as e:
                raise ClusterError(f"--ray {address}: not a Ray address, give HOST:PORT ({e})") from None
    return ray


def results(fn: Callable[..., Any], calls: Dict[Hashable, Tuple[Any, ...]],
            num_cpus: float = 1) -> Iterator[Tuple[Hashable, Any, Optional[BaseException]]]:
    """Run ``fn(*args)`` for every ``key: args`` of ``calls`` as a Ray task of ``num_cpus`` CPUs
    (``connect`` first); yields ``(key, result, None)`` as each task finishes, or ``(key, None, error)``
    where the task raised or its worker died. Tasks still pending when the caller stops are cancelled."""
    import ray
    remote = ray.remote(num_cpus=num_cpus)(fn)
    pending = {remote.remote(*args): key for key, args in calls.items()}
    try:
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            key = pending.pop(ready[0])
            try:
                value = ray.get(ready[0])
            except ray.exceptions.RayError as e:
                yield key, None, e
            else:
                yield key, value, None
    finally:
        for ref in pending:
            ray.cancel(ref)


def folder_files(folder: Path) -> Dict[str, bytes]:
    """Every file under ``folder`` (sub-folders included) as ``{path relative to folder: bytes}``;
    left-over temporary files of an interrupted atomic write (names starting with '.') are left out.
    A folder that does not exist holds nothing."""
    folder = Path(folder)
    if not folder.is_dir():
        return {}
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file() and not any(part.startswith(".") for part in p.relative_to(folder).parts)}


def write_files(folder: Path, files: Dict[str, bytes]) -> None:
    """Write ``folder_files``' result under ``folder``, each file atomically; a path that would leave
    ``folder`` is refused."""
    folder = Path(folder)
    root = folder.resolve()
    for rel, data in files.items():
        path = folder / rel
        if Path(rel).is_absolute() or root not in (path.resolve(), *path.resolve().parents):
            raise ValueError(f"{rel!r}: not a path inside {folder}")
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_bytes(path, data)
