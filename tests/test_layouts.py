"""swimkit.layouts is the one definition of every vector layout: for every shipped swimmer the C++ core
(through the binding), the observation the env emits, the contract metadata the exporter writes and the
shipped gait policy files agree with it slice by slice."""
from pathlib import Path

import numpy as np
import onnx
import pytest
import torch

from swimkit import layouts as L
from swimkit.export import contract as C
from swimkit.simulate import SimSettings, Simulation, SwimEnv, TaskSettings, available_swimmers, load_swimmer

SWIMMERS = available_swimmers()
MODELS = Path(__file__).resolve().parents[1] / "models"


def test_layout_basics():
    a = L.Layout.of(("x", 2), ("y", 3))
    assert a.total == 5 and a["y"] == L.Slice("y", 2, 3) == ("y", 2, 3) and a["y"].slice == slice(2, 5)
    assert L.Layout.parse(a.to_metadata()) == a and a.to_metadata() == "x:0:2;y:2:3"
    b = a + L.Layout.of(("z", 1))
    assert b.to_metadata() == "x:0:2;y:2:3;z:5:1" and "z" in b and "w" not in b
    vec = np.arange(12.0).reshape(2, 6)
    np.testing.assert_array_equal(b.get(vec, "y"), [[2, 3, 4], [8, 9, 10]])
    b.set(vec, "z", -1.0)
    assert (vec[:, 5] == -1).all()
    parts = {"x": vec[:, :2], "y": vec[:, 2:5], "z": vec[:, 5:]}
    np.testing.assert_array_equal(b.pack(parts), vec)
    t = b.pack({k: torch.as_tensor(v) for k, v in parts.items()})
    assert isinstance(t, torch.Tensor) and torch.equal(t, torch.as_tensor(vec))
    with pytest.raises(ValueError, match="missing slices"):
        b.pack({"x": vec[:, :2]})
    with pytest.raises(ValueError, match="size 3"):
        b.pack({**parts, "y": vec[:, :2]})
    with pytest.raises(ValueError, match="duplicate"):
        L.Layout.of(("x", 1), ("x", 2))
    with pytest.raises(KeyError, match="no slice 'w'"):
        b["w"]
    with pytest.raises(ValueError, match="unknown controller kind"):
        L.controller_state_layout("teleport", 3)


def test_documented_gait_observation_order():
    # The order docs/controller_contract.md and simulate/task.py describe, written out once here.
    assert L.gait_observation_layout(2, clock=True).to_metadata() == (
        "root_linear_velocity:0:2;root_angular_velocity:2:1;com_velocity:3:2;joint_angles:5:2;"
        "joint_velocities:7:2;last_action:9:2;target_direction:11:2;gait_clock:13:2")
    assert L.body_q_layout(2).to_metadata() == "root_position:0:2;root_rotation:2:2;joint_angles:4:2"
    assert L.body_v_layout(2).to_metadata() == "root_linear_velocity:0:2;root_angular_velocity:2:1;joint_velocities:3:2"


@pytest.mark.parametrize("swimmer", SWIMMERS)
def test_cpp_core_matches_the_body_layouts(swimmer):
    sim = Simulation(swimmer, SimSettings(hydro="simplified", grid=16))
    Q, V = L.body_q_layout(sim.spec), L.body_v_layout(sim.spec)
    assert (sim.core.nq, sim.core.nv) == (Q.total, V.total)
    assert sim.core.hinge_q_index == list(range(Q[L.JOINT_ANGLES].start, Q[L.JOINT_ANGLES].stop))
    assert sim.core.hinge_v_index == list(range(V[L.JOINT_VELOCITIES].start, V[L.JOINT_VELOCITIES].stop))
    rng = np.random.default_rng(3)
    n = sim.spec.num_joints
    angles = rng.uniform(np.array(sim.spec.joint_lower), np.array(sim.spec.joint_upper))
    vel = rng.normal(size=V.total)
    sim.reset(position=(0.3, -0.2), heading=0.7, joint_angles=angles, velocity=vel)
    np.testing.assert_allclose(Q.get(sim.q, L.ROOT_POSITION), [0.3, -0.2])
    np.testing.assert_allclose(Q.get(sim.q, L.ROOT_ROTATION), [np.cos(0.7), np.sin(0.7)])
    np.testing.assert_allclose(sim.joint_angles(), angles)
    np.testing.assert_allclose(sim.v, vel)
    np.testing.assert_allclose(sim.root_pose(), [0.3, -0.2, 0.7])
    # The aid velocity is added along the root's local forward axis (the C++ core's kVRootForward):
    # from rest with a straight body it shows up in root_linear_velocity's x, not its y.
    sim.reset(position=(0.0, 0.0), heading=0.7, joint_angles=np.zeros(n))
    sim.step(np.zeros(n), aid_velocity=0.4)
    vx, vy = V.get(sim.v, L.ROOT_LINEAR_VELOCITY)
    assert vx > 0.3 and abs(vy) < 0.04, (vx, vy)


