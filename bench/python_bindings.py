#!/usr/bin/env python3
"""The Python module's costs, each as a ratio to the C++ doing the same work in the same script:

- nav4d.run on the built-in walk against the CLI's `nav4d run` (the same work; the CLI's process
  start and the module's import counted separately, cold);
- the streaming positioner one sample per call, and as array pushes, against the C++ batch
  run_positioning over the same walk;
- the stereo matcher on NumPy images against the C++ matcher's own time of the same call.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_bindings.py [--repeat 5] [--cli build/apps/nav4d/nav4d]

Figures and the machine are in docs/benchmarks.md ("Python").
"""

import argparse
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]


def timed(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), times


def cpu_features():
    flags = set()
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("flags"):
                flags = set(line.split(":", 1)[1].split())
                break
        model = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    except OSError:
        model = "?"
    return model, [f for f in ("avx2", "avx512f", "avx512_vpopcntdq") if f in flags]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--cli", default=str(ROOT / "build/apps/nav4d/nav4d"))
    ap.add_argument("--data", default=os.environ.get("NAV4D_DATA_DIR", str(ROOT / ".." / "shared" / "data")))
    args = ap.parse_args()

    t0 = time.perf_counter()
    import numpy as np

    import nav4d
    import_s = time.perf_counter() - t0
    model, feats = cpu_features()
    print(f"machine: {model}, {os.cpu_count()} cores, {' '.join(feats) or 'no AVX2'}; python {sys.version.split()[0]}")
    print(f"import nav4d (with numpy), cold: {import_s * 1e3:.0f} ms")

    # 1. nav4d run on the built-in walk: the CLI (a process per call) against nav4d.run, alternating,
    # each into a fresh folder; the ratio of each pair, then its median.
    with tempfile.TemporaryDirectory() as tmp:
        first = time.perf_counter()
        nav4d.run(out=f"{tmp}/first")
        first_s = time.perf_counter() - first
        py, cli, ratios = [], [], []
        for i in range(args.repeat):
            t0 = time.perf_counter()
            nav4d.run(out=f"{tmp}/py{i}")
            t1 = time.perf_counter()
            subprocess.run([args.cli, "run", "--quiet", "--out", f"{tmp}/cli{i}"], check=True, stdout=subprocess.DEVNULL)
            t2 = time.perf_counter()
            py.append(t1 - t0)
            cli.append(t2 - t1)
            ratios.append((t1 - t0) / (t2 - t1))
        noop_s, _ = timed(lambda: subprocess.run([args.cli, "--version"], check=True, stdout=subprocess.DEVNULL),
                          args.repeat)
    print(f"run, built-in walk with stereo, perception and report ({args.repeat} alternating pairs): nav4d.run "
          f"median {statistics.median(py) * 1e3:.0f} ms (first call {first_s * 1e3:.0f} ms), CLI "
          f"{statistics.median(cli) * 1e3:.0f} ms (of which process start {noop_s * 1e3:.0f} ms); nav4d.run / CLI: "
          f"median {statistics.median(ratios):.3f}, range {min(ratios):.3f} .. {max(ratios):.3f}")

    # 2. Streaming: one sample per call, and arrays, against the C++ batch over the same samples.
    rec = nav4d.sim.walk(seed=1, duration_s=600.0, with_mag=False)
    n = len(rec)
    settings = {}
    batch_s, _ = timed(lambda: nav4d.imu.run_positioning(rec, **settings), args.repeat)
    rows = [(int(t), *g, *a) for t, g, a in zip(rec.imu_t_ns, rec.gyro_radps.tolist(), rec.accel_mps2.tolist())]

    def per_call():
        p = nav4d.imu.Positioner(rec.rate_hz, noise=rec.noise, **settings)
        push = p.push
        for row in rows:
            push(*row)
        p.finish()
        p.poses()

    def arrays():
        p = nav4d.imu.Positioner(rec.rate_hz, noise=rec.noise, **settings)
        p.push_arrays(rec.imu_t_ns, rec.gyro_radps, rec.accel_mps2)
        p.finish()
        p.poses()

    call_s, _ = timed(per_call, args.repeat)
    array_s, _ = timed(arrays, args.repeat)
    print(f"positioner over {n} samples (600 s walk, 6-axis): C++ batch {n / batch_s / 1e6:.2f} M samples/s; "
          f"Python one sample per call {n / call_s / 1e6:.2f} M samples/s ({call_s / batch_s:.2f} x the batch's "
          f"time); arrays {n / array_s / 1e6:.2f} M samples/s ({array_s / batch_s:.3f} x)")

    # 3. Stereo: the call from Python against the matcher's own time inside it.
    scene = pathlib.Path(args.data) / "middlebury-2014-trainingQ/MiddEval3/trainingQ/Adirondack"
    if (scene / "im0.png").exists():
        left, right, calib = nav4d.stereo.read_pair(scene / "im0.png", scene / "im1.png", scene / "calib.txt")
        m = nav4d.stereo.Matcher(num_disparities=calib.ndisp + (-calib.ndisp % 16))
        cold = time.perf_counter()
        m.match(left, right)
        cold_s = time.perf_counter() - cold
        walls, inner = [], []
        for _ in range(max(args.repeat, 10)):
            t0 = time.perf_counter()
            m.match(left, right)
            walls.append(time.perf_counter() - t0)
            inner.append(m.last["compute_ms"] * 1e-3)
        w, c = statistics.median(walls), statistics.median(inner)
        print(f"stereo {left.shape[1]}x{left.shape[0]} from NumPy: {w * 1e3:.1f} ms per call (first call "
              f"{cold_s * 1e3:.1f} ms), the C++ matcher's own {c * 1e3:.1f} ms: {w / c:.3f} x")
    else:
        print(f"stereo: skipped, no scene at {scene}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
