"""Fixtures of the Python module's tests: the CLI beside the module (SWITCHDYN_CLI), its demo
data, and helpers that read the CLI's CSV outputs. CTest sets the environment (python/CMakeLists.txt)."""

import csv
import os
import shutil
import subprocess
import tempfile

import numpy as np
import pytest

CLI = os.environ.get("SWITCHDYN_CLI", "")
SHARED = os.environ.get("SWITCHDYN_SHARED_DATASETS", "")


def run_cli(*args, expect=0):
    """Runs the CLI; returns (stdout, stderr). Fails the test unless it exits with `expect`."""
    p = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, timeout=600)
    assert p.returncode == expect, f"switchdyn {' '.join(map(str, args))}: exit {p.returncode}\n{p.stdout}\n{p.stderr}"
    return p.stdout, p.stderr


def read_csv(path):
    """(header, float64 array) of a CSV the CLI wrote; empty cells are NaN."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    values = np.array([[float(c) if c != "" else np.nan for c in row] for row in rows[1:]], dtype=np.float64)
    return rows[0], values.reshape(len(rows) - 1, len(rows[0]))


def as_cli_writes(values):
    """Values rounded as the CLI's CSV writer prints them (%.10g), NaN kept."""
    values = np.asarray(values, dtype=np.float64)
    out = np.array([float("%.10g" % v) if not np.isnan(v) else np.nan for v in values.ravel()])
    return out.reshape(values.shape)


def assert_same_as_csv(values, csv_values):
    """Equal to the CSV's numbers exactly once rounded as the CSV was (NaN where it is empty)."""
    np.testing.assert_array_equal(as_cli_writes(values), csv_values)


@pytest.fixture(scope="session")
def workdir():
    root = os.environ.get("SWITCHDYN_TEST_TMP") or tempfile.gettempdir()
    os.makedirs(root, exist_ok=True)
    path = tempfile.mkdtemp(prefix="pytest_", dir=root)
    yield path
    shutil.rmtree(path, ignore_errors=True)


@pytest.fixture(scope="session")
def demo(workdir):
    """The CLI demo's output folder: pendulum_train.csv, pendulum_test.csv, model.sdm."""
    assert CLI and os.access(CLI, os.X_OK), "SWITCHDYN_CLI must name the built switchdyn binary"
    out = os.path.join(workdir, "demo")
    run_cli("demo", "--out", out, "--frames", 240)
    return out


@pytest.fixture
def fresh(tmp_path):
    return tmp_path


def shared(*parts):
    """A file of the reference datasets; skips the test when they are absent."""
    path = os.path.join(SHARED, *parts)
    if not SHARED or not os.path.exists(path):
        pytest.skip(f"reference dataset {os.path.join(*parts)} not found in {SHARED!r}")
    return path
