import math
import time

import pytest
import yaml

from swimkit.simulate import SwimmerConfigError, available_swimmers, load_swimmer
from swimkit.simulate.swimmer_config import parse_swimmer

THESIS_SHAPES = {"four_link", "five_link", "goldfish", "alien", "four_legged", "four_legged_rigid"}


def test_all_thesis_shapes_ship_and_load():
    assert THESIS_SHAPES <= set(available_swimmers())
    for name in THESIS_SHAPES:
        spec = load_swimmer(name)
        assert spec.num_joints >= 3
        assert spec.total_length > 0.3
        spec.to_core()  # the C++ core accepts it


def test_gait_priors_name_real_joints():
    alien = load_swimmer("alien")
    assert ["elbow_left", "elbow_right"] in alien.gait_priors["mirror"]
    legged = load_swimmer("four_legged")
    assert legged.gait_priors["sync"], "the lower legs move in sync (thesis §4.2)"
    for spec in (alien, legged):
        for group in spec.gait_priors.get("mirror", []) + spec.gait_priors.get("sync", []):
            assert set(group) <= set(spec.joint_names)


def _base():
    return yaml.safe_load(open(load_swimmer("four_link").source))


@pytest.mark.parametrize(
    "mutate, field",
    [
        (lambda d: d.update(colour="red"), "colour"),
        (lambda d: d["links"][1].update(wings=2), "links[1].wings"),
        (lambda d: d["joints"][0].pop("kp"), "joints[0].kp"),
        (lambda d: d["links"][2]["capsule"].update(radius=-0.1), "links[2].capsule.radius"),
        (lambda d: d["links"][0].update(density=0.0), "links[0].density"),
        (lambda d: d["joints"][1].update(parent="nowhere"), "joints[1].parent"),
        (lambda d: d["joints"][2].update(limits=[0.5, -0.5]), "joints[2].limits"),
        (lambda d: d.update(gait_priors={"mirror": [["j1", "jx"]]}), "gait_priors.mirror[0]"),
    ],
)
def test_bad_configs_name_file_and_field(mutate, field):
    data = _base()
    mutate(data)
    with pytest.raises(SwimmerConfigError) as err:
        parse_swimmer(data, "configs/swimmers/broken.yaml")
    assert "configs/swimmers/broken.yaml" in str(err.value)
    assert field in str(err.value)


def test_unknown_swimmer_lists_shipped_ones():
    with pytest.raises(SwimmerConfigError, match="five_link"):
        load_swimmer("sea_cucumber")


def test_body_mass_follows_geometry_and_density():
    from swimkit.simulate import Simulation

    spec = load_swimmer("five_link")
    sim = Simulation(spec, hydro="simplified")
    expected = sum(l.density * (2 * l.radius * l.length + math.pi * l.radius**2) for l in spec.links)
    assert sim.core.total_mass == pytest.approx(expected, rel=1e-9)


# -- bounds ------------------------------------------------------------------------------------

from pathlib import Path  # noqa: E402

from swimkit.simulate import swimmer_config as sc  # noqa: E402

# Where each numeric field sits in four_link.yaml (a list index picks a point's coordinate).
_FIELD_AT = {
    "density": ("density",),
    "links[i].capsule.from": ("links", 1, "capsule", "from", 0),
    "links[i].capsule.to": ("links", 1, "capsule", "to", 1),
    "links[i].capsule.radius": ("links", 2, "capsule", "radius"),
    "links[i].density": ("links", 0, "density"),
    "joints[i].anchor": ("joints", 1, "anchor", 1),
    "joints[i].rest_angle": ("joints", 0, "rest_angle"),
    "joints[i].limits": ("joints", 2, "limits", 0),
    "joints[i].torque_limit": ("joints", 1, "torque_limit"),
    "joints[i].kp": ("joints", 0, "kp"),
    "joints[i].kd": ("joints", 2, "kd"),
}


def _set(data, path, value):
    for k in path[:-1]:
        data = data[k]
    data[path[-1]] = value


def _where(path):
    out = ""
    for k in path:
        out += f"[{k}]" if isinstance(k, int) else (f".{k}" if out else k)
    return out


def test_every_numeric_field_has_a_range_and_a_rule_for_zero_and_negative():
    numeric = [f for f in sc.FIELDS.values() if f.low is not None]
    assert set(_FIELD_AT) == {f.path for f in numeric}
    for f in numeric:
        assert f.low < f.high and f.unit and f.zero and f.meaning, f


