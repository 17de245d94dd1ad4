"""The ctypes binding drives the real libswimkit.so: inference matches ONNX Runtime in Python, the
projection matches the reference maths, errors come back as statuses with messages."""
import math
from pathlib import Path

import numpy as np
import onnxruntime as ort
import pytest

from swimkit.export.domain import Domain

ROOT = Path(__file__).resolve().parents[2]


def _session(path):
    so = ort.SessionOptions()
    so.intra_op_num_threads = 1
    return ort.InferenceSession(str(path), so, providers=["CPUExecutionProvider"])


def test_metadata_and_geometry(models, runtime):
    c = runtime.Controller.load(models / "mm.onnx")
    info = c.info
    assert info["kind"] == "motion_matching" and info["has_domain"]
    assert (info["state_dim"], info["control_dim"], info["recurrent_dim"]) == (13, 48, 2)
    assert c.metadata("swimkit.control_layout") == "past_trajectory:0:24;desired_trajectory:24:24"
    with pytest.raises(KeyError):
        c.metadata("swimkit.nope")
    links = c.links()
    assert links.shape == (5, 5) and (links[:, 4] > 0).all()


def test_one_step_equals_onnxruntime_and_integration(models, runtime):
    """A direct-distillation step: the runtime's batched inference gives ORT's next state for each
    swimmer's own local target direction, and the root moves by the predicted local velocity."""
    c = runtime.Controller.load(models / "dd.onnx")
    sess = _session(models / "dd.onnx")
    w = runtime.World(projection=False)
    rng = np.random.default_rng(1)
    n, dt = 5, 1 / 30
    headings = rng.uniform(-3, 3, n)
    state0 = rng.normal(0, 0.2, (n, 13)).astype(np.float32)
    rec0 = np.zeros((n, 66), np.float32)
    rec0[:, 0] = 1.0
    ids = [w.add_swimmer(c, x=float(i), y=0.0, heading=float(headings[i]), state=state0[i], recurrent=rec0[i])
           for i in range(n)]
    dirs = rng.normal(size=(n, 2))
    for i, d in zip(ids, dirs):
        w.set_direction(i, float(d[0]), float(d[1]), 0.5)
    w.step(dt)
    # The control the runtime should have built: the world direction rotated into each root frame.
    ang = np.arctan2(dirs[:, 1], dirs[:, 0]) - headings
    control = np.stack([np.cos(ang), np.sin(ang)], 1).astype(np.float32)
    want, _ = sess.run(None, {"state": state0, "control": control, "recurrent_in": rec0})
    for k, i in enumerate(ids):
        got = w.state(i)
        np.testing.assert_allclose(got[:5], want[k, :5], rtol=1e-4, atol=1e-5)
        root = w.root(i)
        mid = headings[k] + 0.5 * want[k, 2] * dt
        vx, vy = want[k, 0], want[k, 1]
        assert root[0] == pytest.approx(k + (math.cos(mid) * vx - math.sin(mid) * vy) * dt, abs=1e-5)
        assert root[1] == pytest.approx((math.sin(mid) * vx + math.cos(mid) * vy) * dt, abs=1e-5)


def test_projection_matches_reference(models, runtime):
    """From a state far outside the training data, the runtime projects ORT's prediction exactly as
    Domain.project does."""
    dom = Domain.from_bytes((models / "dd.domain").read_bytes())
    c = runtime.Controller.load(models / "dd.onnx")
    sess = _session(models / "dd.onnx")
    s0 = (dom.mean + 6.0 * dom.scale).astype(np.float32)
    rec0 = np.zeros(66, np.float32)
    rec0[0] = 1.0
    w = runtime.World(projection=True)
    i = w.add_swimmer(c, state=s0, recurrent=rec0)
    w.set_direction(i, 1.0, 0.0, 0.5)
    w.step(1 / 30)
    raw, _ = sess.run(None, {"state": s0[None], "control": np.array([[1, 0]], np.float32),
                             "recurrent_in": rec0[None]})
    want = dom.project(raw.astype(np.float64))[0]
    lim = np.array([-0.9, 0.9])
    want[5:9] = np.clip(want[5:9], *lim)  # joint limits apply after projection
    np.testing.assert_allclose(w.state(i), want, rtol=1e-3, atol=1e-3)
    assert not np.allclose(w.state(i), raw[0], atol=1e-2)
    assert w.stats()["projected_states"] == 1


def _rollout(runtime, path, projection, steps=600):
    c = runtime.Controller.load(path)
    w = runtime.World(projection=projection)
    i = w.add_swimmer(c)
    w.set_goal(i, 8.0, 8.0, 0.5)  # beyond reach in 600 steps: it swims the whole time, never idles
    peak = 0.0
    for _ in range(steps):
        w.step(1 / 30)
        s = w.state(i)
        peak = max(peak, float(np.abs(s).max())) if np.isfinite(s).all() else math.inf
    return peak, w.stats()


def test_projection_prevents_drift_divergence(models, runtime):
    peak_on, st_on = _rollout(runtime, models / "mm_drift.onnx", True)
    peak_off, st_off = _rollout(runtime, models / "mm_drift.onnx", False)
    assert peak_on < 20.0 and st_on["projected_states"] > 0
    assert peak_off > 1e3 or st_off["nonfinite_resets"] > 0
    # A well-behaved controller is rarely touched while it swims (an idle swimmer at rest is below the
    # slowest speed in its data and is projected every tick).
    peak_ok, st_ok = _rollout(runtime, models / "mm.onnx", True)
    assert peak_ok < 20.0 and st_ok["projected_states"] < 0.25 * st_ok["steps"]


