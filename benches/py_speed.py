"""Times hydroarm's Python API: one state per call, and large batches.

``calls``: one inverse- and forward-dynamics call (and a few other
single-state calls) with ``(n,)`` float64 arrays, with lists, and for
comparison the native module's entry points without the Python wrapper
(``*_native``: the batch one, with float64 arrays; ``id_one_native``: the
single-state one, where the build has it); µs a call.

``batch``: a batch of N inverse (and forward) dynamics, ``(N, n)`` arrays;
ms a batch. The number of threads is the pool's (``RAYON_NUM_THREADS``, or
the cores this process may run on: ``taskset -c 0`` for one core).

Each figure is the median of ``--repeat`` runs. Only hydroarm and numpy are
needed. To compare two builds, install each into its own environment and
run them alternately in one sitting, e.g.::

    for i in 1 2 3; do
        old/bin/python benches/py_speed.py --json batch >> old.jsonl
        new/bin/python benches/py_speed.py --json batch >> new.jsonl
    done

Run::

    python benches/py_speed.py                      # calls and batch, paper's arm
    python benches/py_speed.py --arm compact-excavator calls
    taskset -c 0 python benches/py_speed.py batch   # one core
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
import timeit
from pathlib import Path

import hydroarm

sys.path.insert(0, str(Path(__file__).resolve().parent))
from arm_states import random_states  # noqa: E402


def per_call_us(stmt, number: int, repeat: int) -> float:
    """Median over `repeat` runs of the time of one call of `stmt`, µs."""
    runs = timeit.Timer(stmt).repeat(repeat=repeat, number=number)
    return statistics.median(runs) / number * 1e6


def calls(arm: hydroarm.Arm, number: int, repeat: int) -> dict:
    q, qd, qdd, tau = (a[0] for a in random_states(arm, 1, seed=1))
    ql, qdl, qddl, taul = q.tolist(), qd.tolist(), qdd.tolist(), tau.tolist()
    nat = arm._native
    out = {
        "id_array": per_call_us(lambda: arm.inverse_dynamics(q, qd, qdd), number, repeat),
        "id_list": per_call_us(lambda: arm.inverse_dynamics(ql, qdl, qddl), number, repeat),
        "id_native": per_call_us(lambda: nat.inverse_dynamics(q, qd, qdd, None), number, repeat),
        "fd_array": per_call_us(lambda: arm.forward_dynamics(q, qd, tau), number, repeat),
        "fd_list": per_call_us(lambda: arm.forward_dynamics(ql, qdl, taul), number, repeat),
        "fd_native": per_call_us(lambda: nat.forward_dynamics(q, qd, tau, None), number, repeat),
        "gravity_array": per_call_us(lambda: arm.gravity(q), number, repeat),
        "mass_matrix_array": per_call_us(lambda: arm.mass_matrix(q), number, repeat),
        "fk_array": per_call_us(lambda: arm.fk(q), number, repeat),
        "jacobian_array": per_call_us(lambda: arm.jacobian(q), number, repeat),
    }
    if hasattr(nat, "inverse_dynamics_one"):  # the lean native entry point, where it exists
        out["id_one_native"] = per_call_us(lambda: nat.inverse_dynamics_one(q, qd, qdd), number, repeat)
        out["id_one_native_list"] = per_call_us(lambda: nat.inverse_dynamics_one(ql, qdl, qddl), number, repeat)
    return {k: round(v, 4) for k, v in out.items()}


def batch(arm: hydroarm.Arm, n: int, repeat: int) -> dict:
    q, qd, qdd, tau = random_states(arm, n, seed=2)
    out = {}
    for name, f, args in [
        ("id_batch", arm.inverse_dynamics, (q, qd, qdd)),
        ("fd_batch", arm.forward_dynamics, (q, qd, tau)),
    ]:
        f(*args)  # the pool starts, the pages are touched
        runs = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            f(*args)
            runs.append(time.perf_counter() - t0)
        out[name] = round(statistics.median(runs) * 1e3, 3)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("what", nargs="?", choices=["calls", "batch", "all"], default="all")
    ap.add_argument("--arm", default="my-hoan-2019", help="a preset (default: the paper's arm)")
    ap.add_argument("--n", type=int, default=1_000_000, help="states of a batch (default 10⁶)")
    ap.add_argument("--number", type=int, default=20_000, help="calls per timed run (default 20 000)")
    ap.add_argument("--repeat", type=int, default=7, help="timed runs; the median is reported (default 7)")
    ap.add_argument("--json", action="store_true", help="one JSON line instead of a table")
    a = ap.parse_args()
    arm = hydroarm.Arm.preset(a.arm)
    res = {"arm": a.arm, "load": round(os.getloadavg()[0], 2)}
    if hasattr(os, "sched_getaffinity"):
        res["cpus"] = len(os.sched_getaffinity(0))
    res["rayon_threads"] = os.environ.get("RAYON_NUM_THREADS")
    if a.what in ("calls", "all"):
        res.update(calls(arm, a.number, a.repeat))
    if a.what in ("batch", "all"):
        res["n"] = a.n
        res.update(batch(arm, a.n, a.repeat))
    if a.json:
        print(json.dumps(res))
        return
    print(f"hydroarm {hydroarm.__version__}, arm {a.arm}, load {res['load']}, cpus {res.get('cpus')}")
    for k, v in res.items():
        if k.endswith(("_array", "_list", "_native", "_native_list")):
            print(f"  {k:<20} {v:8.3f} µs a call")
        elif k.endswith("_batch"):
            print(f"  {k:<20} {v:8.1f} ms for {a.n} states")


if __name__ == "__main__":
    main()
