"""nav4d.imu: the streaming positioner gives the batch run's poses, however the samples come."""

import numpy as np
import pytest

import nav4d


@pytest.fixture(scope="module")
def walk():
    return nav4d.sim.walk(seed=3, duration_s=40.0)


@pytest.fixture(scope="module")
def batch(walk):
    poses, stats = nav4d.imu.run_positioning(walk)
    return poses, stats


def test_pose_array_has_the_documented_fields(batch):
    poses, stats = batch
    assert poses.dtype == nav4d.imu.POSE_DTYPE
    for f in ("t_ns", "x", "y", "z", "vx", "qw", "speed", "gamma", "zeta", "psi", "phi_p", "flags"):
        assert f in poses.dtype.names
    assert stats["imu_samples"] == len(poses)
    # zeta = c (t - t0) at the default c = 1 m/s; Gamma >= 1; speed = |v|.
    np.testing.assert_allclose(poses["zeta"], (poses["t_ns"] - poses["t_ns"][0]) * 1e-9, atol=1e-9)
    assert (poses["gamma"] >= 1.0).all()
    v = np.stack([poses["vx"], poses["vy"], poses["vz"]], axis=1)
    np.testing.assert_allclose(poses["speed"], np.linalg.norm(v, axis=1), rtol=1e-12, atol=1e-15)


def test_one_sample_per_call_equals_the_batch(walk, batch):
    p = nav4d.imu.Positioner(walk.rate_hz, noise=walk.noise)
    t, g, a = walk.imu_t_ns, walk.gyro_radps, walk.accel_mps2
    mt, mf = walk.mag_t_ns, walk.mag_ut
    j = 0
    out = []
    for i in range(len(t)):
        while j < len(mt) and mt[j] <= t[i]:
            p.push_mag(int(mt[j]), *mf[j])
            j += 1
        p.push(int(t[i]), *g[i], *a[i])
        if i % 1000 == 0:
            out.append(p.poses())  # drained while streaming
    p.finish()
    out.append(p.poses())
    poses = np.concatenate(out)
    assert np.array_equal(poses, batch[0])


def test_array_pushes_in_chunks_equal_the_batch(walk, batch):
    p = nav4d.imu.Positioner(walk.rate_hz, noise=walk.noise)
    t, g, a = walk.imu_t_ns, walk.gyro_radps, walk.accel_mps2
    mt, mf = walk.mag_t_ns, walk.mag_ut
    cuts = [0, 7, 1500, 1501, 4000, len(t)]
    for lo, hi in zip(cuts[:-1], cuts[1:]):
        # Magnetometer samples up to the chunk's last IMU stamp (the rest come with the next chunk).
        mlo = np.searchsorted(mt, t[lo - 1], side="right") if lo > 0 else 0
        mhi = np.searchsorted(mt, t[hi - 1], side="right")
        p.push_arrays(t[lo:hi], g[lo:hi], a[lo:hi], mt[mlo:mhi], mf[mlo:mhi])
    p.finish()
    assert np.array_equal(p.poses(), batch[0])


def test_settings_are_keywords_with_units(walk):
    poses, _ = nav4d.imu.run_positioning(walk, c_mps=299792458.0, mode="ahrs", frame="ned")
    assert poses["zeta"][-1] == pytest.approx((poses["t_ns"][-1] - poses["t_ns"][0]) * 1e-9 * 299792458.0)
    with pytest.raises(nav4d.InvalidArgument, match="unknown setting 'c'"):
        nav4d.imu.run_positioning(walk, c=2.0)
    with pytest.raises(nav4d.InvalidArgument, match="mode: is 'kalman': expected ins or ahrs"):
        nav4d.imu.Positioner(200.0, mode="kalman")
    with pytest.raises(nav4d.InvalidArgument, match="c_mps: is a str: expected a float"):
        nav4d.imu.Positioner(200.0, c_mps="fast")


def test_superluminal_velocity_raises_and_clamp_flags(walk):
    # At c = 0.3 m/s a walk at 0.35-0.55 m/s passes c.
    with pytest.raises(nav4d.SuperluminalError) as e:
        nav4d.imu.run_positioning(walk, c_mps=0.3)
    assert e.value.c == 0.3 and e.value.speed >= 0.3
    poses, stats = nav4d.imu.run_positioning(walk, c_mps=0.3, superluminal="clamp")
    assert stats["superluminal_clamped"] > 0
    assert ((poses["flags"] & nav4d.imu.FLAG_SUPERLUMINAL) != 0).sum() == stats["superluminal_clamped"]


def test_bad_samples_name_the_argument_and_leave_the_positioner_usable(walk):
    p = nav4d.imu.Positioner(walk.rate_hz)
    t = np.ascontiguousarray(walk.imu_t_ns[:100])
    g = np.array(walk.gyro_radps[:100])
    a = np.array(walk.accel_mps2[:100])
    bad = g.copy()
    bad[5, 1] = np.nan
    with pytest.raises(nav4d.InvalidArgument, match=r"gyro_radps\[5, 1\] is nan"):
        p.push_arrays(t, bad, a)
    with pytest.raises(nav4d.InvalidArgument, match="expected a float64 array of shape"):
        p.push_arrays(t, g.astype(np.float32), a)
    with pytest.raises(nav4d.InvalidArgument, match="rows are not contiguous"):
        p.push_arrays(t, np.asfortranarray(g), a)
    with pytest.raises(nav4d.InvalidArgument, match=r"shape \(100, 3\)"):
        p.push_arrays(t, g[:50], a)
    with pytest.raises(nav4d.InvalidArgument, match="int64"):
        p.push_arrays(t.astype(np.float64), g, a)
    with pytest.raises(nav4d.InvalidArgument, match="must increase strictly"):
        p.push_arrays(t[::-1].copy(), g, a)
    with pytest.raises(nav4d.InvalidArgument, match="non-finite"):
        p.push(int(t[0]), float("inf"), 0.0, 0.0, 0.0, 0.0, 9.8)
    p.push_arrays(t, g, a)  # nothing of the bad calls was pushed
    assert p.stats["imu_samples"] == 100
    with pytest.raises(nav4d.InvalidArgument, match="increase strictly"):
        p.push(int(t[50]), 0.0, 0.0, 0.0, 0.0, 0.0, 9.8)
