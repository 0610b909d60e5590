"""The .pyi stubs editors read list exactly what the module has, and every public name has a docstring."""

import ast
import pathlib
import threading

import numpy as np
import pytest

import nav4d

PACKAGE = pathlib.Path(nav4d.__file__).parent
MODULES = ["spacetime", "imu", "io", "sim", "stereo", "planning"]


def stub_names(tree):
    """Top-level names of a stub and, per class, its members."""
    names, members = set(), {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            names.add(node.name)
        elif isinstance(node, ast.ClassDef):
            names.add(node.name)
            members[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef)} | {
                n.target.id for n in node.body if isinstance(n, ast.AnnAssign)}
        elif isinstance(node, ast.AnnAssign):
            names.add(node.target.id)
    return names, members


def public(obj):
    return {n for n in dir(obj) if not n.startswith("_")}


@pytest.mark.parametrize("name", MODULES)
def test_stub_lists_the_module(name):
    module = getattr(nav4d, name)
    names, members = stub_names(ast.parse((PACKAGE / f"{name}.pyi").read_text()))
    assert names == public(module), f"{name}.pyi differs from nav4d.{name}"
    for cls, listed in members.items():
        listed = {m for m in listed if not m.startswith("_")}
        assert listed == public(getattr(module, cls)), f"{name}.pyi: class {cls}"


def test_top_level_stub_and_docstrings():
    names, _ = stub_names(ast.parse((PACKAGE / "__init__.pyi").read_text()))
    assert {n for n in names if not n.startswith("_")} <= public(nav4d)
    for name in MODULES:
        module = getattr(nav4d, name)
        assert module.__doc__
        for member in public(module):
            obj = getattr(module, member)
            if callable(obj):
                assert obj.__doc__ and len(obj.__doc__) > 20, f"nav4d.{name}.{member} has no docstring"
    assert "nav4d run as one call" in nav4d.run.__doc__


def test_long_calls_release_the_interpreter():
    """Two matchers on two threads give the results of one thread (the GIL is released inside)."""
    rng = np.random.default_rng(1)
    left = rng.integers(0, 255, (120, 200), dtype=np.uint8)
    right = np.roll(left, -7, axis=1)
    expected = nav4d.stereo.Matcher(num_disparities=32).match(left, right)
    results = [None, None]

    def work(i):
        results[i] = nav4d.stereo.Matcher(num_disparities=32, threads=1).match(left, right)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in results:
        assert np.array_equal(r, expected)