@pytest.mark.parametrize("key", sorted(_FIELD_AT))
@pytest.mark.parametrize("value", [0, -1, 1e300, -1e300, float("nan"), 1e-300, "0.5", True])
def test_numbers_outside_their_range_name_file_field_and_range(key, value):
    f = sc.FIELDS[key]
    data = _base()
    _set(data, _FIELD_AT[key], value)
    inside = isinstance(value, (int, float)) and not isinstance(value, bool) and f.low <= value <= f.high
    if inside:  # 0 and tiny coordinates, angles, kp and kd: allowed by the rule, and they load
        spec = parse_swimmer(data, "configs/swimmers/edited.yaml")
        assert spec.num_joints == 3
        return
    with pytest.raises(SwimmerConfigError) as err:
        parse_swimmer(data, "configs/swimmers/edited.yaml")
    msg = str(err.value)
    assert msg.startswith(f"configs/swimmers/edited.yaml: {_where(_FIELD_AT[key])}: "), msg
    if isinstance(value, float) and math.isfinite(value) or (isinstance(value, int) and not isinstance(value, bool)):
        assert f"allowed range [{sc._fmt(f.low)}, {sc._fmt(f.high)}] {f.unit}" in msg
    else:
        assert "expected a finite number" in msg


def test_plain_exponent_numbers_are_numbers_and_quoted_ones_text(tmp_path):
    text = Path(load_swimmer("five_link").source).read_text()
    p = tmp_path / "e.yaml"
    p.write_text(text.replace("radius: 0.04}}\n  - {name: body1", "radius: 4e-2}}\n  - {name: body1", 1))
    assert load_swimmer(p).links[0].radius == 0.04
    p.write_text(text.replace("radius: 0.04}}\n  - {name: body1", "radius: '4e-2'}}\n  - {name: body1", 1))
    with pytest.raises(SwimmerConfigError, match=r"links\[0\]\.capsule\.radius: expected a finite number"):
        load_swimmer(p)


@pytest.mark.parametrize("factor, field, words", [
    (20.0, "links", "length at rest is 21.6 m; allowed 0.02 to 10 m"),
    (0.01, "links", "length at rest is 0.0108 m"),
])
def test_whole_body_length_bounds(factor, field, words):
    data = _base()
    for link in data["links"]:
        cap = link["capsule"]
        cap.update({"from": [x * factor for x in cap["from"]], "to": [x * factor for x in cap["to"]],
                    "radius": cap["radius"] * factor})
    for j in data["joints"]:
        j["anchor"] = [x * factor for x in j["anchor"]]
    with pytest.raises(SwimmerConfigError) as err:
        parse_swimmer(data, "big.yaml")
    assert str(err.value).startswith(f"big.yaml: {field}: ") and words in str(err.value)


def test_a_body_the_fluid_window_cannot_hold_is_rejected():
    data = _base()
    data["joints"][2]["anchor"] = [-0.25, 2.0]  # the tail hangs 2 m to the side of a 1 m swimmer
    data["joints"][2]["rest_angle"] = 1.5
    with pytest.raises(SwimmerConfigError, match=r"big.yaml: joints: at rest the body reaches .* fluid window"):
        parse_swimmer(data, "big.yaml")


def test_a_limb_drawn_across_the_body_is_rejected_and_the_shipped_limbs_splay_out():
    # The shipped four_legged and alien once had every limb half a turn off: a leg anchored on the left
    # reached across and through the body to the right, and the open-loop strokes swam backward.
    data = yaml.safe_load((Path(sc.config_dir()) / "four_legged.yaml").read_text())
    parse_swimmer(data, "legs.yaml")
    data["joints"][0]["rest_angle"] = 2.0  # front_left_hip, as shipped before the fix
    with pytest.raises(SwimmerConfigError, match=r"legs.yaml: joints\[0\]\.rest_angle: front_left_hip: at rest its limb's "
                                                 r"link front_left_upper reaches y = -0\.09.* across the root's midline"):
        parse_swimmer(data, "legs.yaml")
    for name in ("four_legged", "alien"):
        spec = load_swimmer(name)
        poses = dict(zip(spec.link_names, sc.rest_link_poses(spec)))
        for j in spec.joints:
            if j.parent == spec.links[0].name and j.anchor[1] != 0:
                link = next(l for l in spec.links if l.name == j.child)
                tip = sc._apply(poses[j.child], link.b)
                assert math.copysign(1, tip[1]) == math.copysign(1, j.anchor[1]) and abs(tip[1]) > abs(j.anchor[1]), \
                    (name, j.name, tip)


