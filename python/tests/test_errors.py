"""Bad input raises the documented exceptions: TypeError for a wrong dtype or an unknown keyword,
ValueError (with the CLI's own message) for a wrong shape, bad data or a bad option value."""

import os

import numpy as np
import pytest

import switchdyn
from conftest import run_cli


@pytest.fixture(scope="module")
def train(demo):
    return switchdyn.read_motion(os.path.join(demo, "pendulum_train.csv"))


@pytest.mark.parametrize("array", [np.arange(40).reshape(20, 2), np.zeros((20, 2), dtype=np.complex128),
                                   np.array([["a", "b"]] * 20), np.zeros((20, 2), dtype=bool)])
def test_wrong_dtype_is_a_type_error(array):
    with pytest.raises(TypeError, match=r"sequences\[0\]: expected a float64 array"):
        switchdyn.fit([array])


@pytest.mark.parametrize("shape", [(20,), (20, 2, 3), (0,)])
def test_wrong_shape_is_a_value_error(shape):
    with pytest.raises(ValueError, match=r"sequences\[0\]: expected a 2-D array \(frames x channels\), got shape"):
        switchdyn.fit([np.zeros(shape)])


def test_nan_only_sequence(train):
    with pytest.raises(ValueError, match=r"sequences\[1\]: every value is missing"):
        switchdyn.fit([train.data, np.full((30, 2), np.nan)])


def test_unknown_option_is_a_type_error(train):
    with pytest.raises(TypeError, match=r"fit\(\) got an unexpected keyword argument 'kl_weigth'"):
        switchdyn.fit([train], kl_weigth=0.5)
    with pytest.raises(TypeError, match="unexpected keyword argument 'method'"):
        switchdyn.fit([train], method="viterbi")  # a segment option, not a fit option


@pytest.mark.parametrize("python_options, cli_options", [
    ({"advanced": {"kl_weight": -1}}, ["--advanced", "kl-weight=-1"]),
    ({"advanced": {"prefit": "two"}}, ["--advanced", "prefit=two"]),
    ({"states": 0}, ["--states", "0"]),
    ({"lags": (2, 2)}, ["--lags", "2,2"]),
    ({"max_rounds": 2.5}, ["--max-rounds", "2.5"]),
])
def test_bad_values_raise_the_clis_message(train, demo, tmp_path, python_options, cli_options):
    _, err = run_cli("fit", "--data", os.path.join(demo, "pendulum_train.csv"), "--model", tmp_path / "m.sdm",
                     *cli_options, expect=2)
    with pytest.raises(ValueError) as raised:
        switchdyn.fit([train], **python_options)
    assert str(raised.value) and str(raised.value) in err
    assert not (tmp_path / "m.sdm").exists()


def test_switches_and_values_are_checked(train):
    with pytest.raises(ValueError, match="learn-initial-priors: a switch"):
        switchdyn.fit([train], advanced={"learn_initial_priors": 1})
    with pytest.raises(ValueError, match="kl-weight: needs a value"):
        switchdyn.fit([train], advanced={"kl_weight": True})
    with pytest.raises(TypeError, match="advanced: expected a dict"):
        switchdyn.fit([train], advanced="kl-weight=0.5")
    with pytest.raises(TypeError, match="expected a list of arrays"):
        switchdyn.fit(42)
    with pytest.raises(ValueError, match="no sequences given"):
        switchdyn.fit([])


def test_model_errors(train, tmp_path):
    model = switchdyn.fit([train], max_rounds=5)
    with pytest.raises(ValueError, match="channel"):
        model.infer([np.zeros((30, 3))])
    with pytest.raises(ValueError, match=r"--protocol"):
        model.infer([train], protocol="causal")
    with pytest.raises(ValueError, match=r"--state: expected an integer in -1..1, got 2"):
        model.generate(train, state=2)
    with pytest.raises(ValueError, match="both named"):
        model.infer([train, train])
    with pytest.raises(FileNotFoundError):
        switchdyn.load(tmp_path / "missing.sdm")
    (tmp_path / "bad.sdm").write_text("not a model\n")
    with pytest.raises(ValueError, match="bad.sdm"):
        switchdyn.load(tmp_path / "bad.sdm")
