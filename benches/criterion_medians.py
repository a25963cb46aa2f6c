"""Prints the median (and its 95% interval) of every criterion benchmark of
the last run, from target/criterion/**/new/estimates.json, as a Markdown
table. Criterion's console line shows the mean; on a noisy machine the
median is the steadier figure.

    python3 benches/criterion_medians.py [target/criterion]
"""

from __future__ import annotations

import json
import sys
from pathlib import Path


def fmt(ns: float) -> str:
    for unit, f in (("s", 1e9), ("ms", 1e6), ("µs", 1e3)):
        if ns >= f:
            return f"{ns / f:.3g} {unit}"
    return f"{ns:.3g} ns"


def main() -> None:
    root = Path(sys.argv[1] if len(sys.argv) > 1 else "target/criterion")
    rows = []
    for est in sorted(root.glob("**/new/estimates.json")):
        bench = json.loads((est.parent / "benchmark.json").read_text())
        med = json.loads(est.read_text())["median"]
        ci = med["confidence_interval"]
        rows.append((bench["full_id"], med["point_estimate"], ci["lower_bound"], ci["upper_bound"]))
    print("| benchmark | median | 95% interval |")
    print("|---|---:|---|")
    for name, m, lo, hi in rows:
        print(f"| {name} | {fmt(m)} | {fmt(lo)} – {fmt(hi)} |")


if __name__ == "__main__":
    main()
