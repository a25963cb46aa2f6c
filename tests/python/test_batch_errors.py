"""Batches with errors="nan": failing states come back as NaN rows with their
error class in ``status``, the others equal to one-by-one calls."""

from __future__ import annotations

import numpy as np
import pytest

import hydroarm
from test_batch import DICT_METHODS, METHODS, args_for


def grid():
    """States (N, 3) of the paper's arm on a grid over and past its strokes:
    d4 past 0.3 m leaves loop 1's assembly domain (ClosureError), d7 near 0
    is at loop 2's dead point (DeadPointError), the rest close."""
    d4 = np.linspace(0.08, 0.34, 7)
    d7 = np.array([1e-6, 0.15, 0.3])
    q = np.array([[0.3, a, b] for a in d4 for b in d7])
    qd = np.tile([0.1, 0.01, -0.02], (len(q), 1))
    qdd = np.tile([0.2, 0.05, 0.03], (len(q), 1))
    return q, qd, qdd


def one_by_one(f, args, i):
    """(result, error class name or "") of state i called alone."""
    try:
        return f(*[a[i] for a in args]), ""
    except hydroarm.HydroarmError as e:
        return None, type(e).__name__


@pytest.mark.parametrize("name", sorted(METHODS))
def test_nan_rows_are_the_states_that_raise(arm, name):
    args = args_for(METHODS[name], grid())
    f = getattr(arm, name)
    values, status = f(*args, errors="nan")
    assert status.shape == (len(args[0]),) and values.shape[0] == len(args[0])
    kinds = set()
    for i in range(len(args[0])):
        one, err = one_by_one(f, args, i)
        assert status[i] == err, (i, status[i], err)
        kinds.add(err)
        if err:
            assert np.all(np.isnan(values[i]))
        else:
            np.testing.assert_array_equal(np.asarray(one), values[i])
    # the grid has rows that close and rows that fail, of more than one kind
    # for the methods that need the loops closed (all of these do)
    assert "" in kinds and len(kinds) >= 2, kinds
    # errors="raise" (the default) raises the lowest failing state's error
    first = int(np.flatnonzero(status != "")[0])
    with pytest.raises(hydroarm.HydroarmError, match=rf"^state {first}:") as info:
        f(*args)
    assert type(info.value).__name__ == status[first] and info.value.index == first


@pytest.mark.parametrize("name", sorted(DICT_METHODS))
def test_nan_rows_of_dict_methods(arm, name):
    args = args_for(DICT_METHODS[name], grid())
    f = getattr(arm, name)
    values, status = f(*args, errors="nan")
    for i in range(len(args[0])):
        one, err = one_by_one(f, args, i)
        assert status[i] == err
        for k in values:
            if err:
                assert np.all(np.isnan(values[k][i]))
            else:
                np.testing.assert_array_equal(one[k], values[k][i])


def test_one_state_with_nan():
    arm = hydroarm.Arm()
    good, bad = [0.0, 0.2, 0.2], [0.0, 0.5, 0.2]
    z, status = arm.closure(good, errors="nan")
    np.testing.assert_array_equal(z, arm.closure(good))
    assert status == ""
    z, status = arm.closure(bad, errors="nan")
    assert z.shape == (4,) and np.all(np.isnan(z)) and status == "ClosureError"
    pitch, status = arm.tool_pitch(bad, errors="nan")
    assert np.isnan(pitch) and status == "ClosureError"


def test_ik_with_nan_and_status_names():
    arm = hydroarm.Arm()
    q = np.array([[0.2, 0.15, 0.2], [0.1, 0.25, 0.3]])
    targets = np.vstack([arm.fk(q), [[5.0, 0.0, 0.0]]])  # the last is out of reach
    sols, status = arm.ik(targets, errors="nan")
    assert list(status) == ["", "", "ReachError"]
    assert sols[2].shape == (0, 3)
    for i in range(2):
        np.testing.assert_array_equal(sols[i], arm.ik(targets[i]))
    near, status = arm.ik_near(targets, q[0], errors="nan")
    np.testing.assert_array_equal(near[:2], arm.ik_near(targets[:2], q[0]))
    assert np.all(np.isnan(near[2])) and status[2] == "ReachError"
    # every status is "" or the name of an exception class of the package
    assert set(hydroarm._native.ERROR_CLASSES) - {""} <= set(hydroarm.errors.__all__)


def test_hydraulics_with_nan():
    arm = hydroarm.Arm()
    q, qd, qdd = grid()
    h, status = arm.hydraulic_inverse_dynamics(q, qd, qdd, errors="nan")
    for i in range(len(q)):
        try:
            one = arm.hydraulic_inverse_dynamics(q[i], qd[i], qdd[i])
        except hydroarm.HydroarmError as e:
            assert status[i] == type(e).__name__
            assert np.isnan(h["pump_power"][i]) and np.all(np.isnan(h["p_a"][i]))
            assert list(h["loaded_chamber"][i]) == ["", ""] and not h["over_relief"][i].any()
            continue
        assert status[i] == ""
        for k in one:
            np.testing.assert_array_equal(one[k], h[k][i])
    # relief, made an error by on_relief="raise", is a status of its own
    heavy = hydroarm.paper.arm(m5=5000.0)
    q1 = np.array([[0.0, 0.2, 0.2], [0.0, 0.5, 0.2]])
    _, status = heavy.hydraulic_inverse_dynamics(q1, np.zeros((2, 3)), np.zeros((2, 3)), "raise", errors="nan")
    assert list(status) == ["ReliefError", "ClosureError"]


def test_unknown_errors_value():
    with pytest.raises(hydroarm.OptionError, match=r"errors must be 'raise' or 'nan', got \"ignore\""):
        hydroarm.Arm().fk([0.0, 0.2, 0.2], errors="ignore")
    assert hydroarm.ERRORS == ("raise", "nan")


def test_large_batch_with_nan_matches_serial_split():
    # Large enough to be split over threads: the codes follow their rows.
    arm = hydroarm.Arm()
    rng = np.random.default_rng(3)
    n = 20000
    q = np.column_stack([rng.uniform(-1, 1, n), rng.uniform(0.05, 0.35, n), rng.uniform(0.0, 0.4, n)])
    z, status = arm.closure(q, errors="nan")
    bad = status != ""
    assert 0 < bad.sum() < n
    np.testing.assert_array_equal(z[~bad], arm.closure(q[~bad]))
    assert np.all(np.isnan(z[bad]))
    for i in np.flatnonzero(bad)[:20]:
        with pytest.raises(hydroarm.HydroarmError) as info:
            arm.closure(q[i])
        assert type(info.value).__name__ == status[i]
