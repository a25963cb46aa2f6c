"""Worked example: move cylinder 1's pin C (l22) and cylinder 2's pin H (l23)
along the paper's boom to minimise cylinder 1's peak force along the paper's
tool-point path E(t) (§2.3 of the paper, solved for each design by inverse
kinematics), keeping loop 1's transmission angle at least 0.5 rad (28.6°)
along the path, with scipy's COBYLA.

    python examples/study_paper_optimize.py

l22 = B–C and l23 = B–H are distances from the boom pivot B (m); moving H
moves l21 = H–F with it (l23 + l21 = l2, the boom's length). Moving C out
lengthens cylinder 1's lever (less force) but flattens its triangle (a
smaller transmission angle): the constraint decides. The path starts with
both strokes at their lower limit, so C further in than 0.4 m, or H
nearer B than 0.2 m, asks for a stroke below the limit at t = 0: such
designs fail (they are penalised, and listed). A small study around the
optimum checks it.
"""

import numpy as np

import hydroarm
from hydroarm import study

PARAMETERS = ["l22", "l23"]
BOUNDS = [(0.40, 0.58), (0.20, 0.30)]  # m
PATH = {"trajectory": "paper_tool", "samples": 501}
METRICS = [("peak_force", dict(PATH, cylinders=["cylinder1"])), ("min_transmission_angle", PATH)]
MU_MIN = 0.5  # rad


def main() -> None:
    arm = hydroarm.Arm()  # the paper's arm: l22 = 0.4, l23 = 0.2
    res = study.optimize_design(arm, PARAMETERS, BOUNDS, METRICS, "peak_force.cylinder1",
                                constraints=[("min_transmission_angle.loop1", ">=", MU_MIN)])
    print(f"start   l22 = {res.start['l22']:.4f} m, l23 = {res.start['l23']:.4f} m: "
          f"peak cylinder-1 force {res.start_value:.1f} N")
    print(f"optimum l22 = {res.x['l22']:.4f} m, l23 = {res.x['l23']:.4f} m: "
          f"peak cylinder-1 force {res.value:.1f} N ({100 * (res.value / res.start_value - 1):+.1f} %), "
          f"loop 1's least transmission angle {res.row['min_transmission_angle.loop1']:.4f} rad "
          f"(at least {MU_MIN}: {res.feasible})")
    print(f"{res.evaluations} designs evaluated, {len(res.failures)} failed; scipy: {res.message}")
    for x, reason in res.failures[:3]:
        print(f"  failed: l22 = {x['l22']:.4f}, l23 = {x['l23']:.4f}: {reason[:120]}")
    # check: a 5 x 5 grid around the optimum; no working design there that
    # meets the constraint has a smaller peak force
    g = study.grid([res.x["l22"] + np.linspace(-0.01, 0.01, 5), res.x["l23"] + np.linspace(-0.01, 0.01, 5)])
    df = study.run_study(arm, PARAMETERS, METRICS, g, workers=1)
    ok = df[df.ok & (df["min_transmission_angle.loop1"] >= MU_MIN)]
    print(f"grid around it: {int(df.ok.sum())} of {len(df)} designs work, {len(ok)} meet the constraint; "
          f"their least peak force {ok['peak_force.cylinder1'].min():.1f} N")


if __name__ == "__main__":
    main()
