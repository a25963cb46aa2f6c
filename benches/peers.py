"""hydroarm against its peers, on the same machine in the same run.

Implementations of the same model (docs/model.md §5, paper eq. (22)):

* hydroarm's Python API, per call and batched (a batch runs in Rust with the
  GIL released, on all cores; a second batch row is pinned to one core);
* a plain numpy implementation written as a Python user would from the paper
  (``benches/numpy_baseline.py``: a BASELINE, not part of hydroarm), per
  call and vectorised over a batch;
* Pinocchio (``benches/pin_model.py``): the arm as a kinematic tree with the
  loops cut at pins C and G; inverse dynamics = its ``rnea`` on (s, ṡ, s̈)
  projected by Rᵀ, forward dynamics = Rᵀ``crba``R solved against the
  projected ``rnea`` bias, and also its ``constraintDynamics`` with the two
  loops as point constraints. Per call only (its API has no batch).

First it checks that every implementation gives the same τq and q̈ (to 1e-9
relative, norm-wise) on random states inside the stroke limits and along the
paper's path; it stops with exit status 1 if they do not. Then it times them
and prints a table of medians and ratios to hydroarm.

``--arm compact-excavator`` (or any other preset) runs the same for that arm
against ``benches/pin_excavator.py``: the arm built in Pinocchio from its
description dict alone (slew, links, each cylinder's barrel and rod, a
four-bar's rocker and coupler; the loops cut at one pin each, closed by this
peer's own Newton on the cut residuals). It checks closure, tool point,
inverse and forward dynamics against hydroarm at 500 random states (1e-9),
then times hydroarm per call and batched against the peer's routes. The
numpy baseline exists for the paper's arm only.

Setup (optional extras, not needed by the test suite), from the repository
root::

    python -m venv .venv
    .venv/bin/pip install .            # builds and installs hydroarm (maturin)
    .venv/bin/pip install numpy pin    # pin: Pinocchio; skipped if missing

Run::

    .venv/bin/python benches/peers.py            # batch of 10⁶
    .venv/bin/python benches/peers.py --quick    # batch of 10⁵, fewer repeats
    .venv/bin/python benches/peers.py --arm compact-excavator [--quick]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import numpy_baseline as nb  # noqa: E402
from arm_states import random_states, rel  # noqa: E402

import hydroarm  # noqa: E402

try:
    import pinocchio  # noqa: F401

    import pin_excavator
    import pin_model
except ImportError:  # pragma: no cover - optional
    pin_model = None
    pin_excavator = None

PAPER_ARM = "my-hoan-2019"

TOL = 1e-9


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def states(n: int, seed: int = 0):
    """n random states inside the stroke limits (short of loop 1's dead
    point at d4 = 0.3), with forces for forward dynamics."""
    rng = np.random.default_rng(seed)
    q = np.column_stack([
        rng.uniform(-5 * np.pi / 6, 5 * np.pi / 6, n),
        rng.uniform(0.1, 0.29, n),
        rng.uniform(0.1, 0.39, n),
    ])
    qd = np.column_stack([rng.uniform(-1, 1, n), rng.uniform(-0.2, 0.2, n), rng.uniform(-0.2, 0.2, n)])
    qdd = np.column_stack([rng.uniform(-5, 5, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)])
    tau = np.column_stack([rng.uniform(-100, 100, n), rng.uniform(0, 3000, n), rng.uniform(0, 3000, n)])
    return q, qd, qdd, tau


def paper_path(n: int):
    """The paper's forward-kinematics / inverse-dynamics path (docs/model.md §9.1)."""
    t = np.linspace(0.0, 10.0, n)
    q = np.column_stack([np.pi * t / 18, 0.1 + 0.005 * t, 0.1 + 0.02 * t])
    qd = np.tile([np.pi / 18, 0.005, 0.02], (n, 1))
    qdd = np.zeros((n, 3))
    tau = np.column_stack([1.5 * np.sin(2 * t), 50 * (20 + t), 30 * (20 - t)])
    return q, qd, qdd, tau


