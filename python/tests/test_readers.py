"""read_motion reads every format as the CLI does: its data equal `switchdyn convert`'s CSV of
the same file with the same options."""

import os

import numpy as np
import pytest

import switchdyn
from conftest import assert_same_as_csv, read_csv, run_cli, shared


def convert(path, out, *options):
    run_cli("convert", "--in", path, "--out", out, *options)
    return read_csv(out)


def check_round_trip(path, out, python_options, cli_options):
    motion = switchdyn.read_motion(path, **python_options)
    header, values = convert(path, out, *cli_options)
    assert motion.columns == header
    assert motion.data.dtype == np.float64 and motion.data.flags.c_contiguous
    assert motion.data.shape == values.shape
    assert_same_as_csv(motion.data, values)
    assert motion.name == os.path.splitext(os.path.basename(path))[0]
    return motion


def test_csv_round_trip(demo, tmp_path):
    path = os.path.join(demo, "pendulum_train.csv")
    m = check_round_trip(path, tmp_path / "a.csv", {}, [])
    assert m.fps == 0  # a CSV stores no rate
    m = check_round_trip(path, tmp_path / "b.csv", {"fps": 20, "scale": 2.5, "first_frame": 3, "last_frame": 50},
                         ["--fps", "20", "--scale", "2.5", "--first-frame", "3", "--last-frame", "50"])
    assert m.fps == 20 and m.data.shape[0] == 48


def test_npy_round_trip_float32_float64_and_nan(tmp_path):
    rng = np.random.default_rng(1)
    for dtype in (np.float64, np.float32):
        array = rng.normal(size=(30, 4)).astype(dtype)
        array[3, 1] = np.nan
        path = str(tmp_path / f"table_{np.dtype(dtype).name}.npy")
        np.save(path, array)
        m = check_round_trip(path, tmp_path / f"{np.dtype(dtype).name}.csv", {}, [])
        assert np.isnan(m.data[3, 1])
        np.testing.assert_array_equal(m.data, array.astype(np.float64))
        assert m.columns == ["c0", "c1", "c2", "c3"]


def test_bvh_round_trip(tmp_path):
    path = shared("cmu", "35_17.bvh")
    m = check_round_trip(path, tmp_path / "a.csv", {}, [])
    assert m.fps == 30 and m.joints and len(m.joint_parent) == len(m.joints)
    check_round_trip(path, tmp_path / "b.csv",
                     {"root_relative": True, "align_heading": True, "scale": 0.01, "fps": 15, "resample": "average"},
                     ["--root-relative", "--align-heading", "--scale", "0.01", "--fps", "15", "--resample", "average"])


def test_asf_amc_round_trip(tmp_path):
    asf, amc = shared("cmu_amc", "35.asf"), shared("cmu_amc", "35_01.amc")
    check_round_trip(amc, tmp_path / "a.csv", {"skeleton": asf}, ["--skeleton", asf])
    m = check_round_trip(amc, tmp_path / "b.csv", {"skeleton": asf, "joints": ["lfemur", "rfemur", "lowerback"]},
                         ["--skeleton", asf, "--joints", "lfemur,rfemur,lowerback"])
    assert len(m.columns) == 9


def test_c3d_round_trip_with_missing_markers(tmp_path):
    path = shared("c3d", "85_02.c3d")
    m = check_round_trip(path, tmp_path / "a.csv", {}, [])
    check_round_trip(path, tmp_path / "b.csv", {"unit": "mm", "last_frame": 100}, ["--unit", "mm", "--last-frame", "100"])
    assert m.fps > 0


def test_reader_errors():
    with pytest.raises(FileNotFoundError):
        switchdyn.read_motion("/nonexistent/walk.bvh")
    with pytest.raises(TypeError, match="unexpected keyword argument 'frames_per_second'"):
        switchdyn.read_motion(__file__, frames_per_second=3)
    with pytest.raises(ValueError, match=r"--resample: expected decimate or average, got 'cubic'"):
        switchdyn.read_motion(__file__, resample="cubic")
    with pytest.raises(TypeError, match="root_relative is a switch"):
        switchdyn.read_motion(__file__, root_relative="yes")


def test_simulated_pendulum_is_the_demos(demo):
    header, train = read_csv(os.path.join(demo, "pendulum_train.csv"))
    _, test = read_csv(os.path.join(demo, "pendulum_test.csv"))
    m = switchdyn.simulate_pendulum(frames=240)
    assert m.columns == header and m.fps == 20
    assert_same_as_csv(m.data, np.vstack([train, test]))
