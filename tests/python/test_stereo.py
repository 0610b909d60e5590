"""nav4d.stereo: the matcher on NumPy images equals the CLI's, in place and without copies."""

import numpy as np
import pytest

import nav4d
from conftest import require_data

SCENE = "middlebury-2014-trainingQ/MiddEval3/trainingQ/Adirondack"


@pytest.fixture(scope="module")
def pair():
    d = require_data(SCENE)
    return nav4d.stereo.read_pair(d / "im0.png", d / "im1.png", d / "calib.txt")


def test_matcher_equals_the_cli(cli, pair, tmp_path):
    d = require_data(SCENE)
    left, right, calib = pair
    assert left.dtype == np.uint8 and left.shape[2] == 3
    cli("stereo", "--left", d / "im0.png", "--right", d / "im1.png", "--calib", d / "calib.txt", "--out", tmp_path,
        "--quiet")
    expected = nav4d.stereo.read_pfm(tmp_path / "disparity.pfm")
    m = nav4d.stereo.Matcher(num_disparities=calib.ndisp + (-calib.ndisp % 16))
    disp = m.match(left, right)
    assert disp.dtype == np.float32 and disp.shape == left.shape[:2]
    assert np.array_equal(disp, expected)
    assert 0.5 < m.last["valid_share"] <= 1.0
    # Depth: B f / (d + doffs) where valid, inf elsewhere.
    depth = nav4d.stereo.depth_from_disparity(disp, calib)
    ok = np.isfinite(disp)
    np.testing.assert_allclose(depth[ok], calib.baseline_m * calib.f / (disp[ok] + calib.doffs), rtol=1e-6)
    assert np.isinf(depth[~ok]).all()


def test_images_are_read_in_place_rows_may_be_padded(pair):
    left, right, _ = pair
    gray_l = np.ascontiguousarray(left[:, :, 1])
    gray_r = np.ascontiguousarray(right[:, :, 1])
    m = nav4d.stereo.Matcher(num_disparities=64)
    a = m.match(gray_l, gray_r)
    # A crop of a wider image (rows at a larger stride) is matched without a copy.
    wide_l = np.zeros((gray_l.shape[0], gray_l.shape[1] + 13), np.uint8)
    wide_r = wide_l.copy()
    wide_l[:, : gray_l.shape[1]] = gray_l
    wide_r[:, : gray_r.shape[1]] = gray_r
    b = m.match(wide_l[:, : gray_l.shape[1]], wide_r[:, : gray_r.shape[1]])
    assert np.array_equal(a, b)


def test_bad_images_say_what_is_wrong(pair):
    left, right, _ = pair
    m = nav4d.stereo.Matcher(num_disparities=64)
    with pytest.raises(nav4d.InvalidArgument, match="left: is a float32 array"):
        m.match(left.astype(np.float32), right)
    with pytest.raises(nav4d.InvalidArgument, match="left: its rows are not contiguous"):
        m.match(left[:, ::2], right[:, ::2])
    with pytest.raises(nav4d.InvalidArgument, match="left: is a list"):
        m.match([[1, 2]], right)
    with pytest.raises(nav4d.InvalidArgument):
        m.match(left, right[:-1])  # sizes differ: the matcher's own check
    with pytest.raises(nav4d.InvalidArgument, match="unknown setting 'disparities'"):
        nav4d.stereo.Matcher(disparities=64)


def test_files_round_trip(tmp_path, pair):
    left, _, calib = pair
    disp = np.full(left.shape[:2], np.inf, np.float32)
    disp[100:200, 100:300] = 20.5
    nav4d.stereo.write_pfm(tmp_path / "d.pfm", disp)
    assert np.array_equal(nav4d.stereo.read_pfm(tmp_path / "d.pfm"), disp)
    depth = nav4d.stereo.depth_from_disparity(disp, calib)
    assert nav4d.stereo.write_ply(tmp_path / "c.ply", depth, left, calib) == 100 * 200
    nav4d.stereo.write_depth_png(tmp_path / "d.png", depth)
    assert (tmp_path / "d.png").stat().st_size > 0
    c = nav4d.stereo.StereoCalib(f=500.0, cx0=320.0, cy=240.0, baseline_m=0.1)
    assert c.depth_of(50.0) == pytest.approx(1.0)
