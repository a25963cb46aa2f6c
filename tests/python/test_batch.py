"""Batches on the paper's arm: equal to one-by-one calls, broadcasting,
threads, error index, memory. (The general arms: test_general.py.)"""

from __future__ import annotations

import numpy as np
import pytest

import hydroarm
from conftest import random_states

# name → number of (N, 3) arguments
METHODS = {
    "closure": 1,
    "transmission_angles": 1,
    "fk": 1,
    "tool_pitch": 1,
    "pose": 1,
    "jacobian": 1,
    "jacobian_dot": 2,
    "ee_velocity": 2,
    "ee_acceleration": 3,
    "inverse_dynamics": 3,
    "forward_dynamics": 3,
    "constraint_forces": 3,
    "mass_matrix": 1,
    "coriolis": 2,
    "gravity": 1,
}
DICT_METHODS = {"points": 1, "pin_forces": 3, "energy": 2}


def args_for(n_args, states):
    q, qd, qdd = states
    return [q, qd, qdd * 1000][:n_args]  # third argument: accelerations or forces


@pytest.mark.parametrize("name", sorted(METHODS))
def test_batch_equals_one_by_one(arm, states, name):
    args = args_for(METHODS[name], states)
    f = getattr(arm, name)
    batch = f(*args)
    assert batch.shape[0] == len(args[0])
    for i in range(len(args[0])):
        one = np.asarray(f(*[a[i] for a in args]))
        assert one.shape == batch.shape[1:]
        np.testing.assert_array_equal(one, batch[i])


@pytest.mark.parametrize("name", sorted(DICT_METHODS))
def test_dict_batch_equals_one_by_one(arm, states, name):
    args = args_for(DICT_METHODS[name], states)
    f = getattr(arm, name)
    batch = f(*args)
    for i in range(len(args[0])):
        one = f(*[a[i] for a in args])
        assert set(one) == set(batch)
        for k in one:
            np.testing.assert_array_equal(one[k], batch[k][i])


def test_single_state_broadcasts_against_batch(arm, states):
    q, qd, _ = states
    qd0 = qd[3]
    np.testing.assert_array_equal(arm.ee_velocity(q, qd0), arm.ee_velocity(q, np.tile(qd0, (len(q), 1))))
    np.testing.assert_array_equal(arm.ee_velocity(q[3], qd), arm.ee_velocity(np.tile(q[3], (len(q), 1)), qd))
    # a batch of one is used for every row, as numpy broadcasts it
    np.testing.assert_array_equal(arm.ee_velocity(q, qd[3:4]), arm.ee_velocity(q, qd0))


def test_lists_and_ints_are_accepted(arm):
    np.testing.assert_array_equal(arm.fk([0, 0.1, 0.1]), arm.fk(np.array([0.0, 0.1, 0.1])))
    np.testing.assert_array_equal(arm.closure(np.array([[0, 0, 0]], dtype=np.int32))[0], arm.closure([0.0, 0.0, 0.0]))
    # non-contiguous and float32 input is converted
    q = random_states(8)[0]
    wide = np.zeros((8, 6))
    wide[:, ::2] = q
    np.testing.assert_array_equal(arm.fk(wide[:, ::2]), arm.fk(q))
    np.testing.assert_allclose(arm.fk(q.astype(np.float32)), arm.fk(q.astype(np.float32).astype(float)))


def test_empty_batch(arm):
    assert arm.fk(np.zeros((0, 3))).shape == (0, 3)
    assert arm.tool_pitch(np.zeros((0, 3))).shape == (0,)
    assert arm.pose(np.zeros((0, 3))).shape == (0, 4, 4)
    assert arm.points(np.zeros((0, 3)))["E"].shape == (0, 3)
    assert arm.ik(np.zeros((0, 3))) == []
    assert arm.inverse_dynamics(np.zeros((0, 3)), [0, 0, 0], [0, 0, 0]).shape == (0, 3)


