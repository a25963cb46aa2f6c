"""Worked example: move the compact excavator's coupler pin K on the bucket
(its x and y in the bucket's frame, m) to maximise the breakout force at a
digging pose, keeping the maximum reach at least what the preset reaches
(less 1 cm), with scipy's COBYLA.

    python examples/study_excavator_breakout.py

The breakout force is what the bucket cylinder, extending at its relief
pressure, can push the bucket's tip M into the soil with, every other limit
counted (the boom and stick cylinders holding the reaction, tipping,
slipping: Arm.digging_force); the pose puts M at 2.43 m in front of the slew
axis, 0.15 m below the ground, with the bucket's pitch −1.89 rad (the
preset's pose at mid-stroke), solved for each design. The reach is the
workspace's (hydroarm.workspace, a coarse grid of 9 strokes per cylinder:
each design costs about 0.1 s). Designs whose linkage cannot close are
penalised (and listed).
"""

import hydroarm
from hydroarm import study

PARAMETERS = ["links.bucket.points.K.0", "links.bucket.points.K.1"]
BOUNDS = [(-0.10, 0.08), (0.10, 0.25)]  # m, bucket frame (the preset: K = (-0.014, 0.164))
POSE = {"target": [2.4267, 0.0, -0.1465], "pitch": -1.8912}
METRICS = [("breakout_force", POSE), ("workspace", {"samples": 9, "edge_samples": 61})]


def main() -> None:
    arm = hydroarm.Arm.preset("compact-excavator")
    start = [study.parameter(arm, name).value for name in PARAMETERS]
    base = study.run_study(arm, PARAMETERS, METRICS, [start], workers=1).iloc[0]
    reach = base["workspace.max_reach"] - 0.01
    res = study.optimize_design(arm, PARAMETERS, BOUNDS, METRICS, "breakout_force.force", maximize=True,
                                constraints=[("workspace.max_reach", ">=", reach)])
    k0, k1 = PARAMETERS
    print(f"start   K = ({res.start[k0]:.4f}, {res.start[k1]:.4f}) m: breakout force {res.start_value / 1e3:.2f} kN "
          f"(limited by {base['breakout_force.limit']}), reach {base['workspace.max_reach']:.3f} m")
    print(f"optimum K = ({res.x[k0]:.4f}, {res.x[k1]:.4f}) m: breakout force {res.value / 1e3:.2f} kN "
          f"({100 * (res.value / res.start_value - 1):+.1f} %, limited by {res.row['breakout_force.limit']}), "
          f"reach {res.row['workspace.max_reach']:.3f} m (at least {reach:.3f}: {res.feasible})")
    print(f"{res.evaluations} designs evaluated, {len(res.failures)} failed; scipy: {res.message}")
    for x, reason in res.failures[:3]:
        print(f"  failed: K = ({x[k0]:.4f}, {x[k1]:.4f}): {reason[:120]}")


if __name__ == "__main__":
    main()
