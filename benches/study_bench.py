"""Design studies (hydroarm.study): time per design locally and on a 2-worker Dask LocalCluster.

    python benches/study_bench.py                 # 10^4 designs, then 10^5 designs
    python benches/study_bench.py --big 0         # the 10^4-design study only
    python benches/study_bench.py --small 2000 --big 20000   # shorter

The study: the paper's arm, l22 (B–C) and l23 (B–H) from a Latin hypercube,
each design's cylinder peak forces (rigid inverse dynamics) and its loops'
least transmission angles along the paper's path in q (1000 samples on
[0, 10] s). Each study runs in this process (one worker), on a pool of two
local processes (run_study's default on a 2-core machine), and on a Dask
LocalCluster of two single-threaded worker processes; the tables must be
equal to the bit. Utilisation = the chunks' own compute time, summed, over
(wall time × workers); for Dask also from the scheduler's task stream
(the tasks' compute intervals). ``load`` is the 1-minute load average at
the end of each run: on a shared machine it says how free the cores were.
"""

from __future__ import annotations

import argparse
import os
import platform
import time


import hydroarm
from hydroarm import study

PARAMETERS = ["l22", "l23"]
BOUNDS = [[0.38, 0.55], [0.08, 0.20]]
PATH = {"trajectory": "paper", "samples": 1000}
METRICS = [("peak_force", PATH), ("min_transmission_angle", PATH)]


def line(name: str, df, extra: str = "") -> None:
    st = df.attrs["study"]
    print(f"  {name:<34} {st['wall_s']:8.2f} s  {1e3 * st['seconds_per_design']:7.3f} ms/design  "
          f"{st['chunks']:5d} chunks of {st['chunk_size']:4d}  utilisation {100 * st['utilisation']:5.1f} %  "
          f"ok {int(df['ok'].sum())}/{len(df)}  load {os.getloadavg()[0]:.1f}{extra}", flush=True)


def run(n: int, seed: int, serial: bool) -> None:
    from distributed import Client, LocalCluster, get_task_stream

    arm = hydroarm.Arm()
    X = study.latin_hypercube(BOUNDS, n, seed=seed)
    print(f"{n} designs × a {PATH['samples']}-point trajectory:", flush=True)
    ref = None
    if serial:
        ref = study.run_study(arm, PARAMETERS, METRICS, X, workers=1, progress=False)
        line("local, this process", ref)
    loc = study.run_study(arm, PARAMETERS, METRICS, X, workers=2, progress=False)
    line("local, 2 processes", loc)
    if ref is not None:
        assert loc.equals(ref)
    t0 = time.perf_counter()
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=40) as cluster, Client(cluster) as client:
        start = time.perf_counter() - t0
        with get_task_stream(client) as ts:
            dk = study.run_study(arm, PARAMETERS, METRICS, X, client=client, chunk_size=loc.attrs["study"]["chunk_size"],
                                 progress=False)
        compute = sum(s["stop"] - s["start"] for t in ts.data for s in t["startstops"] if s["action"] == "compute")
    st = dk.attrs["study"]
    line("Dask LocalCluster, 2 workers", dk, f"; task stream: compute {100 * compute / (st['wall_s'] * 2):.1f} % "
         f"of wall × workers; cluster start {start:.1f} s")
    assert dk.equals(loc), "the Dask table differs from the local one"
    print("  tables equal to the bit: yes", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--small", type=int, default=10_000, help="designs of the first study (default 10^4)")
    ap.add_argument("--big", type=int, default=100_000, help="designs of the second study (default 10^5; 0: none)")
    args = ap.parse_args()
    print(f"hydroarm {hydroarm.__version__}, Python {platform.python_version()}, {os.cpu_count()} CPUs "
          f"({len(os.sched_getaffinity(0))} usable), load average {os.getloadavg()[0]:.2f}")
    run(args.small, 1, serial=True)
    if args.big:
        run(args.big, 2, serial=False)


if __name__ == "__main__":
    main()
