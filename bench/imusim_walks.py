#!/usr/bin/env python3
"""Position accuracy of `nav4d run` on walks of the independent simulator (../shared/tools/imusim.py,
not nav4d's: EuRoC ADIS16448 noise, stops every few metres, stairs): for each seed the walk is
written as an ASL folder, run causally and with --smooth (SI c, no report, no perception), and
summary.json's ATE after SE(3) alignment, as % of the distance, is collected. Issue 23 asks for
seeds 100-129 of 120 s at the default vmax: causal mean <= 0.41 %, --smooth mean <= 0.10 %.

    /usr/bin/python3 bench/imusim_walks.py [--cli build/apps/nav4d/nav4d] [--imusim PATH]
        [--first 100] [--seeds 30] [--duration 120] [-- extra nav4d run options]

The simulator is looked for at $NAV4D_DATA_DIR/../tools/imusim.py (NAV4D_DATA_DIR defaults to
../shared/data); without it the benchmark says so and exits 0. Figures in docs/benchmarks.md.
"""

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]


def default_imusim():
    data = pathlib.Path(os.environ.get("NAV4D_DATA_DIR", ROOT.parent / "shared" / "data"))
    return data.parent / "tools" / "imusim.py"


def run(cmd):
    proc = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if proc.returncode != 0:
        sys.exit(f"imusim_walks: '{' '.join(map(str, cmd))}' exited {proc.returncode}: {proc.stderr.strip()}")


def ate_percent(cli, walk, out, extra):
    run([cli, "run", str(walk), "--c", "299792458", "--no-report", "--no-perception", "--quiet", "--out", str(out)]
        + extra)
    with open(out / "summary.json") as f:
        s = json.load(f)
    acc = s.get("accuracy", {})
    if "ate_percent_of_distance" not in acc:
        sys.exit(f"imusim_walks: {out}/summary.json has no ATE: {acc.get('error', 'no accuracy section')}")
    return acc["ate_percent_of_distance"], s["distance_m"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cli", default=str(ROOT / "build" / "apps" / "nav4d" / "nav4d"))
    ap.add_argument("--imusim", default=str(default_imusim()))
    ap.add_argument("--first", type=int, default=100)
    ap.add_argument("--seeds", type=int, default=30)
    ap.add_argument("--duration", type=float, default=120.0)
    ap.add_argument("extra", nargs="*", help="options added to every nav4d run (after --)")
    a = ap.parse_args()
    if not pathlib.Path(a.imusim).is_file():
        print(f"imusim_walks: skipped: the simulator '{a.imusim}' is absent (set NAV4D_DATA_DIR or --imusim)")
        return 0
    if not pathlib.Path(a.cli).is_file():
        sys.exit(f"imusim_walks: no nav4d at '{a.cli}': build first (bash scripts/build.sh) or pass --cli")
    causal, smooth = [], []
    print(f"{'seed':>5} {'path_m':>8} {'causal_%':>9} {'smooth_%':>9}")
    with tempfile.TemporaryDirectory(prefix="nav4d_imusim_") as tmp:
        tmp = pathlib.Path(tmp)
        for seed in range(a.first, a.first + a.seeds):
            walk = tmp / f"walk{seed}"
            run([sys.executable, a.imusim, str(walk), "--seed", str(seed), "--duration", str(a.duration)])
            c, dist = ate_percent(a.cli, walk, tmp / f"c{seed}", a.extra)
            s, _ = ate_percent(a.cli, walk, tmp / f"s{seed}", ["--smooth"] + a.extra)
            causal.append(c)
            smooth.append(s)
            print(f"{seed:>5} {dist:>8.1f} {c:>9.3f} {s:>9.3f}", flush=True)
    for name, v, goal in (("causal", causal, 0.41), ("--smooth", smooth, 0.10)):
        print(f"{name}: mean {statistics.mean(v):.3f} %, median {statistics.median(v):.3f} %, "
              f"worst {max(v):.3f} % over {len(v)} seeds (issue 23's goal: mean <= {goal} %)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
