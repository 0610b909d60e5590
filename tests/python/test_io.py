"""nav4d.io: recordings as views of the C++ buffers, trajectory files, readers' errors."""

import gc

import numpy as np
import pytest

import nav4d
from conftest import require_data


def test_recording_views_share_memory_and_keep_it_alive():
    rec = nav4d.sim.walk(seed=2, duration_s=10.0)
    g = rec.gyro_radps
    assert g.shape == (len(rec), 3) and g.dtype == np.float64 and not g.flags.writeable
    assert not g.flags.owndata  # a view, no copy
    assert np.shares_memory(rec.gyro_radps, rec.gyro_radps)
    t = rec.imu_t_ns
    first = g[0].copy()
    del rec
    gc.collect()
    assert np.array_equal(g[0], first)  # the recording lives as long as its views
    assert (np.diff(t) > 0).all()


def test_reads_an_asl_folder_as_the_cli_does(cli, tmp_path):
    folder = require_data("euroc-v1-02-imu-window/real_data")
    rec = nav4d.io.read_recording(folder)
    assert rec.format == "asl"
    assert rec.rate_hz == pytest.approx(200.0, rel=1e-3)
    assert rec.noise is None or rec.noise["gyro_noise_density"] > 0  # sensor.yaml may omit it
    truth = rec.truth
    assert truth["p_world"].shape == (len(truth["t_ns"]), 3)
    np.testing.assert_allclose(np.linalg.norm(truth["q_wxyz"], axis=1), 1.0, atol=1e-9)
    # The same samples the CLI reads: the run's sample count.
    out = tmp_path / "run"
    cli("run", folder, "--c", "299792458", "--out", out, "--no-report", "--no-vision", "--no-perception", "--quiet")
    import json

    summary = json.loads((out / "summary.json").read_text())
    assert summary["samples"] == len(rec)


def test_trajectory_files_round_trip(tmp_path):
    poses, _ = nav4d.imu.run_positioning(nav4d.sim.walk(seed=2, duration_s=10.0))
    f = tmp_path / "t4d.csv"
    nav4d.io.write_trajectory4d(f, poses)
    back = nav4d.io.read_trajectory4d(f)
    assert len(back) == len(poses)
    assert np.array_equal(back["t_ns"], poses["t_ns"])
    for name in ("x", "y", "z", "qw", "gamma", "zeta", "psi_p"):  # the file's precision: 1e-6 and better
        np.testing.assert_allclose(back[name], poses[name], rtol=1e-9, atol=1e-6)
    tum = tmp_path / "t.tum"
    nav4d.io.write_tum(tum, poses)
    rows = np.loadtxt(tum)
    assert rows.shape == (len(poses), 8)
    np.testing.assert_allclose(rows[:, 1], poses["x"], atol=1e-6)
    np.testing.assert_allclose(rows[:, 7], poses["qw"], atol=1e-6)  # TUM: qx qy qz qw
    with pytest.raises(nav4d.InvalidArgument, match="expected a trajectory array"):
        nav4d.io.write_tum(tum, np.zeros((3, 8)))


def test_reader_errors_name_file_line_and_field(tmp_path):
    bad = tmp_path / "log.csv"
    bad.write_text(
        "Time (s),Gyroscope X (rad/s),Gyroscope Y (rad/s),Gyroscope Z (rad/s),Accelerometer X (m/s^2),"
        "Accelerometer Y (m/s^2),Accelerometer Z (m/s^2)\n0.0,0,0,0,0,0,9.8\n0.01,0,zero,0,0,0,9.8\n")
    with pytest.raises(nav4d.ParseError) as e:
        nav4d.io.read_recording(bad)
    assert e.value.file == str(bad) and e.value.line == 3
    assert str(bad) in str(e.value)
    assert isinstance(e.value, ValueError)
    with pytest.raises(nav4d.IoError) as e:
        nav4d.io.read_recording(tmp_path / "missing.csv")
    assert isinstance(e.value, OSError)
