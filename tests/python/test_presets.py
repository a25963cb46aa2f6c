"""Presets and descriptions: loading, names, round trips through dicts,
files and pickles, equality and hashing, validation errors naming the field."""

from __future__ import annotations

import copy
import json
import pickle

import numpy as np
import pytest

import hydroarm
from conftest import arm_states, preset

EXPECTED = {
    # name: (n, K, slews, coordinate names, loop names, tool)
    "my-hoan-2019": (3, 2, True, ("theta1", "d4", "d7"), ("loop1", "loop2"), "E"),
    "compact-excavator": (
        4, 3, True, ("slew", "boom_cylinder", "stick_cylinder", "bucket_cylinder"),
        ("boom_cylinder", "stick_cylinder", "bucket_linkage"), "M",
    ),
    "patu-655-crane": (3, 2, True, ("slew", "lift_cylinder", "tilt_cylinder"), ("lift_cylinder", "tilt_linkage"), "tip"),
}  # fmt: skip


def test_preset_names():
    assert hydroarm.PRESETS == hydroarm.presets.PRESETS == ("my-hoan-2019", "compact-excavator", "patu-655-crane")
    assert set(EXPECTED) == set(hydroarm.PRESETS)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_each_preset_loads(name):
    a = hydroarm.Arm.preset(name)
    n, k, slews, coords, loops, tool = EXPECTED[name]
    assert a.name == name
    assert (a.n, a.links, a.slews) == (n, k, slews)
    assert a.coordinate_names == coords and a.loop_names == loops and a.tool_name == tool
    assert len(a.link_names) == len(a.cylinder_names) == k
    assert a.limit_names == a.stroke_limit_names + tuple(f"{lp}_dead_point" for lp in loops)
    assert len(a.stroke_limit_names) == 2 * n
    assert a.coordinate_limits.shape == (n, 2) and a.assembly_domain.shape == (k, 2)
    assert tool in a.point_names
    assert len(a.dependent_names) == sum(4 if "linkage" in link else 2 for link in a.description["links"])
    # shapes follow n
    q, qd, qdd = arm_states(a, 5)
    assert a.inverse_dynamics(q, qd, qdd).shape == (5, n)
    assert a.mass_matrix(q[0]).shape == (n, n)
    assert a.jacobian(q).shape == (5, 3, n)
    assert a.closure(q).shape == (5, len(a.dependent_names))
    assert a.transmission_angles(q).shape == (5, len(a.triangle_names))


def test_paper_preset_is_the_default_arm():
    a = hydroarm.Arm.preset("my-hoan-2019")
    assert a == hydroarm.Arm()
    assert a.params == hydroarm.Arm().params
    assert repr(a) == repr(hydroarm.Arm()) and a.summary().endswith("hydroarm.paper.arm()")
    # its stroke range reaches past loop 1's domain: validation warns
    assert len(a.warnings) == 1 and a.warnings[0].startswith("links[0].cylinder.stroke: ")
    assert preset("compact-excavator").warnings == [] and preset("patu-655-crane").params is None


def test_unknown_preset_lists_the_names():
    with pytest.raises(hydroarm.ParameterError, match="must be one of my-hoan-2019, compact-excavator, patu-655-crane") as info:
        hydroarm.Arm.preset("excavator")
    assert info.value.name == "preset" and info.value.value == '"excavator"'
    with pytest.raises(hydroarm.ParameterError, match="must be one of"):
        hydroarm.presets.text("excavator")


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_preset_text_is_the_preset(name):
    text = hydroarm.presets.text(name)
    assert f'name = "{name}"' in text
    assert hydroarm.Arm.from_toml(text) == hydroarm.Arm.preset(name)
    assert hydroarm.Arm.from_dict(hydroarm.presets.description(name)) == hydroarm.Arm.preset(name)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_description_round_trip(name):
    a = preset(name)
    d = a.description
    assert d["name"] == name and len(d["links"]) == a.links
    b = hydroarm.Arm.from_dict(d)
    assert b == a and b.description == d
    assert hash(b) == hash(a)
    # the description is a copy: changing it changes nothing
    d["links"][0]["mass"] = 1.0
    assert a.description != d and hydroarm.Arm.from_dict(a.description) == a
    # a changed description is another arm
    assert hydroarm.Arm.from_dict(d) != a
    # and it computes the same numbers
    q, qd, qdd = arm_states(a, 4)
    np.testing.assert_array_equal(b.inverse_dynamics(q, qd, qdd), a.inverse_dynamics(q, qd, qdd))


