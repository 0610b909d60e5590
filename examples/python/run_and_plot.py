#!/usr/bin/env python3
"""Runs nav4d on a recording (default: the built-in simulated walk) and plots the Schlingel angles
and the speed over time. Without matplotlib it prints the figures instead.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/run_and_plot.py [RECORDING] [--c C] [--out FIGURE.png]
"""

import argparse
import sys

import numpy as np

import nav4d


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("recording", nargs="?", help="ASL folder, CSV log, BROAD .hdf5 (default: the built-in walk)")
    ap.add_argument("--c", type=float, default=1.0, help="speed of light, m/s (SI: 299792458)")
    ap.add_argument("--out", default="nav4d-angles.png", help="the figure to write")
    args = ap.parse_args()

    result = nav4d.run(args.recording, c_mps=args.c, perception=False)
    poses, summary = result["trajectory"], result["summary"]
    t = (poses["t_ns"] - poses["t_ns"][0]) * 1e-9
    print(f"{summary['recording']['source']}: {summary['samples']} samples, {summary['distance_m']:.1f} m, "
          f"top speed {summary['top_speed_mps']:.2f} m/s, Gamma max {summary['gamma_max']:.6f}")
    accuracy = summary.get("accuracy")
    if accuracy and "ate_m" in accuracy:
        print(f"ATE against the truth: {accuracy['ate_m']['rmse']:.3f} m = "
              f"{accuracy['ate_percent_of_distance']:.2f} % of the distance")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed (Debian: python3-matplotlib); the angles at the end:",
              {k: float(np.degrees(poses[k][-1])) for k in ("psi", "theta", "phi", "psi_p", "theta_p", "phi_p")})
        return 0
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(9, 6))
    for k, label in (("psi", "ψ yaw"), ("theta", "θ pitch"), ("phi", "φ roll"), ("psi_p", "ψ'"), ("theta_p", "θ'"),
                     ("phi_p", "φ'")):
        ax1.plot(t, np.degrees(poses[k]), label=label, lw=0.8)
    ax1.set_ylabel("angle, deg")
    ax1.legend(ncol=6, fontsize=8)
    ax1.set_title("Schlingel angles (spatial and temporal-shifted, Eq. 11)")
    ax2.plot(t, poses["speed"], lw=0.8)
    ax2.set_ylabel("speed, m/s")
    ax2.set_xlabel("t, s")
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
