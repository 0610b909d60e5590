"""nav4d.run: the CLI's `nav4d run` as one call, with the same results."""

import json
import os
import pathlib
import tempfile

import numpy as np
import pytest

import nav4d


def _without_timing(summary):
    s = dict(summary)
    s.pop("timing_ms", None)
    return s


def test_run_equals_the_cli_on_the_built_in_walk(cli, tmp_path):
    cli_out = tmp_path / "cli"
    cli("run", "--duration", "30", "--seed", "4", "--no-perception", "--no-report", "--quiet", "--out", cli_out)
    py_out = tmp_path / "py"
    r = nav4d.run(out=py_out, duration_s=30.0, seed=4, perception=False, report=False)
    assert set(r) == {"summary", "trajectory", "files"}
    assert pathlib.Path(r["files"]["trajectory4d_csv"]) == py_out / "trajectory4d.csv"
    # Byte-identical files, the same summary apart from the timings.
    for name in ("trajectory4d.csv", "trajectory.tum", "groundtruth.tum"):
        assert (cli_out / name).read_bytes() == (py_out / name).read_bytes(), name
    cli_summary = json.loads((cli_out / "summary.json").read_text())
    assert _without_timing(r["summary"]) == _without_timing(cli_summary)
    # The returned trajectory is the file's, at full precision.
    back = nav4d.io.read_trajectory4d(cli_out / "trajectory4d.csv")
    np.testing.assert_array_equal(back["t_ns"], r["trajectory"]["t_ns"])
    np.testing.assert_allclose(back["x"], r["trajectory"]["x"], atol=1e-6)
    assert r["summary"]["samples"] == len(r["trajectory"])


def test_run_without_out_leaves_nothing_behind():
    before = set(pathlib.Path(tempfile.gettempdir()).glob("nav4d-run-*"))
    r = nav4d.run(duration_s=20.0, perception=False, c_mps=2.0, mode="ahrs")
    assert r["files"] == {}
    assert r["summary"]["settings"]["c_mps"] == 2.0
    assert r["summary"]["settings"]["mode"] == "ahrs"
    assert set(pathlib.Path(tempfile.gettempdir()).glob("nav4d-run-*")) == before


def test_run_writes_the_report_when_out_is_given(tmp_path):
    r = nav4d.run(out=tmp_path / "o", duration_s=20.0, perception=False)
    assert os.path.exists(r["files"]["report_html"])


def test_run_settings_are_checked_by_name():
    with pytest.raises(nav4d.InvalidArgument, match="run\\(\\): unknown setting 'smoth'"):
        nav4d.run(smoth=True)
    with pytest.raises(nav4d.InvalidArgument, match="smooth: is a str: expected a bool"):
        nav4d.run(smooth="yes")
    with pytest.raises(nav4d.IoError, match="no-such-recording"):
        nav4d.run("no-such-recording", duration_s=10.0)