def check(arm, p, pa) -> bool:
    ok = True
    print(f"Agreement (max norm-wise relative difference to hydroarm's batch, tolerance {TOL:g}):")
    for name, (q, qd, qdd, tau) in (("random", states(500, seed=1)), ("paper path", paper_path(101))):
        ref_id = arm.inverse_dynamics(q, qd, qdd)
        ref_fd = arm.forward_dynamics(q, qd, tau)
        rows = [
            ("hydroarm per call", np.array([arm.inverse_dynamics(*x) for x in zip(q, qd, qdd)]),
             np.array([arm.forward_dynamics(*x) for x in zip(q, qd, tau)])),
            ("numpy per call", np.array([nb.inverse_dynamics(p, *x) for x in zip(q, qd, qdd)]),
             np.array([nb.forward_dynamics(p, *x) for x in zip(q, qd, tau)])),
            ("numpy batch", nb.inverse_dynamics_batch(p, q, qd, qdd), nb.forward_dynamics_batch(p, q, qd, tau)),
        ]
        if pa is not None:
            rows.append(("pinocchio per call", np.array([pa.inverse_dynamics(*x) for x in zip(q, qd, qdd)]),
                         np.array([pa.forward_dynamics(*x) for x in zip(q, qd, tau)])))
            rows.append(("pinocchio constraint", None,
                         np.array([pa.forward_dynamics_constrained(*x) for x in zip(q, qd, tau)])))
        for label, tid, tfd in rows:
            e_id = rel(tid, ref_id) if tid is not None else 0.0
            e_fd = rel(tfd, ref_fd)
            good = e_id <= TOL and e_fd <= TOL
            ok &= good
            s_id = f"{e_id:8.1e}" if tid is not None else f"{'-':>8}"
            print(f"  {name:<11} {label:<20} inverse {s_id}   forward {e_fd:8.1e}   {'ok' if good else 'DISAGREE'}")
        # Round trip: forward(inverse(q̈)) = q̈.
        e_rt = rel(arm.forward_dynamics(q, qd, ref_id), qdd + 1e-300) if name == "random" else 0.0
        if name == "random":
            good = e_rt <= TOL
            ok &= good
            print(f"  {name:<11} {'hydroarm FD(ID(q̈))':<20} vs q̈    {e_rt:8.1e}   {'ok' if good else 'DISAGREE'}")
    return ok


def per_call_ns(fn, args, repeats: int) -> float:
    """Median over `repeats` runs of the mean time per call (ns) of fn over
    the list of argument tuples `args`."""
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for a in args:
            fn(*a)
        runs.append((time.perf_counter() - t0) / len(args) * 1e9)
    return statistics.median(runs)


def batch_ms(fn, repeats: int) -> float:
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        runs.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(runs)


def numpy_chunked(f, p, a, b, c, chunk: int = 100_000):
    """The numpy batch in chunks (a 10⁶ batch of 7×7 matrices in one go
    takes gigabytes of temporaries)."""
    return np.concatenate([f(p, a[i:i + chunk], b[i:i + chunk], c[i:i + chunk]) for i in range(0, len(a), chunk)])


def one_core_batch(n: int, repeats: int, arm_name: str = PAPER_ARM) -> tuple:
    """hydroarm's batch in a child process pinned to one CPU."""
    out = subprocess.run(
        [sys.executable, __file__, "--arm", arm_name, "--_one-core", str(n), str(repeats)],
        capture_output=True, text=True, check=True,
    )
    a, b = out.stdout.split()
    return float(a), float(b)


