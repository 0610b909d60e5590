#!/usr/bin/env python3
"""Plans a robot's path in space-time across a corridor with two moving obstacles, and plots the
path in x-y and x-t (with matplotlib; otherwise prints where the robot waits).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/plan_around_obstacles.py [--out plan.png]
"""

import argparse
import sys

import numpy as np

import nav4d

SCENARIO = {
    "map": {"resolution": 0.25, "origin": [0.0, 0.0], "grid": ["." * 48] * 16},
    "robot": {"radius": 0.2, "max_speed": 0.8, "max_accel": 1.0},
    "start": [0.5, 2.0],
    "goal": [11.5, 2.0],
    "c": 1.0,
    "obstacles": [
        {"id": "cart", "radius": 0.4, "waypoints": [[0.0, 4.0, 3.9], [12.0, 4.0, 0.1]]},
        {"id": "walker", "radius": 0.3, "waypoints": [[0.0, 11.0, 2.0], [30.0, 1.0, 2.0]]},
    ],
}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="nav4d-plan.png")
    args = ap.parse_args()
    scenario = nav4d.planning.scenario_from_dict(SCENARIO)
    plan = nav4d.planning.plan(scenario)
    traj = plan["trajectory"]
    print(f"arrives at {plan['arrival_time']:.2f} s over {plan['length_m']:.2f} m, closest approach to a moving "
          f"obstacle {plan['min_clearance_dynamic_m']:.2f} m, planned in {plan['planning_ms']:.1f} ms")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        slow = traj[np.hypot(traj[:, 3], traj[:, 4]) < 0.05, 0]
        print("matplotlib is not installed (Debian: python3-matplotlib);",
              f"the robot is (nearly) at rest for {len(slow) * 0.05:.1f} s of the plan")
        return 0
    fig, (xy, xt) = plt.subplots(1, 2, figsize=(12, 4))
    xy.plot(traj[:, 1], traj[:, 2], "C0", label="robot")
    times = traj[:: max(1, len(traj) // 20), 0]
    for i, o in enumerate(SCENARIO["obstacles"]):
        pos = np.array([scenario.obstacle_positions(float(t))[i] for t in times])
        xy.plot(pos[:, 0], pos[:, 1], "--", color=f"C{i + 1}", label=o["id"])
        xt.plot(pos[:, 0], times, "--", color=f"C{i + 1}", label=o["id"])
    xt.plot(traj[:, 1], traj[:, 0], "C0", label="robot")
    xy.set_aspect("equal")
    xy.set_xlabel("x, m")
    xy.set_ylabel("y, m")
    xt.set_xlabel("x, m")
    xt.set_ylabel("t, s (zeta / c)")
    xy.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
