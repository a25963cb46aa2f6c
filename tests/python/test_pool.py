"""Large batches on the rayon pool: the same bits and the same errors for any
number of threads, and a forked child that still runs them.

The pool's size is read from ``RAYON_NUM_THREADS`` when the first large
batch builds it, so each thread count runs in a fresh interpreter."""

from __future__ import annotations

import json
import multiprocessing
import os
import subprocess
import sys
import warnings

import numpy as np
import pytest

import hydroarm
from conftest import random_states

HERE = os.path.dirname(os.path.abspath(__file__))

# Runs in a child interpreter: every batch kind (raise and nan, several
# methods, two arms), saved to the .npz named by argv[1]; the errors of the
# raising batches as JSON in argv[2].
CHILD = r"""
import json, sys
import numpy as np
import hydroarm
from conftest import arm_states, random_states

out, errs = {}, {}
paper, exc = hydroarm.Arm(), hydroarm.Arm.preset("compact-excavator")
n = 50_000  # 49 chunks: split over every thread
q, qd, qdd = random_states(n, seed=3)
out["id"] = paper.inverse_dynamics(q, qd, qdd)
out["fd"] = paper.forward_dynamics(q, qd, 100 * qdd)
out["mass"] = paper.mass_matrix(q)
out["fk"] = paper.fk(q)
hid = paper.hydraulic_inverse_dynamics(q, qd, qdd)
out["hid_force"], out["hid_p_a"], out["hid_power"] = hid["force"], hid["p_a"], hid["power"]
xq, xqd, xqdd = arm_states(exc, n, seed=3)
out["exc_id"] = exc.inverse_dynamics(xq, xqd, xqdd)
out["exc_fd"] = exc.forward_dynamics(xq, xqd, 1e3 * xqdd)
# Failing states spread over the chunks: out of assembly (d4 = 0.5) and at
# loop 2's dead point (d7 ~ 0).
bad = q.copy()
bad[[4_321, 17_000, 49_999], 1] = 0.5
bad[[2_500, 30_000], 2] = 1e-6
values, status = paper.inverse_dynamics(bad, qd, qdd, errors="nan")
out["nan_values"], out["nan_status"] = values, status.astype("U")
for name, rows in [("first", None), ("late", [30_000, 49_999])]:
    b = q.copy()
    if rows is None:
        b = bad
    else:
        b[rows[0], 2] = 1e-6
        b[rows[1], 1] = 0.5
    try:
        paper.inverse_dynamics(b, qd, qdd)
        errs[name] = None
    except hydroarm.HydroarmError as e:
        errs[name] = [type(e).__name__, str(e), e.index]
np.savez(sys.argv[1], **out)
with open(sys.argv[2], "w") as f:
    json.dump(errs, f)
"""


def run_child(tmp_path, threads):
    data, errs = tmp_path / f"out{threads}.npz", tmp_path / f"errs{threads}.json"
    env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
    subprocess.run(
        [sys.executable, "-c", CHILD, str(data), str(errs)], cwd=HERE, env=env, check=True, timeout=300
    )
    with np.load(data) as z, open(errs) as f:
        return {k: z[k] for k in z.files}, json.load(f)


def test_batches_are_the_same_bits_for_any_thread_count(tmp_path):
    one, one_errs = run_child(tmp_path, 1)
    # the raising batches failed at their lowest failing state
    assert one_errs["first"][0] == "DeadPointError" and one_errs["first"][2] == 2_500
    assert one_errs["first"][1].startswith("state 2500: ")
    assert one_errs["late"][0] == "DeadPointError" and one_errs["late"][2] == 30_000
    assert sorted(set(one["nan_status"])) == ["", "ClosureError", "DeadPointError"]
    for threads in (2, 3):
        other, other_errs = run_child(tmp_path, threads)
        assert other_errs == one_errs
        assert sorted(other) == sorted(one)
        for k in one:
            # bitwise: NaN rows included, -0.0 distinct from 0.0
            assert one[k].dtype == other[k].dtype and one[k].shape == other[k].shape, k
            if one[k].dtype.kind == "f":
                assert one[k].tobytes() == other[k].tobytes(), k
            else:
                np.testing.assert_array_equal(one[k], other[k], err_msg=k)


def test_pool_results_equal_one_state_at_a_time(arm):
    # A batch large enough for the pool, against the same states one by one
    # (the calling thread, no pool): the same bits.
    q, qd, qdd = random_states(8_192, seed=11)
    batch = arm.inverse_dynamics(q, qd, qdd)
    rows = np.array([arm.inverse_dynamics(q[i], qd[i], qdd[i]) for i in range(0, len(q), 97)])
    assert rows.tobytes() == batch[::97].tobytes()


def _child_batch(conn, q, qd, qdd):
    conn.send(hydroarm.Arm().inverse_dynamics(q, qd, qdd))
    conn.close()


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")
def test_forked_child_runs_large_batches(arm):
    # The parent's pool is running (a large batch first); a child forked
    # from it has none of its threads and must build its own, not wait on
    # the parent's forever.
    q, qd, qdd = random_states(50_000, seed=5)
    want = arm.inverse_dynamics(q, qd, qdd)
    ctx = multiprocessing.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    with warnings.catch_warnings():
        # Python >= 3.12 warns that forking a multi-threaded process may
        # deadlock: what this test checks does not.
        warnings.simplefilter("ignore", DeprecationWarning)
        p = ctx.Process(target=_child_batch, args=(child, q, qd, qdd))
        p.start()
    try:
        assert parent.poll(120), "the forked child's batch did not finish"
        got = parent.recv()
    finally:
        p.join(10)
        if p.is_alive():
            p.kill()
    assert got.tobytes() == want.tobytes()
    assert p.exitcode == 0


def test_small_batches_stay_on_the_calling_thread(arm):
    # Below the pool's threshold no worker thread is started for the call;
    # only checked where /proc tells the thread count.
    if not os.path.exists("/proc/self/task"):
        pytest.skip("needs /proc")
    code = (
        "import os, hydroarm\n"
        "from conftest import random_states\n"
        "a = hydroarm.Arm(); a.inverse_dynamics(*random_states(4000))\n"
        "before = len(os.listdir('/proc/self/task'))\n"
        "a.inverse_dynamics(*random_states(4096))\n"
        "print(json.dumps([before, len(os.listdir('/proc/self/task'))]))\n"
    )
    env = dict(os.environ, RAYON_NUM_THREADS="2")
    r = subprocess.run(
        [sys.executable, "-c", "import json\n" + code], cwd=HERE, env=env, capture_output=True, text=True, timeout=120
    )
    assert r.returncode == 0, r.stderr
    before, after = json.loads(r.stdout)
    # 4000 states ran without the pool; 4096 built it (2 workers)
    assert after == before + 2