def test_link_count_names_and_priors_are_limited():
    data = _base()
    data["links"] += [dict(data["links"][-1], name=f"x{i}") for i in range(61)]
    with pytest.raises(SwimmerConfigError, match=r"b.yaml: links: 65 links: allowed 2 to 64"):
        parse_swimmer(data, "b.yaml")
    data = _base()
    data["links"][1]["name"] = "body,1"  # would break the exported model's link list
    with pytest.raises(SwimmerConfigError, match=r"b.yaml: links\[1\]\.name: expected a name"):
        parse_swimmer(data, "b.yaml")
    data = _base()
    data["gait_priors"] = {"mirror": [["j1", "j1"]]}
    with pytest.raises(SwimmerConfigError, match=r"gait_priors\.mirror\[0\]: a joint is named twice"):
        parse_swimmer(data, "b.yaml")


def test_reference_page_lists_every_field_from_the_schema():
    doc = Path(__file__).resolve().parents[2] / "docs" / "swimmer_config.md"
    text = doc.read_text()
    assert sc.reference_table() in text, "docs/swimmer_config.md: paste swimmer_config.reference_table() again"
    assert len(text.encode()) <= 12 * 1024


# -- files -------------------------------------------------------------------------------------

_FIVE = (Path(__file__).resolve().parents[2] / "configs" / "swimmers" / "five_link.yaml").read_bytes()


@pytest.mark.parametrize("content, words", [
    (b"name: x\n" + bytes(range(120, 140)) * 10, "not UTF-8 text (byte 0x80 at offset 16)"),
    (b"a: " + b"[" * 500 + b"]" * 500, "nested deeper than 16 levels"),
    (b"a: " + b"[" * 30000 + b"]" * 30000, "not valid YAML"),  # libyaml's own limit (1000) comes first
    (b"a: " + b"{a: " * 5000 + b"}" * 5000, "nested deeper than 16 levels"),
    (b"a: " + b"[" * 200000 + b"]" * 200000, "400003 bytes; a swimmer config may have at most 65536"),
    (b"links: &l [1]\njoints: *l\n", "anchors and aliases are not supported"),
    (b"name: a\nname: b\n", "line 2: duplicate key 'name'"),
    (b"name: a\n---\nname: b\n", "more than one YAML document"),
    (b"name: !!python/object:os.system x\n", "unsupported tag"),
    (b"density: " + b"9" * 5000 + b"\n", "cannot read"),
    (b"name: [unclosed\n", "not valid YAML"),
    (b"\x00\x01binary", "not valid YAML"),
])
def test_file_level_failures_are_config_errors_naming_the_file(tmp_path, content, words):
    p = tmp_path / "bad.yaml"
    p.write_bytes(content)
    with pytest.raises(SwimmerConfigError) as err:
        load_swimmer(p)
    assert str(err.value).startswith(f"{p}: (file): ") and words in str(err.value), str(err.value)


def test_a_200000_link_file_is_refused_before_parsing(tmp_path):
    p = tmp_path / "huge.yaml"
    link = "  - {name: l%d, capsule: {from: [0.0, 0.0], to: [-0.2, 0.0], radius: 0.04}}\n"
    p.write_text("name: huge\nlinks:\n" + "".join(link % i for i in range(200000)))
    t0 = time.perf_counter()
    with pytest.raises(SwimmerConfigError, match="bytes; a swimmer config may have at most"):
        load_swimmer(p)
    assert time.perf_counter() - t0 < 0.1