def _rot(h, w):  # world -> root frame
    c, s = np.cos(h), np.sin(h)
    return np.array([c * w[0] + s * w[1], -s * w[0] + c * w[1]])


@pytest.mark.parametrize("clock_hz", [0.0, 1.25])
@pytest.mark.parametrize("swimmer", SWIMMERS)
def test_env_observation_contract_metadata_and_layouts_agree(swimmer, clock_hz):
    env = SwimEnv(swimmer, hydro="simplified", grid=16, task_settings=TaskSettings(clock_hz=clock_hz))
    spec = env.swimmer_spec
    obs_layout = L.gait_observation_layout(spec, clock=clock_hz > 0)
    assert env.observation_layout == obs_layout and env.observation_space.shape == (obs_layout.total,)
    # What the exporter writes into a gait_policy file says the same, slice by slice.
    meta = C.gait_policy_metadata(spec, control_rate_hz=1.0 / env.dt, clock_hz=clock_hz)
    state, control = L.Layout.parse(meta[C.META_STATE_LAYOUT]), L.Layout.parse(meta[C.META_CONTROL_LAYOUT])
    assert list(state + control) == list(obs_layout)
    assert L.Layout.parse(meta[C.META_ACTION_LAYOUT]).total == env.action_space.shape[0] == spec.num_joints
    assert len(C.geometry_parse(meta[C.META_LINKS], meta[C.META_JOINTS]).joints) == spec.num_joints

    # A known state: each named slice holds what it names.
    lo, hi = np.array(spec.joint_lower), np.array(spec.joint_upper)
    rng = np.random.default_rng(5)
    angles = lo + (hi - lo) * rng.uniform(0.2, 0.8, spec.num_joints)
    V = L.body_v_layout(spec)
    vel = rng.normal(scale=0.3, size=V.total)
    heading, target = 0.6, np.array([-0.6, 0.8])
    obs, _ = env.reset(seed=0, options={"heading": heading, "target_direction": target, "joint_angles": angles,
                                        "velocity": vel, "position": (0.1, 0.2)})
    sim = env.simulation
    get = lambda name: obs_layout.get(obs, name)  # noqa: E731
    np.testing.assert_allclose(get(L.ROOT_LINEAR_VELOCITY), V.get(vel, L.ROOT_LINEAR_VELOCITY), atol=1e-6)
    np.testing.assert_allclose(get(L.ROOT_ANGULAR_VELOCITY), V.get(vel, L.ROOT_ANGULAR_VELOCITY), atol=1e-6)
    np.testing.assert_allclose(get(L.COM_VELOCITY), _rot(heading, sim.com()[1]), atol=1e-6)
    np.testing.assert_allclose(get(L.JOINT_ANGLES), sim.joint_angles(), atol=1e-6)
    np.testing.assert_allclose(get(L.JOINT_ANGLES), angles, atol=1e-6)
    np.testing.assert_allclose(get(L.JOINT_VELOCITIES), V.get(vel, L.JOINT_VELOCITIES), atol=1e-6)
    np.testing.assert_allclose(get(L.LAST_ACTION), (angles - lo) / (hi - lo), atol=1e-6)
    np.testing.assert_allclose(get(L.TARGET_DIRECTION), _rot(heading, target), atol=1e-6)
    if clock_hz > 0:
        np.testing.assert_allclose(get(L.GAIT_CLOCK), [0.0, 1.0], atol=1e-6)
        obs, *_ = env.step(np.full(spec.num_joints, 0.5, np.float32))
        phase = 2 * np.pi * clock_hz * env.dt
        np.testing.assert_allclose(get(L.GAIT_CLOCK), [np.sin(phase), np.cos(phase)], atol=1e-6)
    else:
        assert L.GAIT_CLOCK not in obs_layout


