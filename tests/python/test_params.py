"""Parameters: defaults, overrides by name, files, validation errors."""

from __future__ import annotations

import json
import math
import pickle

import numpy as np
import pytest

import hydroarm
from conftest import Q0

PAPER = {
    "l1": 0.7, "l10": 0.4, "l11": 0.3, "l2": 0.6, "l21": 0.4, "l22": 0.4, "l23": 0.2,
    "l3": 0.4, "l4": 0.4, "l5": 1.2, "l51": 0.8, "l6": 0.4, "l7": 0.4,
    "m1": 80.0, "m2": 60.0, "m3": 20.0, "m4": 10.0, "m5": 50.0, "m6": 20.0, "m7": 10.0,
    "g": 9.81, "theta1_min": -5 * math.pi / 6, "theta1_max": 5 * math.pi / 6,
    "d4_min": 0.1, "d4_max": 0.4, "d7_min": 0.1, "d7_max": 0.4, "dead_point_margin": 0.01,
    "loop1_mode": "reference", "loop2_mode": "reference",
}  # fmt: skip


def test_defaults_are_the_paper():
    assert hydroarm.Arm().params == PAPER
    assert list(hydroarm.Arm().params) == list(hydroarm.paper.PARAMETER_NAMES)


def test_every_name_can_be_overridden():
    # Each name reaches its own field (the binding's field list matches the core's).
    for name, value in PAPER.items():
        if name in ("l1", "l10", "l11", "l2", "l21", "l23"):
            continue  # tied by l10 + l11 = l1, l23 + l21 = l2; tested below
        if isinstance(value, str):
            new = "flipped"
        elif name.endswith("_min") or name in ("d4_max", "d7_max"):
            # a stroke's upper limit may not pass the rod's length l4 (l7):
            # the rod would leave the barrel
            new = value - 0.01
        else:
            new = value * 1.01 if value else 0.5
        got = hydroarm.paper.arm(**{name: new}).params
        assert got[name] == new, name
        assert {k: v for k, v in got.items() if k != name} == {k: v for k, v in PAPER.items() if k != name}
    arm = hydroarm.paper.arm(l11=0.32, l10=0.38, l21=0.35, l23=0.25, l1=0.7, l2=0.6)
    assert arm.params["l11"] == 0.32 and arm.params["l23"] == 0.25


def test_overrides_change_results():
    arm = hydroarm.paper.arm(m3=0.0, g=9.80665)
    assert arm.params["m3"] == 0.0 and arm.params["g"] == 9.80665
    assert not np.allclose(arm.gravity(Q0), hydroarm.Arm().gravity(Q0))
    assert hydroarm.paper.arm(g=9.81) == hydroarm.Arm()
    assert arm != hydroarm.Arm()
    assert hydroarm.paper.replace(arm, m3=20.0, g=9.81) == hydroarm.Arm()


def test_integers_accepted():
    assert hydroarm.paper.arm(m3=0, g=10).params["g"] == 10.0


def test_flipped_mode():
    arm = hydroarm.paper.arm(loop1_mode="flipped")
    assert np.cos(arm.closure([0, 0.2, 0.2])[0]) < 0  # the boom points backwards


def test_unknown_name():
    with pytest.raises(hydroarm.ParameterError, match=r"unknown parameter 'l111'; did you mean 'l11'\?"):
        hydroarm.paper.arm(l111=0.3)
    with pytest.raises(hydroarm.ParameterError, match="unknown parameter 'mass'"):
        hydroarm.paper.arm(mass=3.0)
    with pytest.raises(hydroarm.ParameterError, match="unknown parameter"):
        hydroarm.paper.replace(hydroarm.Arm(), G=9.8)
    with pytest.raises(hydroarm.ParameterError, match="unknown parameter"):
        hydroarm._native.paper_arm(l111=0.3)  # the native layer checks too


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"l5": -1.0}, r"parameter l5 = -1 is invalid: must be > 0"),
        ({"m2": -1.0}, r"parameter m2 = -1 is invalid: must be >= 0"),
        ({"g": -9.81}, r"parameter g = -9.81 is invalid"),
        ({"l11": 0.32}, r"inconsistent: l10 \+ l11 = l1"),
        ({"l21": 0.3}, r"inconsistent: l23 \+ l21 = l2"),
        ({"d4_min": 0.5}, r"d4_min < d4_max"),
        ({"dead_point_margin": 1.5}, r"dead_point_margin = 1.5 is invalid"),
        ({"l3": float("nan")}, r"parameter l3 = NaN is invalid: must be finite"),
        ({"m5": float("inf")}, r"parameter m5 = inf is invalid: must be finite"),
        ({"loop1_mode": "upside-down"}, r"loop1_mode = \"upside-down\" is invalid"),
    ],
)
def test_bad_value(kwargs, match):
    with pytest.raises(hydroarm.ParameterError, match=match):
        hydroarm.paper.arm(**kwargs)


def test_bad_value_attributes():
    with pytest.raises(hydroarm.ParameterError) as info:
        hydroarm.paper.arm(l5=-1.0)
    assert info.value.name == "l5" and info.value.value == -1.0


