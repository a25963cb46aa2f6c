"""Simulation options: one source, the core's option structs. An option left
None takes the core's default; the defaults the docstrings state are the core's."""

from __future__ import annotations

import re

import numpy as np
import pytest

import hydroarm
from conftest import Q0

QD0 = np.zeros(3)


def test_force_driven_defaults_are_the_core_and_the_docs():
    d = hydroarm.simulation.defaults()
    assert d == hydroarm._native.sim_defaults()
    # what Arm.simulate's docstring says the core's defaults are
    assert (d["rtol"], d["atol"], d["max_steps"]) == (1e-8, 1e-10, 100_000)
    assert (d["max_step"], d["min_step"], d["first_step"], d["fixed_step"]) == (np.inf, 0.0, None, None)
    assert d["end_stops"] is True and d["method"] == "RK45"
    doc = hydroarm.Arm.simulate.__doc__
    for text in ("default 1e-8", "default 1e-10", "default 100 000", "``\"RK45\"`` (the core's default)"):
        assert text in re.sub(r"\s+", " ", doc), text


def test_valve_driven_defaults_are_the_core_and_the_docs():
    d = hydroarm.simulation.defaults(valves=True)
    assert d == hydroarm._native.valve_sim_defaults()
    assert d["rtol"] == 1e-6 and d["atol"] == {"q": 1e-9, "p": 1e-2, "e": 1e-6}
    assert d["max_steps"] == 1_000_000 and d["max_step"] == np.inf and d["method"] == "RK45"
    doc = re.sub(r"\s+", " ", hydroarm.Arm.simulate.__doc__)
    for text in ("or 1e-6 (valve-driven)", "default 1e-9", "default 1e-2", "default 1e-6", "or 1 000 000 (valve-driven)"):
        assert text in doc, text


def test_none_is_the_default_and_the_default_is_none():
    # A run with every option None equals one with the core's defaults given.
    arm = hydroarm.Arm()
    d = hydroarm.simulation.defaults()
    given = {k: v for k, v in d.items() if v is not None}
    a = arm.simulate(Q0, QD0, 0.3, "paper")
    b = arm.simulate(Q0, QD0, 0.3, "paper", **given)
    np.testing.assert_array_equal(a.t, b.t)
    np.testing.assert_array_equal(a.q, b.q)
    assert a.nfev == b.nfev
    # and a different value changes the run
    c = arm.simulate(Q0, QD0, 0.3, "paper", rtol=1e-6)
    assert c.nfev < a.nfev


def test_valve_none_is_the_default():
    exc = hydroarm.Arm.preset("compact-excavator")
    q0 = np.r_[0.0, np.mean(exc.coordinate_limits[1:], axis=1)]
    d = hydroarm.simulation.defaults(valves=True)
    spool = np.array([0.2, -0.1, 0.0])
    a = exc.simulate(q0, np.zeros(4), 0.02, valves=spool)
    b = exc.simulate(q0, np.zeros(4), 0.02, valves=spool, **d)
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(a.p_a, b.p_a)
    assert a.end_stops is True and a.end_stop_forces is not None


def test_option_types_are_checked_by_name():
    arm = hydroarm.Arm()
    with pytest.raises(TypeError, match="rtol must be a number, got str"):
        arm.simulate(Q0, QD0, 0.1, "paper", rtol="tight")
    with pytest.raises(hydroarm.OptionError, match="max_steps = -3 is invalid"):
        arm.simulate(Q0, QD0, 0.1, "paper", max_steps=-3)
    with pytest.raises(TypeError, match="terminal must be"):
        arm.simulate(Q0, QD0, 0.1, "paper", terminal=3)