def test_errors_are_statuses_with_messages(models, runtime, tmp_path):
    E = runtime.SwimkitError
    with pytest.raises(E, match="missing metadata"):
        runtime.Controller.load(models / "bad_no_metadata.onnx")
    data = (models / "dd.onnx").read_bytes()
    for cut in (0, 10, 100, len(data) // 2, len(data) - 1):
        with pytest.raises(E) as e:
            runtime.Controller.from_bytes(data[:cut], allow_missing_domain=True)
        assert e.value.status == 4 and str(e.value)
    garbage = bytearray(data)
    garbage[200:260] = b"\xff" * 60
    with pytest.raises(E):
        runtime.Controller.from_bytes(bytes(garbage), allow_missing_domain=True)
    with pytest.raises(E, match="cannot open"):
        runtime.Controller.load(tmp_path / "missing.onnx")
    c = runtime.Controller.load(models / "dd.onnx")
    with pytest.raises(E, match="domain"):
        c.load_domain(data=(models / "dd.domain").read_bytes()[:-8])
    w = runtime.World()
    i = w.add_swimmer(c)
    with pytest.raises(E, match="NaN"):
        w.set_goal(i, float("nan"), 0.0, 0.5)
    with pytest.raises(E, match="dt"):
        w.step(0.0)
    with pytest.raises(E, match="unknown swimmer"):
        w.root(i + 12345)
    with pytest.raises(E, match="state"):
        w.add_swimmer(c, state=[float("inf")] * 13)
    w.remove_swimmer(i)
    with pytest.raises(E, match="unknown swimmer"):
        w.set_direction(i, 1, 0, 0.5)


def _with_version(path, version: str) -> bytes:
    import onnx
    m = onnx.load(str(path))
    for p in m.metadata_props:
        if p.key == "swimkit.contract_version":
            p.value = version
    return m.SerializeToString()


def test_contract_versions_the_runtime_reads(models, runtime):
    """Version-1 to -3 files (written before the gait_policy kind, the speed input and the clock base were defined)
    keep loading; unknown versions are refused with the range the runtime reads; a desired_speed slice
    in a version-2 file is refused."""
    domain = (models / "dd.domain").read_bytes()
    for old in ("1", "2", "3"):
        c = runtime.Controller.from_bytes(_with_version(models / "dd.onnx", old), domain=domain)
        assert c.info["contract_version"] == int(old) and c.info["kind"] == "direct_distillation"
    assert runtime.Controller.load(models / "mm.onnx").info["contract_version"] == 4
    with pytest.raises(runtime.SwimkitError, match=r"reads \(1\.\.4\)") as e:
        runtime.Controller.from_bytes(_with_version(models / "dd.onnx", "5"))
    assert e.value.status == 4
    with pytest.raises(runtime.SwimkitError, match="'desired_speed' needs contract 3"):
        runtime.Controller.from_bytes(_with_version(models / "dd_speed.onnx", "2"),
                                      domain=(models / "dd_speed.domain").read_bytes())


@pytest.mark.parametrize("swimmer", ["five_link", "four_legged"])
def test_shipped_gait_policies_are_recognised_and_refused(runtime, swimmer):
    path = ROOT / "models" / swimmer / "gait_policy.onnx"
    with pytest.raises(runtime.SwimkitError, match="gait policies need the simulator") as e:
        runtime.Controller.load(path)
    assert e.value.status == 5  # SWK_UNSUPPORTED: a valid file of a kind this runtime does not step


def test_school_links_follow_path(models, runtime):
    c = runtime.Controller.load(models / "mm.onnx")
    w = runtime.World()
    school = w.create_school(speed=0.6, w_goal=1.0)
    members = [w.add_swimmer(c, x=0.4 * (k % 5), y=0.4 * (k // 5)) for k in range(20)]
    for m in members:
        w.add_member(school, m)
    path = [(6.0, 0.0), (6.0, 6.0)]
    w.set_school_path(school, path)
    for _ in range(900):  # 30 s: members follow the path from their own places (round its corner, not across)
        w.step(1 / 30)
    roots = w.roots()
    assert roots.shape == (20, 3)
    assert np.hypot(*(roots[:, :2].mean(0) - np.array(path[-1]))) < 2.5
    links = w.links(members[0])
    assert links.shape == (5, 3)
    assert np.allclose(links[0], w.root(members[0]))
    seg = np.hypot(*(links[1:, :2] - links[:-1, :2]).T)
    assert np.all(seg > 0.05) and np.all(seg < 0.25)  # consecutive link frames sit one link length apart


def test_exit_hook_releases_every_open_handle(models, runtime):
    import subprocess
    import sys
    ctrl = runtime.Controller.load(models / "dd.onnx")
    world = runtime.World()
    world.add_swimmer(ctrl)
    assert ctrl in runtime._OPEN and world in runtime._OPEN
    runtime._close_all()  # what atexit runs: nothing is left for ONNX Runtime's static destructors
    assert ctrl._h is None and world._h is None
    # A process that exits with live handles exits cleanly.
    code = ("import swimkit.runtime as rt\n"
            f"rt.library({str(runtime.library()._name)!r})\n"
            f"c = rt.Controller.load({str(models / 'mm.onnx')!r}); w = rt.World(); w.add_swimmer(c); w.step(1 / 30)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
