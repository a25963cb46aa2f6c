"""Times a load chart: ``Arm.lift_capacity`` over an N × N reach × height grid
of the compact excavator (over the front, pitch free), one batch call, and
the same through :func:`hydroarm.charts.load_chart` (a call per grid row,
for the progress bar), the maps (:func:`hydroarm.charts.force_map`) and the
digging curves. The medians of ``--repeat`` runs, seconds: wall time and the
process's CPU time.

One core: the module's pool has one thread under ``RAYON_NUM_THREADS=1`` (set
here before hydroarm is imported unless ``--threads`` says otherwise); pin
the process too (``taskset -c 0``) on a shared machine.

Run::

    taskset -c 0 python benches/chart_bench.py              # 100 x 100, the excavator
    python benches/chart_bench.py --grid 50 --arm my-hoan-2019 --json
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--arm", default="compact-excavator")
    p.add_argument("--grid", type=int, default=100, help="points per axis (default 100)")
    p.add_argument("--repeat", type=int, default=5, help="runs per figure (default 5); the median is reported")
    p.add_argument("--threads", type=int, default=1, help="RAYON_NUM_THREADS (default 1: one core)")
    p.add_argument("--no-maps", action="store_true", help="the load chart only")
    p.add_argument("--json", action="store_true", help="one JSON line instead of the table")
    args = p.parse_args(argv)
    os.environ.setdefault("RAYON_NUM_THREADS", str(args.threads))

    import numpy as np

    import hydroarm
    from hydroarm import charts
    from hydroarm.cli_chart import grid_axes
    from hydroarm.workspace import workspace

    arm = hydroarm.Arm.preset(args.arm)
    ws = workspace(arm)
    side = 1.0 if ws.extremes["max_reach"]["x"] >= 0 else -1.0
    reach, height = grid_axes(ws.boundary * np.array([side, 1.0]), args.grid)

    def median(f):
        """Medians of the wall time and of the process's CPU time (all its threads),
        which a shared machine's other load disturbs less."""
        wall, cpu = [], []
        for _ in range(args.repeat):
            t, c = time.perf_counter(), time.process_time()
            f()
            wall.append(time.perf_counter() - t)
            cpu.append(time.process_time() - c)
        return statistics.median(wall), statistics.median(cpu)

    res = arm.lift_capacity(reach[None, :], height[:, None], errors="nan")
    res = charts._unpack(res)[0]
    cases = {
        "lift_capacity_batch_s": lambda: arm.lift_capacity(reach[None, :], height[:, None], errors="nan"),
        "load_chart_front_s": lambda: charts.load_chart(arm, reach, height, slews={"front": 0.0}, workspace=ws),
    }
    if not args.no_maps:
        cases["force_map_s"] = lambda: charts.force_map(arm, reach, height, payload=100.0, workspace=ws)
        if arm.links >= 2:
            cases["digging_curves_41_s"] = lambda: charts.digging_curves(arm)
    out = {"arm": arm.name, "grid": f"{args.grid}x{args.grid}", "threads": os.environ["RAYON_NUM_THREADS"],
           "reachable": int(np.isfinite(np.asarray(res["capacity"], dtype=float)).sum()),
           "version": hydroarm.__version__}
    for key, f in cases.items():
        f()  # warm up
        out[key], out[key[:-2] + "_cpu_s"] = median(f)
    if args.json:
        print(json.dumps(out))
    else:
        print(f"{out['arm']}, {out['grid']} grid ({out['reachable']} points reachable), "
              f"RAYON_NUM_THREADS={out['threads']}, median of {args.repeat} (wall, CPU):")
        for key in cases:
            print(f"  {key[:-2]:<22} {out[key]:8.3f} s  {out[key[:-2] + '_cpu_s']:8.3f} s CPU")
    return 0


if __name__ == "__main__":
    sys.exit(main())
