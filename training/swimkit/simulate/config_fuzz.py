"""Property check of the swimmer-config boundary on mutated shipped configs.

Takes the shipped configs (configs/swimmers/*.yaml) and mutations drawn by `hypothesis` (numbers
replaced by 0, -1, 1e300, NaN, tiny or huge values, by their field's extremes or scaled; fields
deleted or given the wrong type; lists grown; the whole body scaled; the file's bytes cut or spliced). Hands on one verdict per case:
the config must either fail with SwimmerConfigError naming the file and a field (for a lone
out-of-range number, that field), or build a SwimEnv whose reset() and 30 steps, in both hydro
models (CFD at grid 40), give finite observations and rewards or end cleanly as diverged.

Cases run in one worker subprocess (`python -m swimkit.simulate.config_fuzz --worker DIR`) that
answers case by case, so a segfault is a finding instead of the end of the run: when the worker
dies, the case is re-run alone in a fresh worker (to tell a crash of its own from one left by
earlier cases) and a new worker takes the next case. Used by tests/simulate/test_config_fuzz.py
(short, seeded) and `swimkit fuzz-configs` (long; JSON lines).
"""
from __future__ import annotations

import base64
import copy
import functools
import json
import math
import os
import re
import select
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

from swimkit.simulate.swimmer_config import FIELDS, available_swimmers, config_dir

STEPS = 30
CFD_GRID = 40
CASE_TIMEOUT_S = 120.0

# -- mutations -------------------------------------------------------------------------------
# A case is (swimmer, [mutation, ...], text_mutation or None); a mutation is (op, path, arg) with
# path a tuple of mapping keys and list indices into the parsed config.

SPECIAL_NUMBERS = (0, 0.0, -1, -1.0, 1e300, -1e300, math.nan, math.inf, -math.inf, 1e-300, 5e-324, 1e-12,
                   1e12, 1e308, 10**400, 2**63)
FACTORS = (0.0, -1.0, 1e-300, 1e-6, 1e-3, 0.1, 0.5, 2.0, 10.0, 100.0, 1e3, 1e6, 1e300)
JUNK = ("text", "", None, True, [], {}, [1, 2, 3], {"x": 1}, "1e300", [[[[0]]]])
_LENGTH_KEYS = {"from", "to", "radius", "anchor"}
_Loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_Dumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


@functools.lru_cache(maxsize=None)
def _parsed(name: str) -> dict:
    return yaml.load((config_dir() / f"{name}.yaml").read_text(), Loader=_Loader)


def _base(name: str) -> dict:
    return copy.deepcopy(_parsed(name))


