"""Shared helpers: run the built ``feelgrasp`` command line on the same
input as the Python call, and compare the two answers.

The CLI is ``$FEELGRASP`` or ``target/release/feelgrasp`` of this
repository (``cargo build --release -p feelgrasp-cli`` makes it); the
tests fail, rather than skip, without it.
"""

import json
import math
import os
import pathlib
import subprocess

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]


def cli_path():
    path = pathlib.Path(os.environ.get("FEELGRASP", REPO / "target" / "release" / "feelgrasp"))
    if not path.is_file():
        pytest.fail(f"the feelgrasp CLI is not built at {path} (cargo build --release -p feelgrasp-cli, or set FEELGRASP)")
    return path


def cli_json(*args, stdin=None):
    """The JSON the CLI prints for ``feelgrasp ARGS``."""
    out = subprocess.run([str(cli_path()), *map(str, args)], input=stdin,
                         capture_output=True, text=True)
    assert out.returncode == 0, f"feelgrasp {' '.join(map(str, args))}: {out.stderr}"
    return json.loads(out.stdout)


def cli_lines(*args, stdin):
    """One JSON answer per output line of ``feelgrasp ARGS`` (``--jsonl``)."""
    out = subprocess.run([str(cli_path()), *map(str, args)], input=stdin,
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return [json.loads(line) for line in out.stdout.splitlines()]


def assert_same(py, cli, tol=0.0, path="answer"):
    """``py`` (the Python answer) equals ``cli`` (the CLI's JSON), numbers
    within ``tol`` (absolute, relative above 1); numpy arrays stand for
    lists of floats."""
    if isinstance(py, np.ndarray):
        want = np.asarray(cli, dtype=float)
        assert py.dtype == np.float64, f"{path}: dtype {py.dtype}"
        assert py.shape == want.shape, f"{path}: shape {py.shape} != {want.shape}"
        scale = np.maximum(1.0, np.abs(want))
        assert np.all(np.abs(py - want) <= tol * scale), f"{path}: {py} != {want}"
    elif isinstance(py, dict):
        assert isinstance(cli, dict), f"{path}: dict vs {type(cli)}"
        assert sorted(py) == sorted(cli), f"{path}: keys {sorted(py)} != {sorted(cli)}"
        for k in py:
            assert_same(py[k], cli[k], tol, f"{path}.{k}")
    elif isinstance(py, list):
        assert isinstance(cli, list) and len(py) == len(cli), f"{path}: {py!r} != {cli!r}"
        for i, (a, b) in enumerate(zip(py, cli)):
            assert_same(a, b, tol, f"{path}[{i}]")
    elif isinstance(py, float):
        assert isinstance(cli, (int, float)), f"{path}: {py!r} != {cli!r}"
        assert math.isclose(py, cli, rel_tol=tol, abs_tol=tol), f"{path}: {py!r} != {cli!r}"
    else:
        assert type(py) is type(cli) and py == cli, f"{path}: {py!r} != {cli!r}"
