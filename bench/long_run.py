#!/usr/bin/env python3
"""Memory and time of `nav4d run` as the recording grows: the built-in walk at SI c with every
output (trajectory files, summary, pictures, report) and --smooth, for each duration given; the
process's resident size sampled every 0.2 s from /proc, its peak (VmHWM) and its wall time. The
wall time's ratio to the shortest duration's, per hour of walk, shows whether the run is linear;
the RSS over time whether memory stays flat.

    /usr/bin/python3 bench/long_run.py [--cli build/apps/nav4d/nav4d] [--durations 3600,86400]
        [--no-smooth] [--samples]

Figures and the machine are in docs/benchmarks.md ("Runs of any length").
"""

import argparse
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]


def status_kb(pid, field):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith(field + ":"):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def run_once(cli, duration, smooth, out):
    cmd = [cli, "run", "--duration", str(duration), "--c", "299792458", "--quiet", "--out", str(out)]
    if smooth:
        cmd.append("--smooth")
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    samples = []  # (s since start, RSS MB)
    peak_kb = 0
    while proc.poll() is None:
        rss = status_kb(proc.pid, "VmRSS")
        hwm = status_kb(proc.pid, "VmHWM")
        if rss is not None:
            samples.append((time.perf_counter() - t0, rss / 1024.0))
        if hwm is not None:
            peak_kb = max(peak_kb, hwm)
        time.sleep(0.2)
    wall = time.perf_counter() - t0
    err = proc.stderr.read().decode()
    if proc.returncode != 0:
        sys.exit(f"long_run: '{' '.join(cmd)}' exited {proc.returncode}: {err}")
    return wall, peak_kb / 1024.0, samples


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cli", default=str(ROOT / "build/apps/nav4d/nav4d"))
    ap.add_argument("--durations", default="3600,86400", help="walk lengths, s, comma separated")
    ap.add_argument("--no-smooth", action="store_true", help="without the backward pass")
    ap.add_argument("--samples", action="store_true", help="print the RSS samples over time")
    args = ap.parse_args()
    if not os.access(args.cli, os.X_OK):
        sys.exit(f"long_run: no nav4d executable at {args.cli} (build first: bash scripts/build.sh)")
    durations = [float(d) for d in args.durations.split(",")]
    rows = []
    with tempfile.TemporaryDirectory(prefix="nav4d-long-run-") as tmp:
        for d in durations:
            out = pathlib.Path(tmp) / f"run-{int(d)}"
            wall, peak, samples = run_once(args.cli, d, not args.no_smooth, out)
            size = sum(f.stat().st_size for f in out.rglob("*") if f.is_file()) / 1e6
            # Memory after the first tenth of the run against its end: flat if close.
            later = [m for t, m in samples if t >= 0.1 * wall]
            rows.append((d, wall, peak, min(later) if later else peak, max(later) if later else peak, size))
            if args.samples:
                step = max(1, len(samples) // 40)
                print(f"RSS of the {d:.0f} s run (s, MB): " +
                      ", ".join(f"{t:.0f}:{m:.0f}" for t, m in samples[::step]))
            shutil.rmtree(out)
    base_d, base_wall = rows[0][0], rows[0][1]
    print(f"nav4d run --c 299792458{'' if args.no_smooth else ' --smooth'} (all outputs), built-in walk")
    print(f"{'walk':>10} {'samples':>10} {'wall s':>8} {'x first':>8} {'x length':>9} {'peak MB':>8} "
          f"{'RSS after 10% MB':>17} {'output MB':>10}")
    for d, wall, peak, lo, hi, size in rows:
        print(f"{d / 3600:>8.2f} h {d * 200:>10.0f} {wall:>8.1f} {wall / base_wall:>8.2f} {d / base_d:>9.1f} "
              f"{peak:>8.0f} {lo:>8.0f}..{hi:<8.0f} {size:>10.0f}")


if __name__ == "__main__":
    main()