@pytest.mark.parametrize("swimmer", sorted(p.name for p in MODELS.iterdir() if (p / "gait_policy.onnx").is_file()))
def test_shipped_gait_policy_files_declare_the_env_observation(swimmer):
    m = onnx.load(str(MODELS / swimmer / "gait_policy.onnx"))
    meta = {p.key: p.value for p in m.metadata_props}
    clock_hz = float(meta[C.META_GAIT_CLOCK_HZ])
    speed = meta.get(C.META_SPEED_RANGE)   # contract 3: a speed-conditioned policy observes its desired speed
    speed_range = tuple(float(x) for x in speed.split(",")) if speed else None
    env = SwimEnv(meta[C.META_SWIMMER], hydro="simplified", grid=16,
                  task_settings=TaskSettings(clock_hz=clock_hz, speed_range=speed_range))
    declared = L.Layout.parse(meta[C.META_STATE_LAYOUT]) + L.Layout.parse(meta[C.META_CONTROL_LAYOUT])
    assert meta[C.META_SWIMMER] == swimmer and list(declared) == list(env.observation_layout)
    widths = {vi.name: vi.type.tensor_type.shape.dim[1].dim_value for vi in list(m.graph.input) + list(m.graph.output)}
    assert widths == {C.INPUT_STATE: L.Layout.parse(meta[C.META_STATE_LAYOUT]).total,
                      C.INPUT_CONTROL: L.Layout.parse(meta[C.META_CONTROL_LAYOUT]).total,
                      C.OUTPUT_ACTION: env.action_space.shape[0]}


def _contract_link_points(geom: C.Geometry, pose, angles):
    """World capsule end points by the contract's forward kinematics (runtime_cpp/src/kinematics.h)."""
    frames = [tuple(pose)]
    frames += [None] * (len(geom.links) - 1)
    for j, a in zip(geom.joints, angles):
        x, y, t = frames[j.parent]
        c, s = np.cos(t), np.sin(t)
        frames[j.child] = (x + c * j.anchor[0] - s * j.anchor[1], y + s * j.anchor[0] + c * j.anchor[1], t + a)
    out = []
    for (x, y, t), link in zip(frames, geom.links):
        c, s = np.cos(t), np.sin(t)
        out += [(x + c * p[0] - s * p[1], y + s * p[0] + c * p[1]) for p in (link.p0, link.p1)]
    return np.array(out)


@pytest.mark.parametrize("swimmer", SWIMMERS)
def test_contract_geometry_places_links_where_the_simulator_does(swimmer):
    # Rest angles (goldfish fins, alien arms, four_legged legs) are folded into the link frames.
    spec = load_swimmer(swimmer)
    geom = C.geometry_from_spec(spec)
    assert [l.radius for l in geom.links] == [l.radius for l in spec.links]
    sim = Simulation(spec, SimSettings(hydro="simplified", grid=16))
    rng = np.random.default_rng(2)
    for _ in range(3):
        angles = rng.uniform(np.array(spec.joint_lower), np.array(spec.joint_upper))
        sim.reset(position=(0.2, -0.1), heading=-1.1, joint_angles=angles)
        sim_pts = []
        for (x, y, t), link in zip(sim.link_poses(), spec.links):
            c, s = np.cos(t), np.sin(t)
            sim_pts += [(x + c * p[0] - s * p[1], y + s * p[0] + c * p[1]) for p in (link.a, link.b)]
        np.testing.assert_allclose(_contract_link_points(geom, (0.2, -0.1, -1.1), angles), sim_pts, atol=1e-9)
