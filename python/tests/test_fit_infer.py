"""A Python fit is the CLI's fit (same model file, byte for byte), a model moves between them,
and every output equals the CLI's files."""

import json
import os

import numpy as np
import pytest

import switchdyn
from conftest import assert_same_as_csv, read_csv, run_cli


@pytest.fixture(scope="module")
def data(demo):
    return os.path.join(demo, "pendulum_train.csv"), os.path.join(demo, "pendulum_test.csv")


@pytest.fixture(scope="module")
def cli_model(data, workdir):
    path = os.path.join(workdir, "cli.sdm")
    run_cli("fit", "--data", data[0], "--model", path, "--seed", 3, "--advanced", "kl-weight=0.5", "--lags", "1,2",
            "--max-rounds", 40, "--quiet")
    return path


def read_bytes(path):
    with open(path, "rb") as f:
        return f.read()


def test_fit_writes_the_clis_model_file(data, cli_model, tmp_path):
    train = switchdyn.read_motion(data[0])
    model = switchdyn.fit([train], seed=3, advanced={"kl_weight": 0.5}, lags=(1, 2), max_rounds=40)
    model.save(tmp_path / "py.sdm")
    assert read_bytes(tmp_path / "py.sdm") == read_bytes(cli_model)
    assert model.to_bytes() == read_bytes(cli_model)
    # A plain array with the CSV's column names is the same data.
    header, values = read_csv(data[0])
    again = switchdyn.fit(values, columns=header, seed=3, advanced={"kl_weight": 0.5}, max_rounds=40)
    assert again.to_bytes() == read_bytes(cli_model)
    assert model.report["rounds"] >= 1 and model.report["history"].shape == (model.report["rounds"], 4)


def test_defaults_are_the_clis(data, tmp_path):
    path = tmp_path / "cli_default.sdm"
    run_cli("fit", "--data", data[0], "--model", path, "--max-rounds", 15, "--quiet")
    model = switchdyn.fit([data[0]], max_rounds=15)  # a path is read as --data reads it
    assert model.to_bytes() == read_bytes(path)
    assert (model.states, model.latent, model.lags) == (2, 2, (1, 2))
    assert "states=2" in switchdyn.fit.__doc__ and "advanced" in switchdyn.fit.__doc__


def test_flags_and_other_seeds_change_the_model(data, cli_model):
    train = switchdyn.read_motion(data[0])
    other = switchdyn.fit([train], seed=4, advanced={"kl_weight": 0.5}, max_rounds=40)
    assert other.to_bytes() != read_bytes(cli_model)
    flagged = switchdyn.fit([train], seed=3, max_rounds=40, advanced={"kl_weight": 0.5, "learn_initial_priors": True})
    assert "learn_initial_priors=1" in flagged.fit_options and flagged.to_bytes() != read_bytes(cli_model)
    unflagged = switchdyn.fit([train], seed=3, max_rounds=40, advanced={"kl_weight": 0.5, "learn_initial_priors": False})
    assert unflagged.to_bytes() == read_bytes(cli_model)  # False leaves the switch out


@pytest.mark.parametrize("protocol", ["smoothed", "filtered"])
def test_infer_equals_the_clis_csv_outputs(data, cli_model, tmp_path, protocol):
    out = tmp_path / "infer"
    run_cli("infer", "--model", cli_model, "--data", data[1], "--out", out, "--protocol", protocol, "--quiet")
    model = switchdyn.load(cli_model)
    results = model.infer([switchdyn.read_motion(data[1])], protocol=protocol)
    r = results[0]
    assert r.name == "pendulum_test" and results["pendulum_test"] is r
    folder = out / "pendulum_test"
    for key in ("prediction", "prediction_sd", "reconstruction"):
        header, values = read_csv(folder / f"{key}.csv")
        assert header == model.columns
        assert_same_as_csv(r[key], values)
    _, states = read_csv(folder / "states.csv")
    np.testing.assert_array_equal(r.states, states[:, 1])
    assert_same_as_csv(r.state_probabilities, states[:, 2:])
    np.testing.assert_allclose(r.state_probabilities.sum(axis=1), 1.0)
    _, latents = read_csv(folder / "latents.csv")
    k = model.latent
    assert_same_as_csv(r.latents, latents[:, 1:1 + k])
    assert_same_as_csv(r.latent_sd, latents[:, 1 + k:])
    if protocol == "filtered":
        _, density = read_csv(folder / "log_density.csv")
        assert_same_as_csv(r.log_density, density[:, 1])
    else:
        assert r.log_density is None
    with open(out / "metrics.json") as f:
        cli_metrics = json.load(f)
    for key, value in cli_metrics["overall"].items():
        assert results.metrics["overall"][key] == pytest.approx(value, rel=1e-9), key
    assert r.metrics["frames"] == cli_metrics["sequences"]["pendulum_test"]["frames"]