def _walk(node, path=()):
    yield path, node
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _walk(v, path + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _walk(v, path + (i,))


def _paths(data) -> dict[str, list[tuple]]:
    every = [p for p, _ in _walk(data) if p]
    return {
        "number": [p for p, v in _walk(data) if isinstance(v, (int, float)) and not isinstance(v, bool)],
        "any": every,
        "list": [p for p, v in _walk(data) if isinstance(v, list) and v],
    }


def _get(data, path):
    for k in path:
        data = data[k]
    return data


def _parent(data, path):
    """(container, key) of path, or None where an earlier mutation removed it."""
    try:
        parent = _get(data, path[:-1])
        parent[path[-1]]
    except (KeyError, IndexError, TypeError):
        return None
    return parent, path[-1]


def _scale_lengths(node, factor):
    if isinstance(node, dict):
        for k, v in node.items():
            if k in _LENGTH_KEYS and isinstance(v, (int, float, list)):
                node[k] = [_mul(x, factor) if isinstance(x, (int, float)) else x for x in v] if isinstance(v, list) \
                    else _mul(v, factor)
            else:
                _scale_lengths(v, factor)
    elif isinstance(node, list):
        for v in node:
            _scale_lengths(v, factor)


def _grow_chain(data, count):
    """Appends `count` links (copies of the last one) and the joints that chain them on."""
    links, joints = data.get("links"), data.get("joints")
    if not (isinstance(links, list) and links and isinstance(joints, list) and joints):
        return
    link, joint = links[-1], joints[-1]
    if not (isinstance(link, dict) and isinstance(joint, dict)):
        return
    parent = link.get("name")
    for k in range(count):
        new = copy.deepcopy(link)
        new["name"] = f"extra{k}"
        j = copy.deepcopy(joint)
        j.update(name=f"extra_joint{k}", parent=parent, child=new["name"])
        links.append(new)
        joints.append(j)
        parent = new["name"]


def _mul(x, factor):
    try:
        return x * factor
    except OverflowError:  # int * huge float
        return math.inf


def apply_mutations(data, mutations):
    data = copy.deepcopy(data)
    for op, path, arg in mutations:
        if op == "scale_lengths":
            _scale_lengths(data, arg)
            continue
        if op == "grow_chain":
            _grow_chain(data, arg)
            continue
        where = _parent(data, path)
        if where is None:
            continue
        parent, key = where
        if op in ("set", "retype"):
            parent[key] = copy.deepcopy(arg)
        elif op == "bound" and _schema_key(path) is not None and FIELDS[_schema_key(path)].low is not None:
            f = FIELDS[_schema_key(path)]  # arg in [0, 1]: from the field's lowest to its highest value
            parent[key] = f.low + arg * (f.high - f.low) if f.low <= 0 else f.low * (f.high / f.low) ** arg
        elif op == "scale" and isinstance(parent[key], (int, float)) and not isinstance(parent[key], bool):
            parent[key] = _mul(parent[key], arg)
        elif op == "delete":
            del parent[key]
        elif op == "grow" and isinstance(parent[key], list) and parent[key]:
            parent[key].extend(copy.deepcopy(parent[key][-1]) for _ in range(arg))
    return data


def apply_text_mutation(raw: bytes, text_mutation) -> bytes:
    if text_mutation is None:
        return raw
    op, at, arg = text_mutation
    cut = int(at * len(raw))
    if op == "truncate":
        return raw[:cut]
    if op == "splice":
        return raw[:cut] + arg + raw[cut:]
    if op == "repeat_line":
        lines = raw.splitlines(keepends=True)
        i = min(int(at * len(lines)), len(lines) - 1)
        return b"".join(lines[: i + 1] + [lines[i]] * arg + lines[i + 1:])
    raise ValueError(f"unknown text mutation {op!r}")


def field_path(path: tuple) -> str:
    """(links, 0, capsule, radius) -> links[0].capsule.radius, as SwimmerConfigError names it."""
    out = ""
    for k in path:
        out += f"[{k}]" if isinstance(k, int) else (f".{k}" if out else str(k))
    return out


def _schema_key(path: tuple) -> str | None:
    key = re.sub(r"\[\d+\]", "[i]", field_path(path))
    key = re.sub(r"(\.from|\.to|\.anchor|\.limits)\[i\]$", r"\1", key)
    return key if key in FIELDS else None


def expected_field(data, mutations, text_mutation) -> str | None:
    """The field a rejection must name where the case pins it down: a lone mutation that makes a
    number non-finite, out of its range or not a number, or deletes a required field."""
    if text_mutation is not None or len(mutations) != 1:
        return None
    op, path, arg = mutations[0]
    if op in ("set", "retype", "scale"):
        where = _parent(data, path)
        key = _schema_key(path)
        if where is None or key is None or FIELDS[key].low is None:
            return None
        parent, key_in_parent = where
        value = _mul(parent[key_in_parent], arg) if op == "scale" else arg
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return field_path(path)
        f = FIELDS[key]
        try:
            inside = f.low <= float(value) <= f.high
        except OverflowError:
            inside = False
        return None if inside else field_path(path)
    if op == "delete" and _schema_key(path) is not None and FIELDS[_schema_key(path)].default == "required":
        if path[-1] in ("from", "to", "radius", "anchor", "limits", "torque_limit", "kp", "kd", "name", "capsule",
                        "parent", "child"):
            return field_path(path)
    return None


def case_bytes(case) -> tuple[bytes, str | None]:
    """The file a case stands for and the field its rejection must name (None: any field)."""
    swimmer, mutations, text_mutation = case
    data = _parsed(swimmer)
    mutated = apply_mutations(data, mutations)
    raw = yaml.dump(mutated, Dumper=_Dumper, sort_keys=False, default_flow_style=None, width=200).encode()
    return apply_text_mutation(raw, text_mutation), expected_field(data, mutations, text_mutation)


def cases():
    """hypothesis strategy of cases over the shipped configs."""
    from hypothesis import strategies as st

    @functools.lru_cache(maxsize=None)
    def for_swimmer(name):
        p = _paths(_base(name))
        numbers = st.one_of(st.sampled_from(SPECIAL_NUMBERS), st.floats(), st.integers(-10**6, 10**6))
        factors = st.one_of(st.sampled_from(FACTORS), st.floats(-1e3, 1e3))
        mutation = st.one_of(
            st.tuples(st.just("set"), st.sampled_from(p["number"]), numbers),
            st.tuples(st.just("scale"), st.sampled_from(p["number"]), factors),
            st.tuples(st.just("scale"), st.sampled_from(p["number"]), st.floats(0.2, 5.0)),
            st.tuples(st.just("bound"), st.sampled_from(p["number"]), st.one_of(st.sampled_from([0.0, 1.0]), st.floats(0, 1))),
            st.tuples(st.just("scale_lengths"), st.just(()), factors),
            st.tuples(st.just("delete"), st.sampled_from(p["any"]), st.none()),
            st.tuples(st.just("retype"), st.sampled_from(p["any"]), st.sampled_from(JUNK)),
            st.tuples(st.just("grow"), st.sampled_from(p["list"]), st.integers(1, 80)),
            st.tuples(st.just("grow_chain"), st.just(("links",)), st.integers(1, 70)),
        )
        text = st.one_of(
            st.none(), st.none(), st.none(), st.none(), st.none(), st.none(),
            st.tuples(st.just("truncate"), st.floats(0, 1), st.none()),
            st.tuples(st.just("splice"), st.floats(0, 1), st.binary(min_size=1, max_size=16)),
            st.tuples(st.just("repeat_line"), st.floats(0, 1), st.integers(1, 2000)),
        )
        return st.tuples(st.just(name), st.lists(mutation, min_size=1, max_size=3), text)

    return st.sampled_from(available_swimmers()).flatmap(for_swimmer)


def describe(case) -> dict:
    swimmer, mutations, text_mutation = case
    return {"swimmer": swimmer, "mutations": [[op, field_path(path), repr(arg)] for op, path, arg in mutations],
            "text_mutation": None if text_mutation is None else [text_mutation[0], text_mutation[1], repr(text_mutation[2])]}


# -- one case, inside the worker -----------------------------------------------------------------

# A field path as SwimmerConfigError writes it: names, [index], and unknown keys that are no plain
# name as their repr() ('a b', 5, None).
_SEGMENT = r"""(?:[A-Za-z_]\w*|'(?:[^'\\]|\\.)*'|"(?:[^"\\]|\\.)*"|[-+\w.]+)"""
_FIELD_RE = re.compile(rf"(\(file\)|{_SEGMENT}(\[\d+\])*(\.{_SEGMENT}(\[\d+\])*)*): ")


def judge_rejection(message: str, path: str, expect: str | None) -> dict:
    out = {"outcome": "rejected", "message": message[:300]}
    rest = message[len(path) + 2:] if message.startswith(path + ": ") else None
    m = _FIELD_RE.match(rest) if rest is not None else None
    if m is None:
        return {**out, "ok": False, "problem": "error does not name the file and a field"}
    out["field"] = m.group(1)
    if expect is not None and m.group(1) != expect:
        return {**out, "ok": False, "problem": f"error names {m.group(1)!r}, expected {expect!r}"}
    return {**out, "ok": True}


def run_env(spec, hydro: str, seed: int) -> str:
    """'finite' or 'diverged: <reason>'; raises AssertionError on a broken promise."""
    import numpy as np

    from swimkit.simulate.env import SwimEnv

    env = SwimEnv(spec, hydro=hydro, grid=CFD_GRID, max_episode_steps=STEPS)
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    assert np.all(np.isfinite(obs)), f"{hydro}: non-finite observation from reset(): {obs}"
    for t in range(STEPS):
        obs, reward, terminated, truncated, info = env.step(rng.uniform(0.0, 1.0, env.action_space.shape))
        assert np.all(np.isfinite(obs)) and math.isfinite(reward), f"{hydro}: step {t}: non-finite observation or reward"
        if terminated:
            assert info.get("diverged"), f"{hydro}: step {t}: terminated without a divergence reason"
            return f"diverged: {info['diverged']}"
        if truncated:
            break
    return "finite"


def check_case(path: Path, raw: bytes, expect: str | None, seed: int) -> dict:
    from swimkit.simulate.swimmer_config import SwimmerConfigError, load_swimmer

    path.write_bytes(raw)
    t0 = time.perf_counter()
    try:
        spec = load_swimmer(path)
    except SwimmerConfigError as e:
        out = judge_rejection(str(e), str(path), expect)
    except Exception as e:  # anything else escaped the checker
        out = {"outcome": "escaped", "ok": False, "problem": f"{type(e).__name__}: {e}"[:300]}
    else:
        out = {"outcome": "simulated", "ok": True}
        if expect is not None:
            out = {**out, "ok": False, "problem": f"accepted, expected an error naming {expect!r}"}
        for hydro in ("cfd", "simplified"):
            try:
                out[hydro] = run_env(spec, hydro, seed)
            except AssertionError as e:
                out.update(ok=False, problem=str(e)[:300])
                break
            except Exception as e:  # the simulator refused a config the checker accepted
                out.update(ok=False, problem=f"{hydro}: {type(e).__name__}: {e}"[:300])
                break
    out["seconds"] = round(time.perf_counter() - t0, 4)
    return out


def worker_main(folder: str):
    """Reads one JSON case per line on stdin, answers one JSON line each on stdout."""
    import faulthandler

    import swimkit

    swimkit.limit_blas_threads()
    faulthandler.enable()  # a segfault prints the Python stack to stderr
    answer = sys.stdout
    sys.stdout = sys.stderr  # nothing else may write into the answer stream
    for line in sys.stdin:
        job = json.loads(line)
        path = Path(folder) / f"case-{job['id']}.yaml"
        result = check_case(path, base64.b64decode(job["yaml"]), job.get("expect"), int(job["seed"]))
        answer.write(json.dumps({"id": job["id"], **result}) + "\n")
        answer.flush()
        path.unlink(missing_ok=True)


# -- the parent side -----------------------------------------------------------------------------

class CaseRunner:
    """Sends cases to one long-lived worker; a case the worker dies on is re-run alone."""

    def __init__(self, worker_cmd: list[str] | None = None, timeout_s: float = CASE_TIMEOUT_S):
        self.folder = tempfile.TemporaryDirectory(prefix="swimkit-fuzz-")
        self.cmd = (worker_cmd or [sys.executable, "-m", "swimkit.simulate.config_fuzz", "--worker"]) + [self.folder.name]
        self.timeout_s = timeout_s
        self.proc = None
        self.last_rc = None
        self.died = ""
        self.restarts = 0
        self._next = 0

    def _start(self):
        self.log = tempfile.TemporaryFile()
        self.proc = subprocess.Popen(self.cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self.log,
                                     env={**os.environ, "PYTHONFAULTHANDLER": "1"})

    def _stop(self):
        if self.proc is not None:
            if self.proc.poll() is None:
                self.proc.kill()
            self.last_rc = self.proc.wait()
            for f in (self.proc.stdin, self.proc.stdout):
                try:
                    f.close()
                except OSError:
                    pass
            self.proc = None

    def _ask(self, job: dict) -> dict | None:
        """The worker's answer, or None if it died or timed out (then it is stopped)."""
        if self.proc is None:
            self._start()
        ready = True
        try:
            self.proc.stdin.write((json.dumps(job) + "\n").encode())
            self.proc.stdin.flush()
            ready = bool(select.select([self.proc.stdout], [], [], self.timeout_s)[0])
            line = self.proc.stdout.readline() if ready else b""
        except OSError:  # a broken pipe: it is gone already
            line = b""
        if line:
            return json.loads(line)
        if ready:  # end of its output: let it finish dying, to read how
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                pass
        self._stop()
        self.died = _exit_text(self.last_rc) if ready else f"timed out after {self.timeout_s:g} s"
        return None

    def run(self, raw: bytes, expect: str | None, seed: int) -> dict:
        self._next += 1
        job = {"id": self._next, "yaml": base64.b64encode(raw).decode(), "expect": expect, "seed": seed}
        answer = self._ask(job)
        if answer is not None:
            return answer
        first, tail = self.died, self._log_tail()
        self.restarts += 1
        alone = self._ask(job)  # a fresh worker, this case only
        if alone is not None:
            self._stop()  # the next case starts a fresh worker too
            return {"id": job["id"], "outcome": "crash", "ok": False, "problem": f"worker {first} (not alone)",
                    "alone": alone, "stderr": tail}
        return {"id": job["id"], "outcome": "crash", "ok": False, "problem": f"worker {first}, again alone: {self.died}",
                "stderr": self._log_tail() or tail}

    def _log_tail(self) -> str:
        try:
            self.log.seek(0)
            return self.log.read()[-2000:].decode(errors="replace")
        except (OSError, ValueError):
            return ""

    def close(self):
        self._stop()
        self.folder.cleanup()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _exit_text(rc) -> str:
    if rc is None:
        return "died"
    if rc < 0:
        import signal
        try:
            return f"killed by {signal.Signals(-rc).name}"
        except ValueError:
            return f"killed by signal {-rc}"
    return f"exited with status {rc}"


def fuzz(num_cases: int, seed: int = 0, out=None, runner: CaseRunner | None = None) -> dict:
    """Runs num_cases hypothesis-drawn cases; one JSON line per case on `out`; returns the summary."""
    from hypothesis import HealthCheck, Phase, given, settings
    from hypothesis import seed as hseed

    counts = {"cases": 0, "rejected": 0, "simulated": 0, "diverged": 0, "failures": 0, "crashes": 0}
    own = runner is None
    runner = runner or CaseRunner()
    t0 = time.perf_counter()

    @hseed(seed)
    @settings(max_examples=num_cases, deadline=None, database=None, phases=[Phase.generate],
              suppress_health_check=list(HealthCheck))
    @given(case=cases())
    def one(case):
        raw, expect = case_bytes(case)
        result = runner.run(raw, expect, seed + counts["cases"])
        counts["cases"] += 1
        counts["rejected"] += result.get("outcome") == "rejected"
        counts["simulated"] += result.get("outcome") == "simulated"
        counts["diverged"] += any(str(result.get(h, "")).startswith("diverged") for h in ("cfd", "simplified"))
        counts["failures"] += not result.get("ok")
        counts["crashes"] += result.get("outcome") == "crash"
        if out is not None:
            row = {"case": counts["cases"], **describe(case), **result}
            if not result.get("ok"):
                row["yaml"] = raw.decode(errors="replace")[:20000]
            out.write(json.dumps(row) + "\n")
            out.flush()

    try:
        one()
    finally:
        if own:
            runner.close()
    return {"summary": True, **counts, "worker_restarts": runner.restarts, "seed": seed,
            "seconds": round(time.perf_counter() - t0, 1)}


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--worker":
        worker_main(sys.argv[2])
    else:
        sys.exit("usage: python -m swimkit.simulate.config_fuzz --worker FOLDER (started by CaseRunner)")