def _worst_files():
    """Files just under the size cap that make the reader do the most work per byte."""
    cap = sc.MAX_FILE_BYTES - 100
    link = "  - {name: l%d, capsule: {from: [0.0, 0.0], to: [-0.2, 0.0], radius: 0.04}}\n"
    many_links = "name: many\nlinks:\n" + "".join(link % i for i in range(2000))
    return {
        "numbers": "a: [" + ", ".join(["1.5"] * (cap // 5)) + "]\n",
        "links": many_links[:many_links.rfind("\n", 0, cap) + 1],
        "short_items": "- " + "\n- ".join(["x"] * (cap // 4)) + "\n",
        "nested": "a: [" + ", ".join(["[[[[[[[[[[[[1]]]]]]]]]]]]"] * (cap // 28)) + "]\n",
        "long_text": "name: a\ndescription: '" + "x" * (cap - 40) + "'\n",
        "keys": "".join(f"k{i}: 1\n" for i in range(cap // 9)),
    }


@pytest.mark.parametrize("kind", sorted(_worst_files()))
def test_loading_any_file_up_to_the_cap_takes_under_a_second_and_100_mb(tmp_path, kind):
    import tracemalloc

    text = _worst_files()[kind]
    assert len(text.encode()) <= sc.MAX_FILE_BYTES
    p = tmp_path / f"{kind}.yaml"
    p.write_text(text)
    t0 = time.perf_counter()
    with pytest.raises(SwimmerConfigError):
        load_swimmer(p)
    assert time.perf_counter() - t0 < 1.0
    tracemalloc.start()
    try:
        with pytest.raises(SwimmerConfigError):
            load_swimmer(p)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 100e6


def test_limb_roots_name_each_joints_chain_and_depth():
    legs = load_swimmer("four_legged")      # hip, knee per front leg; the spine; back hip, knee per leg; the tail
    # the rear half hangs on the spine, so the back legs and the tail are the spine's chain, one deeper
    assert sc.limb_roots(legs) == [(0, 0), (0, 1), (2, 0), (2, 1), (4, 0), (4, 1), (4, 2), (4, 1), (4, 2), (4, 1)]
    chain = load_swimmer("five_link")       # one chain down the body
    assert sc.limb_roots(chain) == [(0, d) for d in range(len(chain.joints))]


def _split_body(order):
    """A body in two halves joined at the middle, one leg on each half; ``order`` lists the joints."""
    def cap(name, a, b, r):
        return {"name": name, "capsule": {"from": a, "to": b, "radius": r}}

    def hinge(name, parent, child, anchor):
        return {"name": name, "parent": parent, "child": child, "anchor": anchor, "limits": [-0.8, 0.8],
                "torque_limit": 60.0, "kp": 60.0, "kd": 3.0}

    joints = {"spine": hinge("spine", "front", "rear", [0.0, 0.0]),
              "rear_hip": hinge("rear_hip", "rear", "rear_leg", [-0.14, 0.07]),
              "front_hip": hinge("front_hip", "front", "front_leg", [0.14, 0.07])}
    return {"name": "split", "density": 1000.0,
            "links": [cap("front", [0.2, 0.0], [0.0, 0.0], 0.07), cap("rear", [0.0, 0.0], [-0.2, 0.0], 0.07),
                      cap("rear_leg", [0.0, 0.0], [-0.18, 0.0], 0.03), cap("front_leg", [0.0, 0.0], [-0.18, 0.0], 0.03)],
            "joints": [joints[n] for n in order]}


def test_joints_must_come_depth_first_in_the_checker_and_in_the_core():
    """The body solver numbers a joint's descendants right after it; a parent-first but not depth-first list
    (a branch resumed after another began) used to fail on a misleading "mass matrix" message."""
    from swimkit import _sim
    from swimkit.simulate import Simulation
    from swimkit.simulate.simulation import SimSettings

    good = parse_swimmer(_split_body(["spine", "rear_hip", "front_hip"]), "split.yaml")
    sim = Simulation(good, hydro="simplified")
    assert sim.core.total_mass == pytest.approx(sum(l.density * (2 * l.radius * l.length + math.pi * l.radius**2)
                                                    for l in good.links), rel=1e-9)
    parse_swimmer(_split_body(["front_hip", "spine", "rear_hip"]), "split.yaml")   # also depth-first
    with pytest.raises(SwimmerConfigError, match=r"split.yaml.*joints\[2\]\.parent.*'rear'.*depth-first"):
        parse_swimmer(_split_body(["spine", "front_hip", "rear_hip"]), "split.yaml")
    # The core refuses the same order on its own (a spec can reach it without the file checker).
    index = {n: i for i, n in enumerate(good.link_names)}
    rows = {j.name: (j.name, index[j.parent], index[j.child], *j.anchor, j.rest_angle, j.lower, j.upper,
                     j.torque_limit, j.kp, j.kd) for j in good.joints}
    links = [(l.name, *l.a, *l.b, l.radius, l.density) for l in good.links]
    bad = _sim.SwimmerSpec(links, [rows["spine"], rows["front_hip"], rows["rear_hip"]])
    with pytest.raises(ValueError, match="joint 'rear_hip' hangs on link 'rear'.*depth-first"):
        _sim.Simulation(bad, SimSettings().to_core(good))