def test_python_model_is_used_by_the_cli_and_back(data, tmp_path):
    model = switchdyn.fit([switchdyn.read_motion(data[0])], seed=1, max_rounds=20)
    model.save(tmp_path / "py.sdm")
    run_cli("infer", "--model", tmp_path / "py.sdm", "--data", data[1], "--out", tmp_path / "o", "--quiet")
    _, prediction = read_csv(tmp_path / "o" / "pendulum_test" / "prediction.csv")
    r = switchdyn.load(tmp_path / "py.sdm").infer([data[1]])[0]
    assert_same_as_csv(r.prediction, prediction)
    assert_same_as_csv(model.infer([data[1]])[0].prediction, prediction)


def test_segment_generate_forecast_impute_equal_the_cli(data, cli_model, tmp_path):
    model = switchdyn.load(cli_model)
    test = switchdyn.read_motion(data[1])

    run_cli("segment", "--model", cli_model, "--data", data[1], "--out", tmp_path / "seg", "--method", "viterbi",
            "--min-duration", 3)
    s = model.segment([test], method="viterbi", min_duration=3)[0]
    _, states = read_csv(tmp_path / "seg" / "pendulum_test" / "states.csv")
    np.testing.assert_array_equal(s.states, states[:, 1])
    _, segments = read_csv(tmp_path / "seg" / "pendulum_test" / "segments.csv")
    np.testing.assert_array_equal(np.column_stack([s.segments.start, s.segments.end, s.segments.state]), segments[:, :3])
    assert (s.segments.duration >= 3).all()

    run_cli("generate", "--model", cli_model, "--data", data[1], "--out", tmp_path / "gen.csv", "--steps", 25,
            "--samples", 2, "--seed", 5)
    g = model.generate(test, steps=25, samples=2, seed=5)
    _, frames = read_csv(tmp_path / "gen.csv")
    assert_same_as_csv(g.frames, frames)
    _, sample1 = read_csv(tmp_path / "gen.sample1.csv")
    assert_same_as_csv(g.samples[1], sample1)

    run_cli("forecast", "--model", cli_model, "--data", data[1], "--out", tmp_path / "fc", "--holdout", 10,
            "--samples", 50)
    f = model.forecast([test], holdout=10, samples=50)[0]
    _, mean = read_csv(tmp_path / "fc" / "pendulum_test" / "forecast.csv")
    _, sd = read_csv(tmp_path / "fc" / "pendulum_test" / "forecast_sd.csv")
    assert f.forecast.shape == (10, 2)
    assert_same_as_csv(f.forecast, mean)
    assert_same_as_csv(f.forecast_sd, sd)

    # Hidden entries, as `convert --hide` writes them, filled in.
    hidden = tmp_path / "hidden.csv"
    run_cli("convert", "--in", data[1], "--out", hidden, "--hide", 0.2, "--hide-gap-frames", "2,6")
    run_cli("impute", "--model", cli_model, "--data", hidden, "--out", tmp_path / "imp")
    i = model.impute([switchdyn.read_motion(hidden)])[0]
    _, imputed = read_csv(tmp_path / "imp" / "hidden" / "imputed.csv")
    _, imputed_sd = read_csv(tmp_path / "imp" / "hidden" / "imputed_sd.csv")
    assert not np.isnan(i.imputed).any()
    assert_same_as_csv(i.imputed, imputed)
    assert_same_as_csv(i.imputed_sd, imputed_sd)


def test_progress_callback_and_plain_line(data, capsys):
    seen = []
    switchdyn.fit([data[0]], max_rounds=8, min_rounds=8, progress=lambda r, e, s: seen.append((r, e, s)))
    rounds = [r for r, _, _ in seen]
    assert rounds == sorted(rounds) and rounds[-1] >= 8 and all(np.isfinite(e) for _, e, _ in seen)
    switchdyn.fit([data[0]], max_rounds=3, min_rounds=3, progress=True)
    assert "fit: round" in capsys.readouterr().err


def test_outputs_are_owned_by_numpy(data, cli_model):
    r = switchdyn.load(cli_model).infer([data[1]])[0]
    assert r.prediction.flags.owndata is False and r.prediction.base is not None  # the library's buffer, not a copy
    r.prediction[0, 0] = 123.0  # writable
    assert r.prediction[0, 0] == 123.0


def test_a_folder_is_read_as_the_cli_reads_data(demo, tmp_path):
    folder = tmp_path / "recordings"
    folder.mkdir()
    for name in ("pendulum_train.csv", "pendulum_test.csv"):
        (folder / name).write_bytes(read_bytes(os.path.join(demo, name)))
    (folder / "notes.txt").write_text("not motion\n")  # skipped: not a motion file extension
    run_cli("fit", "--data", folder, "--model", tmp_path / "cli.sdm", "--max-rounds", 10, "--quiet")
    model = switchdyn.fit([folder], max_rounds=10)
    assert model.to_bytes() == read_bytes(tmp_path / "cli.sdm")
    assert [r.name for r in model.infer([folder])] == ["pendulum_test", "pendulum_train"]
