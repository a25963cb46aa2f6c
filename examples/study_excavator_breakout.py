"""Worked example: the compact excavator's bucket, for the largest breakout
force at a minimum reach. Two numbers move: the coupler pin K's height in
the bucket's frame (the linkage's lever on the bucket) and the bucket's
length to its tip M; the maximum reach must be at least 3.95 m (the preset:
3.88 m), and the linkage's coupler triangle must keep a transmission angle
of at least 0.3 rad over the whole stroke range. scipy's COBYLA.

    python examples/study_excavator_breakout.py

The breakout force is ISO 6015's: the force at the bucket's tip M of the
bucket cylinder extending at its relief pressure, the other cylinders
locked (``hydraulic`` of Arm.digging_force); ``force``, printed alongside,
is what the machine can apply with every other limit counted (the boom and
stick cylinders holding the reaction, tipping, slipping). The pose puts M at
2.43 m in front of the slew axis, 0.15 m below the ground, with the bucket's
pitch −1.89 rad, solved for each design. A longer bucket reaches further
but has less force at its tip; a higher K gives more lever, until the
coupler's triangle flattens. The reach is the workspace's (hydroarm.workspace
on a coarse grid of 9 strokes per cylinder: each design costs about 0.1 s).
Designs whose linkage cannot close are penalised (and listed).
"""

import hydroarm
from hydroarm import study

PARAMETERS = ["links.bucket.points.K.1", "links.bucket.points.M.0"]
BOUNDS = [(0.12, 0.36), (0.50, 0.75)]  # m, bucket frame (the preset: K.1 = 0.164, M.0 = 0.567)
POSE = {"target": [2.4267, 0.0, -0.1465], "pitch": -1.8912}
METRICS = [("breakout_force", POSE), ("workspace", {"samples": 9, "edge_samples": 61}),
           ("min_transmission_angle", {"over": "strokes"})]
REACH = 3.95  # m
MU = 0.3  # rad


def main() -> None:
    arm = hydroarm.Arm.preset("compact-excavator")
    start = [study.parameter(arm, name).value for name in PARAMETERS]
    base = study.run_study(arm, PARAMETERS, METRICS, [start], workers=1).iloc[0]
    res = study.optimize_design(arm, PARAMETERS, BOUNDS, METRICS, "breakout_force.hydraulic", maximize=True,
                                constraints=[("workspace.max_reach", ">=", REACH),
                                             ("min_transmission_angle.bucket_linkage_coupler", ">=", MU)])
    k0, k1 = PARAMETERS
    print(f"start   K.y = {res.start[k0]:.4f} m, M.x = {res.start[k1]:.4f} m: breakout force {res.start_value / 1e3:.2f} kN "
          f"(the machine: {base['breakout_force.force'] / 1e3:.2f} kN, limited by {base['breakout_force.limit']}), "
          f"reach {base['workspace.max_reach']:.3f} m")
    print(f"optimum K.y = {res.x[k0]:.4f} m, M.x = {res.x[k1]:.4f} m: breakout force {res.value / 1e3:.2f} kN "
          f"({100 * (res.value / res.start_value - 1):+.1f} %; the machine: "
          f"{res.row['breakout_force.force'] / 1e3:.2f} kN, limited by {res.row['breakout_force.limit']}), "
          f"reach {res.row['workspace.max_reach']:.3f} m, coupler angle "
          f"{res.row['min_transmission_angle.bucket_linkage_coupler']:.3f} rad (constraints met: {res.feasible})")
    print(f"{res.evaluations} designs evaluated, {len(res.failures)} failed; scipy: {res.message}")
    for x, reason in res.failures[:3]:
        print(f"  failed: K.y = {x[k0]:.4f}, M.x = {x[k1]:.4f}: {reason[:120]}")


if __name__ == "__main__":
    main()
