"""The single-state fast path of the real-time methods (``_native.Arm.*_one``)
answers exactly as the general path: the same numbers to the bit for every
input it reads, and for every other input (and every failing state) the
general path's result or error, message and attributes included.

The general path alone is reached with an ``errors`` equal to ``"raise"``
but not the interned object (see ``arm._RAISE``)."""

from __future__ import annotations

import numpy as np
import pytest

import hydroarm
from conftest import GENERAL, arm_states, preset

#: "raise", built at run time: not the interned constant, so the methods
#: skip their fast path and behave exactly as before it existed.
SLOW = "".join(["rai", "se"])

#: method -> its state arguments (all of width n)
METHODS = {
    "inverse_dynamics": ("q", "qd", "qdd"),
    "forward_dynamics": ("q", "qd", "tau"),
    "gravity": ("q",),
    "coriolis": ("q", "qd"),
    "mass_matrix": ("q",),
    "fk": ("q",),
    "jacobian": ("q",),
    "ee_velocity": ("q", "qd"),
}

#: the attributes an exception of this package may carry
ATTRS = (
    "index", "name", "entry", "value", "expected", "loop", "loop_name", "stroke", "triangle",
    "min", "max", "sin_mu", "margin", "reason", "target",
)


def outcome(f, args, **kw):
    """What a call gives: its array (dtype, shape, flags, bytes) or its
    exception (class, message, args, attributes)."""
    try:
        r = f(*args, **kw)
    except Exception as e:  # noqa: BLE001 - every kind is compared
        return ("raise", type(e), str(e), e.args, tuple(repr(getattr(e, a, None)) for a in ATTRS))
    r = np.asarray(r)
    flags = (r.flags.c_contiguous, r.flags.writeable, r.flags.owndata)
    return ("ok", r.dtype, r.shape, flags, r.tobytes())


def good_state(a: hydroarm.Arm):
    q, qd, qdd = (x[0] for x in arm_states(a, 1, seed=7))
    tau = a.gravity(q) + 10.0 * qdd
    return {"q": q, "qd": qd, "qdd": qdd, "tau": tau}


def unaligned(x: np.ndarray) -> np.ndarray:
    buf = np.zeros(x.nbytes + 1, dtype=np.uint8)
    a = np.frombuffer(buf.data, dtype=np.float64, count=len(x), offset=1)
    a.flags.writeable = True
    a[:] = x
    assert not a.flags.aligned
    return a


class Sub(np.ndarray):
    pass


def variants(x: np.ndarray, n: int):
    """Forms of one argument: (label, value, read by the fast path)."""
    big = np.zeros(3 * n)
    big[n : 2 * n] = x
    ro = x.copy()
    ro.flags.writeable = False
    ints = np.round(x).astype(int)
    yield "array", x.copy(), True
    yield "read-only array", ro, True
    yield "contiguous view", big[n : 2 * n], True
    yield "list", x.tolist(), True
    yield "tuple", tuple(x.tolist()), True
    yield "list with -0.0", [-0.0] + x.tolist()[1:], True
    yield "list of ints", ints.tolist(), True
    yield "list, int first", [int(ints[0])] + x.tolist()[1:], True
    yield "list, huge int", [2**53 + 1] + x.tolist()[1:], True
    # read by the general path only
    yield "int64 array", ints, False
    yield "float32 array", x.astype(np.float32), False
    yield "big-endian array", x.astype(">f8"), False
    yield "strided view", np.repeat(x, 2)[::2], False
    yield "unaligned array", unaligned(x), False
    yield "ndarray subclass", x.copy().view(Sub), False
    yield "(1, n) array", x[None, :].copy(), False
    yield "(2, n) batch", np.stack([x, x]), False
    yield "list of numpy floats", list(x), False
    yield "list with a bool", [True] + x.tolist()[1:], False
    yield "list, int past i64", [2**70] + x.tolist()[1:], False
    yield "list of lists", [[v] for v in x.tolist()], False
    # errors
    yield "short list", x.tolist()[:-1], False
    yield "long array", np.append(x, 0.0), False
    yield "empty list", [], False
    yield "NaN", np.where(np.arange(n) == n - 1, np.nan, x), False
    yield "inf in list", x.tolist()[:-1] + [float("inf")], False
    yield "string", "0.1", False
    yield "list of strings", [str(v) for v in x], False
    yield "bools", [True] * n, False
    yield "complex", x.astype(complex), False
    yield "ragged", [x.tolist(), [1.0]], False
    yield "None", None, False
    yield "dict", {"q": 1.0}, False
    yield "scalar", 0.5, False


