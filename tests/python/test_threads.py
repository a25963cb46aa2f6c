"""Python threads calling batch functions at once get the serial results."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np

import hydroarm
from conftest import arm_states, preset, random_states


def test_threads_calling_batches_at_once_match_serial(arm):
    n = 20_000
    work = [random_states(n, seed=s) for s in range(6)]
    calls = [
        lambda q, qd, qdd: arm.inverse_dynamics(q, qd, qdd),
        lambda q, qd, qdd: arm.forward_dynamics(q, qd, 100 * qdd),
        lambda q, qd, qdd: arm.mass_matrix(q),
        lambda q, qd, qdd: arm.jacobian(q),
        lambda q, qd, qdd: arm.energy(q, qd)["total"],
        lambda q, qd, qdd: arm.fk(q),
    ]
    jobs = [(c, w) for c in calls for w in work[:2]] + [(calls[0], w) for w in work[2:]]
    serial = [c(*w) for c, w in jobs]
    with ThreadPoolExecutor(max_workers=8) as pool:
        for _ in range(2):
            parallel = list(pool.map(lambda job: job[0](*job[1]), jobs))
            for s, p in zip(serial, parallel):
                np.testing.assert_array_equal(s, p)


def test_threads_sharing_one_arm_and_one_input(arm):
    q, qd, qdd = random_states(5000, seed=9)
    want = arm.inverse_dynamics(q, qd, qdd)
    other = hydroarm.paper.arm(m3=0.0)
    want_other = other.inverse_dynamics(q, qd, qdd)
    exc = preset("compact-excavator")
    xq, xqd, xqdd = arm_states(exc, 5000, seed=9)
    want_exc = exc.inverse_dynamics(xq, xqd, xqdd)
    with ThreadPoolExecutor(max_workers=6) as pool:
        futs = [pool.submit((arm if i % 2 else other).inverse_dynamics, q, qd, qdd) for i in range(24)]
        futs_exc = [pool.submit(exc.inverse_dynamics, xq, xqd, xqdd) for _ in range(6)]
        for i, f in enumerate(futs):
            np.testing.assert_array_equal(f.result(), want if i % 2 else want_other)
        for f in futs_exc:
            np.testing.assert_array_equal(f.result(), want_exc)


def test_batches_release_the_gil(arm):
    # While a large batch runs in one thread, Python code in another keeps running.
    import threading
    import time

    q, qd, qdd = random_states(1_000_000, seed=4)
    worker = threading.Thread(target=arm.inverse_dynamics, args=(q, qd, qdd))
    ticks = 0
    worker.start()
    while worker.is_alive():
        ticks += 1
        time.sleep(0.0005)
    worker.join()
    assert ticks >= 5