@pytest.mark.parametrize("name", sorted(EXPECTED))
@pytest.mark.parametrize("ext", ["toml", "json", "JSON"])
def test_file_round_trip(tmp_path, name, ext):
    a = preset(name)
    path = tmp_path / f"arm.{ext}"
    a.to_file(path)
    b = hydroarm.Arm.from_file(path)
    assert b == a and b.description == a.description
    assert hydroarm.Arm.from_file(str(path)) == a
    if ext == "toml":
        assert hydroarm.Arm.from_toml(a.to_toml()) == a
    else:
        assert hydroarm.Arm.from_json(a.to_json()) == a
        assert json.loads(path.read_text()).get("name", name) == name
    # the paper's arm also as its description
    a.to_file(tmp_path / f"desc.{ext}", as_description=True)
    assert hydroarm.Arm.from_file(tmp_path / f"desc.{ext}") == a


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_pickle_and_copy(name):
    a = preset(name)
    for b in (pickle.loads(pickle.dumps(a)), copy.copy(a), copy.deepcopy(a)):
        assert b == a and b is not a
        assert b.params == a.params and b.description == a.description
        q, qd, qdd = arm_states(a, 3)
        np.testing.assert_array_equal(b.inverse_dynamics(q, qd, qdd), a.inverse_dynamics(q, qd, qdd))
    # flat parameters survive a pickle
    flat = hydroarm.paper.arm(m3=0.0, loop2_mode="flipped")
    back = pickle.loads(pickle.dumps(flat))
    assert back == flat and back.params == flat.params


def test_equality_and_hash():
    exc, crane = preset("compact-excavator"), preset("patu-655-crane")
    assert exc != crane and exc != hydroarm.Arm() and exc != "compact-excavator"
    assert len({exc, hydroarm.Arm.preset("compact-excavator"), crane, hydroarm.Arm()}) == 3
    # an arm of flat parameters equals the arm of its description
    paper = hydroarm.paper.arm(m3=0.0)
    desc = hydroarm.Arm.from_dict(paper.description)
    assert desc == paper and desc.params == paper.params and hash(desc) == hash(paper)
    assert repr(exc) == (
        "<hydroarm.Arm 'compact-excavator': n = 4 (slew [rad], boom_cylinder [m], stick_cylinder [m], "
        f"bucket_cylinder [m]), tool {exc.tool_name}, hydraulics>"
    )


def test_summary_shows_coordinates_limits_tool_and_hydraulics():
    exc = preset("compact-excavator")
    lines = exc.summary().splitlines()
    assert lines[0] == f"hydroarm.Arm 'compact-excavator': n = 4, 3 links, tool point {exc.tool_name!r}"
    for line, name, unit, (lo, hi) in zip(lines[1:5], exc.coordinate_names, ("rad", "m", "m", "m"), exc.coordinate_limits):
        assert line.split() == [name, f"[{lo:.6g},", f"{hi:.6g}]", unit]
    relief = ", ".join(f"{c} {p * 1e-6:.4g} MPa" for c, p in zip(exc.cylinder_names, exc.relief_pressures))
    assert lines[5] == f"  hydraulics: yes (relief: {relief})" and len(lines) == 6
    from test_hydraulics import without_hydraulics

    bare = without_hydraulics(exc)
    assert bare.summary().splitlines()[-1] == "  hydraulics: no" and repr(bare).endswith(", no hydraulics>")