def test_large_batch_uses_threads_and_matches_serial(arm):
    # Large enough to be split over threads; rows compared with small batches.
    n = 40_000
    q, qd, qdd = random_states(n, seed=3)
    tau = arm.inverse_dynamics(q, qd, qdd)
    for lo in (0, n // 2 - 3, n - 7):
        np.testing.assert_array_equal(tau[lo : lo + 7], arm.inverse_dynamics(q[lo : lo + 7], qd[lo : lo + 7], qdd[lo : lo + 7]))


@pytest.mark.parametrize("n", [10, 40_000])
def test_batch_error_names_lowest_failing_index(arm, n):
    q = random_states(n, seed=5)[0]
    bad = [n - 2, n // 2 + 1, n // 3]  # in different threads' chunks for the large batch
    for i in bad:
        q[i, 1] = 0.5  # loop 1 cannot close
    with pytest.raises(hydroarm.ClosureError) as info:
        arm.fk(q)
    first = min(bad)
    assert info.value.index == first
    assert str(info.value).startswith(f"state {first}: ")
    assert "d4 = 0.5" in str(info.value)


def test_single_state_error_has_no_index(arm):
    with pytest.raises(hydroarm.ClosureError) as info:
        arm.fk([0, 0.5, 0.1])
    assert info.value.index is None
    assert not str(info.value).startswith("state")


def test_paper_inputs_vectorised():
    t = np.linspace(0, 10, 11)
    q, qd, qdd = hydroarm.paper.fk_inputs(t)
    for i, ti in enumerate(t):
        q1, qd1, qdd1 = hydroarm.paper.fk_inputs(ti)
        assert q1.shape == (3,)
        np.testing.assert_array_equal(q[i], q1)
        np.testing.assert_array_equal(qd[i], qd1)
        np.testing.assert_array_equal(hydroarm.paper.forces(t)[i], hydroarm.paper.forces(ti))
        np.testing.assert_array_equal(hydroarm.paper.ik_path(t)[i], hydroarm.paper.ik_path(ti))
    np.testing.assert_allclose(hydroarm.paper.forces(2.0), [1.5 * np.sin(4.0), 50 * 22, 30 * 18])
    q0, qd0 = hydroarm.paper.fd_initial_state()
    np.testing.assert_array_equal(q0, [0, 0.1, 0.1])
    np.testing.assert_array_equal(qd0, [0, 0, 0])
    assert hydroarm.paper.T_END == 10.0


def test_batch_holds_no_memory_beyond_its_output(arm):
    # float64 C-contiguous input is borrowed, not copied; the result is the
    # only new array (numpy reports its buffers to tracemalloc).
    import tracemalloc

    n = 200_000
    q, qd, qdd = random_states(n, seed=11)
    out_bytes = n * 3 * 8
    tracemalloc.start()
    try:
        base = tracemalloc.get_traced_memory()[0]
        tracemalloc.reset_peak()
        tau = arm.inverse_dynamics(q, qd, qdd)
        peak = tracemalloc.get_traced_memory()[1] - base
    finally:
        tracemalloc.stop()
    assert tau.nbytes == out_bytes
    assert peak < out_bytes * 1.05 + 64_000, peak


def unaligned_copy(x: np.ndarray) -> np.ndarray:
    """`x` (float64) in memory at an odd address, as np.frombuffer with an
    offset gives it."""
    buf = np.zeros(x.nbytes + 1, dtype=np.uint8)
    a = np.frombuffer(buf.data, dtype=np.float64, count=x.size, offset=1).reshape(x.shape)
    a.flags.writeable = True
    a[...] = x
    assert not a.flags.aligned
    return a


@pytest.mark.parametrize("n", [1, 5])
def test_unaligned_arrays_are_read(arm, n):
    # Such an array made the native module panic (PanicException, not a
    # ValueError); the API now reads it through an aligned copy.
    q, qd, qdd = random_states(n, seed=2)
    args = [x[0] if n == 1 else x for x in (q, qd, qdd)]
    want = arm.inverse_dynamics(*args)
    got = arm.inverse_dynamics(*[unaligned_copy(x) for x in args])
    assert got.tobytes() == want.tobytes()
    # the native module alone refuses it with an InputError naming it
    with pytest.raises(hydroarm.InputError, match="^qd must be aligned"):
        arm._native.inverse_dynamics(args[0], unaligned_copy(args[1]), args[2], None)
