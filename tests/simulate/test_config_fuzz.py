"""Mutated shipped configs: rejected with a named field, or simulated safely; crashes are findings."""
import io
import json
import sys
import textwrap
from collections import Counter

import pytest
from hypothesis import HealthCheck, given, settings

from swimkit.simulate.config_fuzz import CaseRunner, case_bytes, cases, expected_field, judge_rejection


@pytest.fixture(scope="module")
def runner():
    with CaseRunner() as r:
        yield r


def test_mutated_configs_are_rejected_by_field_or_simulate_safely(runner):
    seen = Counter()

    @settings(max_examples=300, derandomize=True, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(case=cases())
    def check(case):
        raw, expect = case_bytes(case)
        result = runner.run(raw, expect, seed=0)
        seen[result["outcome"]] += 1
        assert result["ok"], {"case": case, **result}

    check()
    assert seen["rejected"] >= 100 and seen["simulated"] >= 30, seen  # both sides of the property ran
    assert runner.restarts == 0


def test_a_lone_out_of_range_number_must_be_the_named_field():
    from swimkit.simulate.config_fuzz import _base

    data = _base("alien")
    assert expected_field(data, [("set", ("links", 2, "capsule", "radius"), 1e300)], None) == "links[2].capsule.radius"
    assert expected_field(data, [("set", ("joints", 0, "anchor", 1), float("nan"))], None) == "joints[0].anchor[1]"
    assert expected_field(data, [("scale", ("joints", 3, "kp"), -1.0)], None) == "joints[3].kp"
    assert expected_field(data, [("set", ("joints", 3, "kp"), 0)], None) is None  # allowed: a passive hinge
    assert expected_field(data, [("delete", ("joints", 1, "kd"), None)], None) == "joints[1].kd"
    assert judge_rejection("f.yaml: joints[1].kp: bad", "f.yaml", "joints[1].kd")["ok"] is False
    assert judge_rejection("f.yaml: joints[1].kd: bad", "f.yaml", "joints[1].kd")["ok"] is True
    assert judge_rejection("joints[1].kd: bad", "f.yaml", None)["ok"] is False  # no file named


# A stand-in worker: answers every case, but dies with SIGSEGV on a file containing b"crash", or
# on its own second case when the file contains b"second".
_FAKE_WORKER = textwrap.dedent("""
    import base64, json, os, signal, sys
    count = 0
    for line in sys.stdin:
        job = json.loads(line)
        raw = base64.b64decode(job["yaml"])
        count += 1
        if b"crash" in raw or (b"second" in raw and count == 2):
            os.kill(os.getpid(), signal.SIGSEGV)
        print(json.dumps({"id": job["id"], "outcome": "rejected", "ok": True}), flush=True)
""")


def test_a_dying_worker_is_a_crash_finding_and_the_run_goes_on():
    with CaseRunner(worker_cmd=[sys.executable, "-c", _FAKE_WORKER]) as r:
        assert r.run(b"fine", None, 0)["ok"]
        crash = r.run(b"crash", None, 0)
        assert crash["outcome"] == "crash" and not crash["ok"]
        assert "SIGSEGV" in crash["problem"] and "again alone" in crash["problem"]
        assert r.run(b"fine", None, 0)["ok"]  # a fresh worker took over
        # Dies as the old worker's second case but passes alone: a crash left by earlier cases.
        state = r.run(b"second", None, 0)
        assert state["outcome"] == "crash" and "not alone" in state["problem"] and state["alone"]["ok"]
        assert r.restarts == 2


def test_fuzz_command_writes_one_json_line_per_case_and_a_summary(tmp_path):
    from swimkit.cli import main

    out = tmp_path / "fuzz.jsonl"
    main(["fuzz-configs", "--cases", "4", "--seed", "3", "--out", str(out)])
    rows = [json.loads(x) for x in out.read_text().splitlines()]
    assert len(rows) == 5 and [r["case"] for r in rows[:4]] == [1, 2, 3, 4]
    assert all(r["ok"] and r["outcome"] in ("rejected", "simulated") for r in rows[:4])
    assert rows[-1]["summary"] and rows[-1]["cases"] == 4 and rows[-1]["failures"] == 0 and rows[-1]["crashes"] == 0