ARMS = ("my-hoan-2019",) + GENERAL


@pytest.mark.parametrize("arm_name", ARMS)
@pytest.mark.parametrize("method", sorted(METHODS))
def test_fast_path_answers_as_the_general_path(arm_name, method):
    a = preset(arm_name)
    f, one = getattr(a, method), getattr(a._native, method + "_one")
    state = good_state(a)
    names = METHODS[method]
    base = [state[k] for k in names]
    # the good state: answered by the fast path, the same bytes
    assert one(*base) is not None
    assert outcome(f, base) == outcome(f, base, errors=SLOW)
    for pos in range(len(names)):
        for label, value, fast in variants(base[pos], a.n):
            args = list(base)
            args[pos] = value
            want = outcome(f, args, errors=SLOW)
            got = outcome(f, args)
            assert got == want, (method, names[pos], label)
            if got[0] == "ok":
                # read here exactly where documented
                assert (one(*args) is not None) == fast, (method, names[pos], label)
            else:
                assert one(*args) is None, (method, names[pos], label)


def failing_states(a: hydroarm.Arm):
    """(label, q) of states that fail: out of assembly, at a dead point, and
    (where the arm has one) past a stroke's travel."""
    q = good_state(a)["q"]
    lo, hi = a.assembly_domain.T
    off = 1 if a.slews else 0
    out = q.copy()
    out[off] = hi[0] + 0.05
    yield "out of assembly", out
    # just inside the domain's lower end: the loop is at its dead point
    dead = q.copy()
    dead[off] = lo[0] + 1e-12
    yield "dead point", dead


@pytest.mark.parametrize("arm_name", ARMS)
@pytest.mark.parametrize("method", sorted(METHODS))
def test_failing_states_raise_the_general_paths_error(arm_name, method):
    a = preset(arm_name)
    f, one = getattr(a, method), getattr(a._native, method + "_one")
    state = good_state(a)
    kinds = set()
    for label, q in failing_states(a):
        args = [q] + [state[k] for k in METHODS[method][1:]]
        for form in (np.asarray, lambda v: np.asarray(v).tolist()):
            args_f = [form(v) for v in args]
            want = outcome(f, args_f, errors=SLOW)
            got = outcome(f, args_f)
            assert got == want, (method, label)
            if got[0] == "raise":
                kinds.add(got[1].__name__)
                assert one(*args_f) is None
    # the states above fail for the methods that need the loops closed
    assert kinds, (method, arm_name)


def test_non_finite_result_is_the_general_paths_error():
    # A huge but finite input whose result overflows: the batch's
    # non-finite guard (SolverError) applies to the fast path too.
    a = hydroarm.Arm()
    q, qd, qdd = [0.0, 0.2, 0.25], [0.0, 0.0, 0.0], [1e308, 0.0, 0.0]
    want = outcome(a.inverse_dynamics, [q, qd, qdd], errors=SLOW)
    assert want[0] == "raise" and want[1] is hydroarm.SolverError, want
    assert outcome(a.inverse_dynamics, [q, qd, qdd]) == want
    assert a._native.inverse_dynamics_one(q, qd, qdd) is None


def test_errors_nan_and_batches_skip_the_fast_path():
    a = hydroarm.Arm()
    q = [0.0, 0.2, 0.25]
    z, status = a.gravity(q, errors="nan")
    np.testing.assert_array_equal(z, a.gravity(q))
    assert status == ""
    with pytest.raises(hydroarm.OptionError, match="errors must be"):
        a.gravity(q, errors="bogus")
    g = a.gravity(np.array([q, q]))
    assert g.shape == (2, 3) and g.tobytes() == np.stack([a.gravity(q)] * 2).tobytes()
