"""The paper's arm as an adapter (hydroarm.paper): its flat parameters, and the
old spellings of the general API that still reach it with a DeprecationWarning."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import hydroarm
from conftest import Q0


def test_paper_arm_is_the_default_arm():
    assert hydroarm.paper.arm() == hydroarm.Arm() == hydroarm.Arm.preset("my-hoan-2019")
    assert hydroarm.paper.params(hydroarm.Arm()) == hydroarm.paper.DEFAULTS
    assert list(hydroarm.paper.DEFAULTS) == list(hydroarm.paper.PARAMETER_NAMES)
    assert hydroarm.paper.params(hydroarm.Arm.preset("compact-excavator")) is None


def test_flat_arm_keyword_warns_and_names_the_new_call():
    with pytest.warns(DeprecationWarning, match=r"use hydroarm\.paper\.arm\(l22=0\.42\)"):
        old = hydroarm.Arm(l22=0.42)
    new = hydroarm.paper.arm(l22=0.42)
    assert old == new and old.params == new.params and old.params["l22"] == 0.42
    np.testing.assert_array_equal(old.gravity(Q0), new.gravity(Q0))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        hydroarm.Arm()  # the paper's arm itself is not deprecated


def test_replace_warns_and_names_the_new_call():
    arm = hydroarm.Arm()
    with pytest.warns(DeprecationWarning, match=r"hydroarm\.paper\.replace\(arm, \*\*flat\)"):
        old = arm.replace(m3=0.0)
    assert old == hydroarm.paper.replace(arm, m3=0.0) == hydroarm.paper.arm(m3=0.0)
    assert old != arm


@pytest.mark.parametrize("name", ["PARAMETER_NAMES", "POINT_NAMES", "LIMIT_NAMES", "STROKE_LIMITS"])
def test_top_level_constants_warn_and_name_their_module(name):
    with pytest.warns(DeprecationWarning, match=rf"use hydroarm\.paper\.{name}"):
        old = getattr(hydroarm, name)
    assert old == getattr(hydroarm.paper, name)
    assert name not in hydroarm.__all__


def test_unknown_top_level_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="NO_SUCH_NAME"):
        hydroarm.NO_SUCH_NAME  # noqa: B018


def test_paper_constants():
    arm = hydroarm.Arm()
    assert hydroarm.paper.POINT_NAMES == arm.point_names
    assert hydroarm.paper.LIMIT_NAMES == arm.limit_names
    assert hydroarm.paper.STROKE_LIMITS == arm.stroke_limit_names
    assert hydroarm.paper.COORDINATES == arm.coordinate_names == ("theta1", "d4", "d7")
    assert hydroarm.paper.FORCE_PROFILE in hydroarm.FORCE_PROFILES
    assert hydroarm.paper.has_paper_coordinates(arm) and hydroarm.paper.is_paper_arm(arm)
    exc = hydroarm.Arm.preset("compact-excavator")
    assert not hydroarm.paper.has_paper_coordinates(exc) and not hydroarm.paper.is_paper_arm(exc)


def test_paper_force_profile_is_the_paper_forces():
    # The built-in profile equals the paper's forces given as a callable.
    arm = hydroarm.Arm()
    te = np.linspace(0.0, 0.2, 5)
    native = arm.simulate(Q0, np.zeros(3), 0.2, hydroarm.paper.FORCE_PROFILE, t_eval=te, end_stops=False)
    python = arm.simulate(Q0, np.zeros(3), 0.2, lambda t, q, qd: hydroarm.paper.forces(t), t_eval=te, end_stops=False)
    np.testing.assert_allclose(native.q, python.q, rtol=0, atol=1e-12)


def test_flat_text_and_files(tmp_path):
    arm = hydroarm.paper.arm(m7=3.5)
    assert hydroarm.Arm.from_toml(hydroarm.paper.to_toml(arm)) == arm
    assert hydroarm.Arm.from_json(hydroarm.paper.to_json(arm)).params == arm.params
    path = tmp_path / "flat.toml"
    hydroarm.paper.to_file(arm, path)
    assert hydroarm.Arm.from_file(path).params == arm.params
    exc = hydroarm.Arm.preset("compact-excavator")
    with pytest.raises(hydroarm.ParameterError, match="not the paper's flat parameters"):
        hydroarm.paper.to_toml(exc)
