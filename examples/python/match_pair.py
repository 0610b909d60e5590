#!/usr/bin/env python3
"""Matches a rectified stereo pair with nav4d's semi-global matcher and shows the disparity
(a PNG with matplotlib, otherwise the figures and a PFM).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/match_pair.py [SCENE_FOLDER] [--out disparity.png]

SCENE_FOLDER holds im0.png, im1.png and calib.txt (MiddEval3); default: Adirondack from
$NAV4D_DATA_DIR (../shared/data). Exits with 77 (skipped) when the scene is not there.
"""

import argparse
import os
import pathlib
import sys

import numpy as np

import nav4d


def main() -> int:
    data = pathlib.Path(os.environ.get("NAV4D_DATA_DIR", pathlib.Path(__file__).parents[2] / ".." / "shared" / "data"))
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scene", nargs="?", default=data / "middlebury-2014-trainingQ/MiddEval3/trainingQ/Adirondack")
    ap.add_argument("--out", default="nav4d-disparity.png")
    args = ap.parse_args()
    scene = pathlib.Path(args.scene)
    if not (scene / "im0.png").exists():
        print(f"skipped: no stereo scene at {scene} (set NAV4D_DATA_DIR or pass a folder)")
        return 77
    left, right, calib = nav4d.stereo.read_pair(scene / "im0.png", scene / "im1.png", scene / "calib.txt")
    ndisp = calib.ndisp + (-calib.ndisp % 16)  # the CLI's rounding to a multiple of 16
    matcher = nav4d.stereo.Matcher(num_disparities=ndisp)
    disparity = matcher.match(left, right)
    depth = nav4d.stereo.depth_from_disparity(disparity, calib)
    valid = np.isfinite(disparity)
    print(f"{scene.name}: {left.shape[1]}x{left.shape[0]}, {ndisp} disparities, valid {100 * valid.mean():.1f} %, "
          f"{matcher.last['compute_ms']:.1f} ms; median depth {np.median(depth[valid]):.2f} m")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        out = pathlib.Path(args.out).with_suffix(".pfm")
        nav4d.stereo.write_pfm(out, disparity)
        print(f"matplotlib is not installed (Debian: python3-matplotlib); wrote {out}")
        return 0
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4))
    a.imshow(left[:, :, ::-1])
    a.set_title("left")
    im = b.imshow(np.where(valid, disparity, np.nan), cmap="magma")
    b.set_title("disparity, px (invalid: blank)")
    fig.colorbar(im, ax=b)
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
