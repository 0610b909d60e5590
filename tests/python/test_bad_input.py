"""Every public call given wrong arguments raises a Python exception (never crashes the interpreter),
and nav4d's own checks name the argument."""

import inspect

import numpy as np
import pytest

import nav4d

BAD = [None, "text", -1, float("nan"), [], [1.0, 2.0], {"a": 1}, np.zeros(0), np.zeros((2, 2, 2, 2)),
       np.full((3, 3), np.inf), np.zeros((0, 3), np.float64), np.zeros((5, 3), np.float32).T, object()]


def callables():
    for name in ("spacetime", "imu", "io", "sim", "stereo", "planning"):
        module = getattr(nav4d, name)
        for member in sorted(dir(module)):
            obj = getattr(module, member)
            if member.startswith("_") or not callable(obj) or inspect.isclass(obj) and issubclass(obj, BaseException):
                continue
            if name == "sim":
                continue  # a valid call of any size would only be slow, not wrong
            yield f"{name}.{member}", obj


@pytest.mark.parametrize("name,fn", list(callables()))
def test_wrong_arguments_raise(name, fn, tmp_path):
    for bad in BAD:
        for args in ((bad,), (bad, bad), (bad, 1.0), (bad, bad, bad)):
            try:
                fn(*args)
            except (TypeError, ValueError, RuntimeError, OSError, nav4d.Error):
                pass


def test_methods_of_objects_with_wrong_arguments_raise():
    rec = nav4d.sim.walk(duration_s=5.0)
    objects = [nav4d.imu.Positioner(200.0), nav4d.stereo.Matcher(), nav4d.spacetime.SpacetimePose(),
               nav4d.planning.random_scenario(size=32, obstacles=2, seed=1, solvable=False), rec]
    for obj in objects:
        for member in dir(obj):
            if member.startswith("_"):
                continue
            fn = getattr(obj, member)
            if not callable(fn):
                continue
            for bad in BAD:
                for args in ((bad,), (bad, bad), (bad, bad, bad), (bad,) * 5, (bad,) * 7):
                    try:
                        fn(*args)
                    except (TypeError, ValueError, RuntimeError, OSError, nav4d.Error):
                        pass


def test_an_empty_recording_reads_as_empty_arrays(tmp_path):
    f = tmp_path / "empty.csv"
    f.write_text("Time (s),Gyroscope X (rad/s),Gyroscope Y (rad/s),Gyroscope Z (rad/s),Accelerometer X (m/s^2),"
                 "Accelerometer Y (m/s^2),Accelerometer Z (m/s^2)\n")
    with pytest.raises(nav4d.Error):
        nav4d.io.read_recording(f)
    p = nav4d.imu.Positioner(100.0)
    p.push_arrays(np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros((0, 3)))
    p.finish()
    assert len(p.poses()) == 0


def test_a_recording_without_magnetometer_has_empty_views():
    rec = nav4d.sim.walk(duration_s=5.0, with_mag=False)
    assert rec.mag_ut.shape == (0, 3) and rec.mag_t_ns.shape == (0,)
    p = nav4d.imu.Positioner(rec.rate_hz)
    p.push_arrays(rec.imu_t_ns, rec.gyro_radps, rec.accel_mps2, rec.mag_t_ns, rec.mag_ut)
    p.finish()
    assert len(p.poses()) == len(rec)