def test_params_only_for_flat_arms():
    exc = preset("compact-excavator")
    assert exc.params is None
    with pytest.raises(hydroarm.ParameterError, match="flat parameters"):
        hydroarm.paper.replace(exc, m3=0.0)
    with pytest.raises(hydroarm.ParameterError, match="not the paper's flat parameters"):
        hydroarm._native.paper_params_json(exc._native)
    # a description's text, whatever as_description says
    assert exc.to_json() == exc.to_json(as_description=True)
    assert hydroarm.Arm().with_payload(10.0).params is None


def test_description_errors_name_the_field():
    d = preset("compact-excavator").description
    bad = copy.deepcopy(d)
    bad["links"][1]["cylinder"]["from"] = "Z"
    with pytest.raises(hydroarm.ParameterError, match=r'links\[1\]\.cylinder\.from = "Z" is invalid') as info:
        hydroarm.Arm.from_dict(bad)
    assert info.value.name == "links[1].cylinder.from" and info.value.value == '"Z"'
    assert not isinstance(info.value, hydroarm.ParameterFileError)
    bad = copy.deepcopy(d)
    bad["links"][0]["mass"] = -1.0
    with pytest.raises(hydroarm.ParameterError, match=r"links\[0\]\.mass = -1 is invalid") as info:
        hydroarm.Arm.from_dict(bad)
    assert info.value.name == "links[0].mass"
    bad = copy.deepcopy(d)
    bad["links"][2]["linkage"]["rocker_length"] = float("nan")
    with pytest.raises(hydroarm.ParameterError, match=r"links\[2\]\.linkage\.rocker_length = nan is invalid: must be finite") as info:
        hydroarm.Arm.from_dict(bad)
    assert info.value.name == "links[2].linkage.rocker_length"
    bad = copy.deepcopy(d)
    bad["links"][0]["colour"] = "yellow"
    with pytest.raises(hydroarm.ParameterFileError, match="unknown field `colour`"):
        hydroarm.Arm.from_dict(bad)
    bad = copy.deepcopy(d)
    del bad["tool"]
    with pytest.raises(hydroarm.ParameterFileError, match="missing field `tool`"):
        hydroarm.Arm.from_dict(bad)
    with pytest.raises(TypeError, match="must be a dict"):
        hydroarm.Arm.from_dict([d])
    with pytest.raises(TypeError, match="set"):
        hydroarm.Arm.from_dict({**d, "name": {1, 2}})


def test_numpy_values_in_a_description():
    d = preset("patu-655-crane").description
    d["links"][0]["mass"] = np.float32(124.5)
    d["links"][0]["com"] = np.array(d["links"][0]["com"])
    d["g"] = np.int64(10)
    a = hydroarm.Arm.from_dict(d)
    assert a.description["g"] == 10.0 and a.description["links"][0]["mass"] == float(np.float32(124.5))


def test_flat_parameter_dict_is_accepted():
    assert hydroarm.Arm.from_dict({"m3": 0.0}) == hydroarm.paper.arm(m3=0.0)
    assert hydroarm.Arm.from_dict({"m3": 0.0}).params == hydroarm.paper.arm(m3=0.0).params


def test_fixed_base_arm_from_a_description():
    # The crane without its slew: a planar arm in the world's x–z plane, n = 2.
    d = preset("patu-655-crane").description
    del d["slew"]
    a = hydroarm.Arm.from_dict(d)
    assert (a.n, a.slews) == (2, False)
    assert a.coordinate_names == ("lift_cylinder", "tilt_cylinder")
    q = np.array([0.3, 0.4])
    np.testing.assert_allclose(a.fk(q), preset("patu-655-crane").fk([0.0, *q]), atol=1e-15)
    assert a.fk(q)[1] == 0.0
    with pytest.raises(hydroarm.ReachError) as info:
        a.ik([2.0, 0.5, 1.0])
    assert info.value.reason == "off_plane"
    s = a.ik(a.fk(q))
    assert np.min(np.linalg.norm(s - q, axis=1)) < 1e-9