@pytest.mark.parametrize("value", ["0.3", None, [0.3], True])
def test_bad_type(value):
    with pytest.raises(TypeError, match="parameter l11 must be a real number"):
        hydroarm.paper.arm(l11=value)
    with pytest.raises(TypeError, match="loop2_mode must be the string"):
        hydroarm.paper.arm(loop2_mode=1)


@pytest.mark.parametrize("ext", ["toml", "json", "TOML"])
def test_file_round_trip(tmp_path, ext):
    arm = hydroarm.paper.arm(m3=0.0, l11=0.32, l10=0.38, loop2_mode="flipped")
    path = tmp_path / f"arm.{ext}"
    arm.to_file(path)
    assert hydroarm.Arm.from_file(path) == arm
    assert hydroarm.Arm.from_file(str(path)) == arm


def test_text_round_trip():
    arm = hydroarm.paper.arm(m7=3.5)
    assert hydroarm.Arm.from_toml(arm.to_toml()) == arm
    assert hydroarm.Arm.from_json(arm.to_json()) == arm
    assert hydroarm.Arm.from_json(arm.to_json()).params == arm.params
    assert json.loads(arm.to_json())["m7"] == 3.5
    # as a description: m7 is cylinder 2's rod
    text = arm.to_json(as_description=True)
    assert json.loads(text)["links"][1]["cylinder"]["rod"]["mass"] == 3.5
    assert hydroarm.Arm.from_json(text) == arm and hydroarm.Arm.from_toml(arm.to_toml(as_description=True)) == arm
    assert arm.description["links"][1]["cylinder"]["rod"] == {"mass": 3.5, "length": 0.4}


def test_flat_parameter_text():
    # Flat parameter text (no `links`) is still read, and keeps its params.
    arm = hydroarm.Arm.from_toml("m7 = 3.5")
    assert arm == hydroarm.paper.arm(m7=3.5) and arm.params == hydroarm.paper.arm(m7=3.5).params
    assert hydroarm.Arm.from_json('{"m7": 3.5}').params["m7"] == 3.5


def test_saved_file_keeps_the_flat_parameters(tmp_path):
    # An arm of flat parameters is saved as a flat file (params kept); as a
    # description on request (an equal arm, whose flat parameters the paper
    # adapter recognises from the description).
    arm = hydroarm.paper.arm(m3=0.0)
    flat, desc = tmp_path / "flat.toml", tmp_path / "desc.toml"
    arm.to_file(flat)
    arm.to_file(desc, as_description=True)
    assert "[[links]]" not in flat.read_text() and "[[links]]" in desc.read_text()
    assert hydroarm.Arm.from_file(flat).params == arm.params
    back = hydroarm.Arm.from_file(desc)
    assert back == arm and back.params == arm.params


def test_partial_file_takes_paper_values(tmp_path):
    path = tmp_path / "arm.toml"
    path.write_text("m3 = 0.0\ng = 9.80665\n")
    assert hydroarm.Arm.from_file(path) == hydroarm.paper.arm(m3=0.0, g=9.80665)


@pytest.mark.parametrize(
    "name, text, match",
    [
        ("bad.toml", "m3 = [", "TOML"),
        ("bad.toml", 'm3 = "heavy"', "TOML"),
        ("bad.toml", "l111 = 0.3", "unknown field `l111`"),
        ("bad.json", '{"m3": 0.0,', "JSON"),
        ("bad.json", '{"mass": 1}', "unknown field `mass`"),
        ("arm.yaml", "m3: 0", "unknown file type"),
    ],
)
def test_malformed_file(tmp_path, name, text, match):
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(hydroarm.ParameterFileError, match=match) as info:
        hydroarm.Arm.from_file(path)
    assert name in str(info.value)


def test_file_with_invalid_value(tmp_path):
    path = tmp_path / "arm.json"
    path.write_text('{"l5": -1.0}')
    with pytest.raises(hydroarm.ParameterError, match="l5 = -1"):
        hydroarm.Arm.from_file(path)


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError):
        hydroarm.Arm.from_file(tmp_path / "nope.toml")


def test_save_with_unknown_extension(tmp_path):
    with pytest.raises(hydroarm.ParameterFileError, match="unknown file type"):
        hydroarm.Arm().to_file(tmp_path / "arm.txt")


def test_repr_pickle_hash():
    arm = hydroarm.paper.arm(m3=0.0)
    # the summary names the flat parameters that differ from the paper's
    assert arm.summary().endswith("the paper's flat parameters: hydroarm.paper.arm(m3=0.0)")
    assert hydroarm.Arm().summary().endswith("the paper's flat parameters: hydroarm.paper.arm()")
    assert pickle.loads(pickle.dumps(arm)) == arm
    assert hash(arm) == hash(hydroarm.paper.arm(m3=0.0))
    assert len({arm, hydroarm.paper.arm(m3=0.0), hydroarm.Arm()}) == 2


def test_params_is_a_copy():
    arm = hydroarm.Arm()
    p = arm.params
    p["m3"] = 99.0
    assert arm.params["m3"] == 20.0


def test_assembly_domain():
    assert hydroarm.Arm().assembly_domain.shape == (2, 2)
    (lo1, hi1), (lo2, hi2) = hydroarm.Arm().assembly_domain
    assert lo1 == pytest.approx(-0.3) and hi1 == pytest.approx(0.3)
    assert lo2 == pytest.approx(0.0) and hi2 == pytest.approx(0.8)
