"""Shared fixtures of the Python tests: the nav4d CLI (to compare against), the data folder."""

import os
import pathlib
import subprocess

import pytest


def _data_dir() -> pathlib.Path:
    return pathlib.Path(os.environ.get("NAV4D_DATA_DIR", pathlib.Path(__file__).parents[2] / ".." / "shared" / "data"))


@pytest.fixture(scope="session")
def cli():
    """Runs the nav4d command line as a user does; returns the completed process."""
    path = os.environ.get("NAV4D_CLI")
    if not path or not pathlib.Path(path).exists():
        pytest.skip("NAV4D_CLI is not set to the nav4d binary (ctest sets it)")

    def run(*args, check=True):
        return subprocess.run([path, *map(str, args)], check=check, capture_output=True, text=True)

    return run


@pytest.fixture(scope="session")
def data_dir():
    return _data_dir()


def require_data(relative: str) -> pathlib.Path:
    p = _data_dir() / relative
    if not p.exists():
        pytest.skip(f"public data not found: {p} (set NAV4D_DATA_DIR)")
    return p
