import math

import pytest
import yaml

from swimkit.simulate import SwimmerConfigError, available_swimmers, load_swimmer
from swimkit.simulate.swimmer_config import parse_swimmer

THESIS_SHAPES = {"four_link", "five_link", "goldfish", "alien", "four_legged"}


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
