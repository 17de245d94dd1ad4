"""The binding's game-loop and ABI-edge wrappers against the real library: range-checked ids, joints(),
domain loading from bytes, I/O errors with paths, status and events, the batched link read-back, and
frame-rate independent stepping."""
import numpy as np
import pytest


def test_ids_are_range_checked_and_tied_to_their_world(models, runtime):
    c = runtime.Controller.load(models / "dd.onnx")
    w, other = runtime.World(), runtime.World()
    i = w.add_swimmer(c)
    j = other.add_swimmer(c)
    assert w.root(i).shape == (3,) and i != j
    for bad in (-1, 2 ** 64, 0):
        with pytest.raises(ValueError):
            w.root(bad)
    with pytest.raises(TypeError):
        w.root(1.5)
    for alias in (i + 2 ** 32, j, i ^ (1 << 40)):  # no truncation can reach a real swimmer
        with pytest.raises(runtime.SwimkitError, match="unknown swimmer") as e:
            w.root(alias)
        assert e.value.status == 2
    assert w.ids().dtype == np.uint64 and int(w.ids()[0]) == i


def test_joints_place_the_link_frames(models, runtime):
    c = runtime.Controller.load(models / "mm.onnx")
    joints = c.joints()
    assert joints.shape == (4, 6) and (joints[:, 0] < joints[:, 1]).all() and (joints[:, 4] < joints[:, 5]).all()
    w = runtime.World()
    i = w.add_swimmer(c, x=1.0, y=-2.0, heading=0.7)
    links = w.links(i)
    # Link k's origin is its joint's pivot: the anchor, in the parent frame, from the parent's origin.
    for parent, child, ax, ay, _, _ in joints:
        p, q = links[int(parent)], links[int(child)]
        want = p[:2] + np.array([[np.cos(p[2]), -np.sin(p[2])], [np.sin(p[2]), np.cos(p[2])]]) @ np.array([ax, ay])
        np.testing.assert_allclose(q[:2], want, atol=1e-5)


def test_domains_from_bytes_and_io_errors(models, runtime, tmp_path):
    E = runtime.SwimkitError
    data, dom = (models / "dd.onnx").read_bytes(), (models / "dd.domain").read_bytes()
    assert runtime.Controller.from_bytes(data, domain=dom).info["has_domain"]
    with pytest.raises(E, match="dd.domain"):
        runtime.Controller.from_bytes(data)
    assert not runtime.Controller.from_bytes(data, allow_missing_domain=True).info["has_domain"]
    (tmp_path / "dd.onnx").write_bytes(data)  # copied without its sidecar
    with pytest.raises(E, match="allow_missing_domain") as e:
        runtime.Controller.load(tmp_path / "dd.onnx")
    assert e.value.status == 3
    assert not runtime.Controller.load(tmp_path / "dd.onnx", allow_missing_domain=True).info["has_domain"]
    with pytest.raises(E, match="directory") as e:
        runtime.Controller.load(tmp_path)
    assert e.value.status == 3 and str(tmp_path) in str(e.value)


def test_capabilities_status_and_events(models, runtime):
    dd, mm = runtime.Controller.load(models / "dd.onnx"), runtime.Controller.load(models / "mm.onnx")
    assert dd.info["capabilities"] == {"direction", "goal", "path"}
    assert mm.info["capabilities"] == {"direction", "goal", "path", "speed"}
    w = runtime.World()
    a, b = w.add_swimmer(dd), w.add_swimmer(mm, y=1.0)
    assert "speed_ignored" in w.status(a)["flags"] and "speed_ignored" not in w.status(b)["flags"]
    w.set_goal(a, 1.5, 0.0, 0.5, arrival_radius=0.3)
    w.set_path(b, [(1.0, 1.0), (1.5, 2.0)], 0.5, arrival_radius=0.3)
    seen = []
    for _ in range(30 * 12):
        w.step(1 / 30)
        seen += w.events()
    kinds = {(s, k) for s, k, _ in seen}
    assert (a, "arrived") in kinds and (b, "path_finished") in kinds
    assert sum(1 for s, k, _ in seen if (s, k) == (a, "arrived")) == 1
    assert {"arrived", "idle"} <= w.status(a)["flags"] and "path_finished" in w.status(b)["flags"]
    assert w.status(a)["goal_distance"] < 0.3


def test_all_links_and_interpolated_steps(models, runtime):
    c = runtime.Controller.load(models / "mm.onnx")
    w = runtime.World()
    ids = [w.add_swimmer(c, x=float(k)) for k in range(3)]
    for i in ids:
        w.set_direction(i, 1.0, 0.5, 0.5)
    for _ in range(10):
        w.step(1 / 60)  # 60 Hz frames, a 30 Hz controller: one tick every other frame
    st = w.stats()
    assert st["steps"] == 10 and st["ticks"] == 5
    assert w.status(ids[0])["interpolation"] == pytest.approx(1.0)
    w.step(1 / 60)
    assert w.status(ids[0])["interpolation"] == pytest.approx(0.5, abs=1e-3)
    every = w.all_links()
    assert every.shape == (15, 3)
    for k, i in enumerate(w.ids()):
        np.testing.assert_array_equal(every[5 * k:5 * k + 5], w.links(int(i)))
    assert np.isfinite(every).all() and (np.abs(every[:, 2]) <= np.pi + 1e-6).all()


def test_bad_initial_values_are_refused_or_wrapped(models, runtime):
    c = runtime.Controller.load(models / "dd.onnx")
    w = runtime.World()
    with pytest.raises(runtime.SwimkitError, match="wants 13"):
        w.add_swimmer(c, state=[0.0] * 3)
    with pytest.raises(runtime.SwimkitError, match="bound"):
        w.add_swimmer(c, state=[1e30] * 13)
    i = w.add_swimmer(c, heading=1e30)
    assert abs(w.root(i)[2]) <= np.pi + 1e-6


def test_a_desired_speed_input_gets_the_requested_speed_clamped_to_its_range(models, runtime):
    """Contract 3: a direct-distillation file with a `desired_speed` slice (reference model: it swims at
    the speed it is given, trained range 0.2-0.8 m/s) reports the speed capability, is not flagged as
    ignoring speed, and swims faster when asked; a request beyond the range swims at the range's end."""
    c = runtime.Controller.load(models / "dd_speed.onnx")
    assert c.info["capabilities"] == {"direction", "goal", "path", "speed"}
    assert c.metadata("swimkit.speed_range") == "0.2,0.8" and c.info["contract_version"] >= 3
    w = runtime.World(projection=False)
    ids = [w.add_swimmer(c, y=2.0 * k) for k in range(3)]
    for i, v in zip(ids, (0.3, 0.6, 5.0)):
        w.set_direction(i, 1.0, 0.0, v)
        assert "speed_ignored" not in w.status(i)["flags"]
    x0 = w.roots()[:, 0].copy()
    for _ in range(60):
        w.step(1 / 30)
    speed = (w.roots()[:, 0] - x0) / 2.0
    assert speed[0] < 0.8 * speed[1]
    assert speed[2] == pytest.approx(speed[1] * 0.8 / 0.6, rel=0.15)