def _print_rows(rows, width: int, refs) -> None:
    """The times table's header and rows (label, ID ns, FD ns, ID batch ms,
    FD batch ms, kind); the ratios are to ``refs`` = (ID, FD) per call for
    the per-call rows, (ID, FD) batch for the batch rows."""
    ref_id, ref_fd, ref_bid, ref_bfd = refs
    print(f"  {'implementation':<{width}} {'ID ns/state':>12} {'x':>7} {'FD ns/state':>12} {'x':>7} "
          f"{'ID batch ms':>12} {'FD batch ms':>12}")
    for label, tid, tfd, bid, bfd, kind in rows:
        rid = tid / (ref_id if kind == "per call" else ref_bid)
        rfd = tfd / (ref_fd if kind == "per call" else ref_bfd)
        fmt = lambda x: f"{x:12.1f}" if x is not None else f"{'-':>12}"  # noqa: E731
        sid = f"{tid:12.0f} {rid:7.2f}" if tid == tid else f"{'-':>12} {'':>7}"
        sfd = f"{tfd:12.0f} {rfd:7.2f}" if tfd == tfd else f"{'-':>12} {'':>7}"
        print(f"  {label:<{width}} {sid} {sfd} {fmt(bid)} {fmt(bfd)}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="batch of 10⁵ and fewer repeats")
    ap.add_argument("--n-batch", type=int, default=None)
    ap.add_argument("--arm", default=PAPER_ARM, choices=hydroarm.PRESETS,
                    help=f"the preset to compare (default {PAPER_ARM}: the paper's arm, with the numpy baseline)")
    ap.add_argument("--_one-core", nargs=2, type=int, help=argparse.SUPPRESS, dest="one_core")
    args = ap.parse_args()

    arm = hydroarm.Arm.preset(args.arm)
    if args.one_core:
        n, repeats = args.one_core
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
        q, qd, qdd, tau = states(n, seed=3) if args.arm == PAPER_ARM else random_states(arm, n, seed=3)
        arm.inverse_dynamics(q[:10000], qd[:10000], qdd[:10000])
        t_id = batch_ms(lambda: arm.inverse_dynamics(q, qd, qdd), repeats)
        t_fd = batch_ms(lambda: arm.forward_dynamics(q, qd, tau), repeats)
        print(t_id, t_fd)
        return 0
    if args.arm != PAPER_ARM:
        return main_arm(arm, args)

    p = dict(nb.PAPER)
    assert all(abs(arm.params[k] - v) < 1e-15 for k, v in p.items()), "hydroarm's default arm is not the paper's"
    pa = pin_model.PinArm(p) if pin_model is not None else None

    n_batch = args.n_batch or (100_000 if args.quick else 1_000_000)
    repeats = 3 if args.quick else 7
    print(f"machine: {cpu_model()}, {os.cpu_count()} logical CPUs ({len(os.sched_getaffinity(0))} usable); "
          f"Python {platform.python_version()}, numpy {np.__version__}"
          + (f", pinocchio {pinocchio.__version__}" if pa is not None else ", pinocchio NOT INSTALLED"))
    if not check(arm, p, pa):
        print("implementations disagree: no timings")
        return 1

    # Per call: 2000 different states, each implementation over the same list.
    q, qd, qdd, tau = states(2000, seed=2)
    id_args = list(zip(q, qd, qdd))
    fd_args = list(zip(q, qd, tau))
    rows = []  # (label, ID per call ns, FD per call ns, ID batch ms, FD batch ms, note)
    rows.append(("hydroarm (Python API)", per_call_ns(arm.inverse_dynamics, id_args, repeats),
                 per_call_ns(arm.forward_dynamics, fd_args, repeats), None, None, "per call"))
    nat = arm._native  # the compiled class, without the Python wrapper's conversions
    rows.append(("  hydroarm _native (no wrapper)", per_call_ns(nat.inverse_dynamics, id_args, repeats),
                 per_call_ns(nat.forward_dynamics, fd_args, repeats), None, None, "per call"))
    rows.append(("numpy baseline", per_call_ns(lambda *a: nb.inverse_dynamics(p, *a), id_args[:500], repeats),
                 per_call_ns(lambda *a: nb.forward_dynamics(p, *a), fd_args[:500], repeats), None, None, "per call"))
    if pa is not None:
        rows.append(("pinocchio (rnea + Rᵀ)", per_call_ns(pa.inverse_dynamics, id_args[:1000], repeats),
                     per_call_ns(pa.forward_dynamics, fd_args[:1000], repeats), None, None, "per call"))
        pin_row = rows[-1]
        rows.append(("  pinocchio constraintDynamics FD", float("nan"),
                     per_call_ns(pa.forward_dynamics_constrained, fd_args[:1000], repeats), None, None, "per call"))
        # The floor of any Pinocchio route from Python: one rnea call on a
        # precomputed (s, ṡ, s̈), no closure, no Jacobians, no projection.
        import pinocchio as pin

        s0 = pa.closure(q[0])[pa.pin_to_s]
        v0, a0 = np.zeros(7), np.zeros(7)
        rows.append(("  pinocchio bare rnea call", per_call_ns(lambda: pin.rnea(pa.model, pa.data, s0, v0, a0),
                                                             [()] * 2000, repeats), float("nan"), None, None,
                     "per call"))
        rows.append(("  pinocchio bare constraintDynamics call", float("nan"), per_call_ns(
            lambda: pin.constraintDynamics(pa.model, pa.cdata, s0, v0, np.zeros(7), pa.cmodels, pa.cdatas, pa.prox),
            [()] * 2000, repeats), None, None, "per call"))

    # Batch of n_batch states.
    Q, QD, QDD, TAU = states(n_batch, seed=3)
    arm.inverse_dynamics(Q[:10000], QD[:10000], QDD[:10000])  # warm
    b_id = batch_ms(lambda: arm.inverse_dynamics(Q, QD, QDD), repeats)
    b_fd = batch_ms(lambda: arm.forward_dynamics(Q, QD, TAU), repeats)
    rows.append((f"hydroarm batch ({len(os.sched_getaffinity(0))} threads)", b_id / n_batch * 1e6,
                 b_fd / n_batch * 1e6, b_id, b_fd, "batch"))
    batch_row = rows[-1]
    c_id, c_fd = one_core_batch(n_batch, repeats)
    rows.append(("hydroarm batch (1 core)", c_id / n_batch * 1e6, c_fd / n_batch * 1e6, c_id, c_fd, "batch"))
    nrep = max(1, repeats // 3)
    n_id = batch_ms(lambda: numpy_chunked(nb.inverse_dynamics_batch, p, Q, QD, QDD), nrep)
    n_fd = batch_ms(lambda: numpy_chunked(nb.forward_dynamics_batch, p, Q, QD, TAU), nrep)
    rows.append(("numpy baseline batch (vectorised)", n_id / n_batch * 1e6, n_fd / n_batch * 1e6, n_id, n_fd, "batch"))

    ref_id, ref_fd = rows[0][1], rows[0][2]
    ref_bid, ref_bfd = batch_row[1], batch_row[2]
    print()
    print(f"Times (medians of {repeats} runs; batch of {n_batch:,} states; per call = mean over 500-2000 states):")
    _print_rows(rows, 40, (ref_id, ref_fd, ref_bid, ref_bfd))
    if pa is not None:
        print(f"  {f'pinocchio, {n_batch:,} per-call loop (est.)':<40} {'':>12} {'':>7} {'':>12} {'':>7} "
              f"{pin_row[1] * n_batch / 1e6:12.0f} {pin_row[2] * n_batch / 1e6:12.0f}")
    print("  x: ratio to hydroarm per call (per-call rows) or to hydroarm's batch on all threads (batch rows).")
    print(f"  target: 10⁶ inverse dynamics from Python in <= 50 ms: "
          f"{b_id * 1e6 / n_batch:.0f} ms on {len(os.sched_getaffinity(0))} threads, "
          f"{c_id * 1e6 / n_batch:.0f} ms on 1 core (scaled to 10⁶)")
    return 0


def main_arm(arm, args) -> int:
    """Any preset against the Pinocchio peer built from its description."""
    pa = pin_excavator.PinDescriptionArm(arm.description) if pin_excavator is not None else None
    n_batch = args.n_batch or (100_000 if args.quick else 1_000_000)
    repeats = 3 if args.quick else 7
    threads = len(os.sched_getaffinity(0))
    print(f"arm: {arm.name} (n = {arm.n}: {', '.join(arm.coordinate_names)})")
    print(f"machine: {cpu_model()}, {os.cpu_count()} logical CPUs ({threads} usable); "
          f"Python {platform.python_version()}, numpy {np.__version__}"
          + (f", pinocchio {pinocchio.__version__}" if pa is not None else ", pinocchio NOT INSTALLED"))

    # Agreement: hydroarm with itself (per call, round trip), then the peer.
    q, qd, qdd, tau = random_states(arm, 500, seed=1)
    ref_id = arm.inverse_dynamics(q, qd, qdd)
    ref_fd = arm.forward_dynamics(q, qd, tau)
    own = {
        "hydroarm per call vs batch, inverse": rel(np.array([arm.inverse_dynamics(*x) for x in zip(q, qd, qdd)]),
                                                   ref_id),
        "hydroarm per call vs batch, forward": rel(np.array([arm.forward_dynamics(*x) for x in zip(q, qd, tau)]),
                                                   ref_fd),
        "hydroarm FD(ID(q̈)) vs q̈": rel(arm.forward_dynamics(q, qd, ref_id), qdd),
    }
    ok = True
    print(f"Agreement (max norm-wise relative difference, tolerance {TOL:g}):")
    for label, e in own.items():
        ok &= e <= TOL
        print(f"  {label:<40} {e:8.1e}   {'ok' if e <= TOL else 'DISAGREE'}")
    if pa is not None:
        good, _ = pin_excavator.check_agreement(arm, pa, n=500, seed=1, tol=TOL)
        ok &= good
    if not ok:
        print("implementations disagree: no timings")
        return 1

    q, qd, qdd, tau = random_states(arm, 2000, seed=2)
    id_args = list(zip(q, qd, qdd))
    fd_args = list(zip(q, qd, tau))
    nan = float("nan")
    rows = [("hydroarm (Python API)", per_call_ns(arm.inverse_dynamics, id_args, repeats),
             per_call_ns(arm.forward_dynamics, fd_args, repeats), None, None, "per call")]
    nat = arm._native
    rows.append(("  hydroarm _native (no wrapper)", per_call_ns(nat.inverse_dynamics, id_args, repeats),
                 per_call_ns(nat.forward_dynamics, fd_args, repeats), None, None, "per call"))
    if pa is not None:
        import pinocchio as pin

        sub_id, sub_fd = id_args[:1000], fd_args[:1000]
        rows.append(("pinocchio rnea + Rᵀ / Rᵀ crba R", per_call_ns(pa.inverse_dynamics, sub_id, repeats),
                     per_call_ns(pa.forward_dynamics, sub_fd, repeats), None, None, "per call"))
        rows.append(("pinocchio, same, fewer calls (fast)", per_call_ns(pa.inverse_dynamics_fast, sub_id, repeats),
                     per_call_ns(pa.forward_dynamics_fast, sub_fd, repeats), None, None, "per call"))
        fast_row = rows[-1]
        rows.append(("  pinocchio constraintDynamics FD", nan,
                     per_call_ns(pa.forward_dynamics_constrained, sub_fd, repeats), None, None, "per call"))
        rows.append(("  pinocchio constraintDynamics FD (fast)", nan,
                     per_call_ns(pa.forward_dynamics_constrained_fast, sub_fd, repeats), None, None, "per call"))
        cd_row = rows[-1]
        s0, _ = pa.closure(q[0])
        z0 = np.zeros(pa.model.nv)
        rows.append(("  pinocchio own closure (guess + Newton)", per_call_ns(pa._closure_fast, [(x,) for x in q[:1000]],
                                                                            repeats), nan, None, None, "per call"))
        rows.append(("  pinocchio bare rnea call", per_call_ns(lambda: pin.rnea(pa.model, pa.data, s0, z0, z0),
                                                             [()] * 2000, repeats), nan, None, None, "per call"))
        rows.append(("  pinocchio bare constraintDynamics call", nan, per_call_ns(
            lambda: pin.constraintDynamics(pa.model, pa.cdata, s0, z0, z0, pa.cmodels, pa.cdatas, pa.prox),
            [()] * 2000, repeats), None, None, "per call"))

    Q, QD, QDD, TAU = random_states(arm, n_batch, seed=3)
    arm.inverse_dynamics(Q[:10000], QD[:10000], QDD[:10000])  # warm
    b_id = batch_ms(lambda: arm.inverse_dynamics(Q, QD, QDD), repeats)
    b_fd = batch_ms(lambda: arm.forward_dynamics(Q, QD, TAU), repeats)
    rows.append((f"hydroarm batch ({threads} threads)", b_id / n_batch * 1e6, b_fd / n_batch * 1e6, b_id, b_fd,
                 "batch"))
    batch_row = rows[-1]
    c_id, c_fd = one_core_batch(n_batch, repeats, arm.name)
    rows.append(("hydroarm batch (1 core)", c_id / n_batch * 1e6, c_fd / n_batch * 1e6, c_id, c_fd, "batch"))

    ref_id, ref_fd = rows[0][1], rows[0][2]
    print()
    print(f"Times ({arm.name}; medians of {repeats} runs; batch of {n_batch:,} states; "
          f"per call = mean over 1000-2000 states):")
    _print_rows(rows, 42, (ref_id, ref_fd, batch_row[1], batch_row[2]))
    if pa is not None:
        print(f"  {f'pinocchio fast, {n_batch:,} per-call loop (est.)':<42} {'':>12} {'':>7} {'':>12} {'':>7} "
              f"{fast_row[1] * n_batch / 1e6:12.0f} {min(fast_row[2], cd_row[2]) * n_batch / 1e6:12.0f}")
    print("  x: ratio to hydroarm per call (per-call rows) or to hydroarm's batch on all threads (batch rows).")
    return 0


if __name__ == "__main__":
    sys.exit(main())
