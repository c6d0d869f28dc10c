"""switchdyn: switching dynamical latent models of motion capture, from Python.

The same library as the ``switchdyn`` command-line tool, with numpy arrays in and out::

    import switchdyn
    motion = switchdyn.read_motion("walk.bvh")          # .data: frames x channels, NaN = missing
    model = switchdyn.fit([motion], states=2, seed=0)   # the CLI's defaults and messages
    result = model.infer([motion])                      # result[0].states, .prediction, ...
    model.save("walk.sdm")                              # the CLI's model file

Every keyword option is the CLI's option of the same name in snake_case (``max_rounds`` is
``--max-rounds``; ``advanced={"kl_weight": 0.5}`` is ``--advanced kl-weight=0.5``); it is parsed
and validated by the CLI's own code, so the defaults, the accepted
values and the error messages are the CLI's. A bad value raises ValueError with the CLI's
message, an unknown keyword TypeError. See docs/python.md for the whole API.
"""

import json
import numbers
import os
import sys
import textwrap
import warnings

import numpy as np

from . import _switchdyn

__version__ = _switchdyn.version
__all__ = ["Motion", "Model", "Result", "read_motion", "simulate_pendulum", "fit", "load", "option_names"]


# ---------------------------------------------------------------------------------------------
# Keyword arguments -> the CLI's command-line tokens


def option_names(function):
    """The keyword options ``function`` accepts ("fit", "infer", "read_motion", ...), sorted."""
    valued, flags = _switchdyn.option_names[function]
    return sorted(name[2:].replace("-", "_") for name in list(valued) + list(flags))


def _value_text(function, key, value):
    if isinstance(value, bool):
        raise TypeError(f"{function}(): {key} takes a value, not {value!r}")
    if isinstance(value, str):
        return value
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        return repr(float(value))  # the shortest text that reads back as the same double
    if isinstance(value, (list, tuple, range, np.ndarray)):
        return ",".join(_value_text(function, key, v) for v in value)
    raise TypeError(f"{function}(): {key}: expected a number, a string or a list of them, got {type(value).__name__}")


def _advanced_items(function, settings):
    """advanced={"kl_weight": 0.5, "sampled_reconstruction": True} as the CLI's
    ``--advanced kl-weight=0.5 sampled-reconstruction`` (docs/advanced.md)."""
    if not isinstance(settings, dict):
        raise TypeError(f"{function}(): advanced: expected a dict of settings, got {type(settings).__name__}")
    items = []
    for key, value in settings.items():
        name = str(key).replace("_", "-")
        if value is True:
            items.append(name)
        elif value is False or value is None:
            continue
        else:
            items.append(name + "=" + _value_text(function, "advanced " + str(key), value))
    return items


def _tokens(function, options):
    """Keyword options as the CLI's tokens ("--max-rounds=20"); None means the CLI's default."""
    valued, flags = _switchdyn.option_names[function]
    tokens = []
    for key, value in options.items():
        name = "--" + key.replace("_", "-")
        if name not in valued and name not in flags:
            raise TypeError(f"{function}() got an unexpected keyword argument '{key}' "
                            f"(accepted: {', '.join(option_names(function))})")
        if value is None:
            continue
        if name == "--advanced":
            tokens += ["--advanced"] + _advanced_items(function, value)
            continue
        if name in flags:
            if not isinstance(value, (bool, np.bool_)):
                raise TypeError(f"{function}(): {key} is a switch: True or False, got {value!r}")
            if value:
                tokens.append(name)
        else:
            # --name=value: a value is never taken for an option, whatever it starts with.
            tokens.append(name + "=" + _value_text(function, key, value))
    return tokens


# ---------------------------------------------------------------------------------------------
# Motion data


class Motion:
    """One motion sequence: ``data`` (float64, frames x channels, NaN where missing),
    ``columns`` (one name per channel, e.g. "lknee_x"), ``fps`` (frames per second, 0 when
    unknown), ``name`` (the file stem; outputs and metrics are keyed by it), ``source`` (the
    path it was read from), and for skeletons ``joints`` and ``joint_parent`` (joint j owns
    channels 3j..3j+2; its parent's index, -1 for a root).

    ``Motion(data, columns=None, fps=0, name="sequence")`` wraps an array of your own."""

    def __init__(self, data, columns=None, fps=0.0, name="sequence", source="", joints=(), joint_parent=()):
        self.data = data
        self.columns = list(columns) if columns is not None else None
        self.fps = float(fps or 0.0)
        self.name = name
        self.source = source
        self.joints = list(joints)
        self.joint_parent = list(joint_parent)
        self.report = ""

    def __repr__(self):
        shape = getattr(self.data, "shape", None)
        return f"Motion(name={self.name!r}, shape={shape}, fps={self.fps:g})"


def read_motion(path, skeleton=None, fps=None, **options):
    """Reads one motion file as ``switchdyn fit --data PATH`` reads it; returns a :class:`Motion`.

    Formats: .bvh, .amc (with ``skeleton="FILE.asf"``), .c3d, .csv, .npy, and whatever else the
    CLI's reader reads, dispatched on the extension by the same code. ``fps`` resamples (without
    it the rate is brought to at most 30 fps by whole-frame decimation, as in the CLI); for files
    that store no rate (.csv, .npy) it is their rate. Other keyword options are the CLI's data
    options in snake_case: ``joints`` (a list of names), ``root_relative``, ``align_heading``
    (True/False), ``up_axis``, ``resample`` ("decimate"/"average"), ``unit``, ``scale``,
    ``first_frame``, ``last_frame``, ``amc_fps``.

    Raises FileNotFoundError for a missing file, ValueError (the CLI's message) for a file or an
    option value it cannot read, TypeError for an unknown keyword."""
    path = os.fspath(path)
    if not os.path.exists(path):
        raise FileNotFoundError(f"{path}: no such file")
    d = _switchdyn.read_motion(path, _tokens("read_motion", dict(options, skeleton=skeleton, fps=fps)))
    motion = Motion(d["data"], d["columns"], d["fps"], d["name"], d["source"], d["joints"], d["joint_parent"])
    motion.report = d["report"]
    return motion


def simulate_pendulum(frames=None, noise=None, seed=None):
    """The simulated pendulum of ``switchdyn demo`` (columns x, y; 20 fps): a :class:`Motion`.
    ``frames`` (default 400), ``noise`` (sd of the observation noise, default 0), ``seed`` (of
    the noise); None keeps the simulator's default."""
    d = _switchdyn.simulate_pendulum(-1 if frames is None else int(frames), -1.0 if noise is None else float(noise),
                                     -1 if seed is None else int(seed))
    return Motion(d["data"], d["columns"], d["fps"], d["name"], d["source"])


def _is_single(sequences):
    return isinstance(sequences, (Motion, str, os.PathLike, np.ndarray))


def _as_motions(sequences, function, fps=None, columns=None, read_fps=None):
    """The sequences argument as Motions with float64 row-major data, checked."""
    if _is_single(sequences):
        sequences = [sequences]
    try:
        items = list(sequences)
    except TypeError:
        raise TypeError(f"{function}(): sequences: expected a list of arrays, Motions or paths, "
                        f"got {type(sequences).__name__}") from None
    if not items:
        raise ValueError(f"{function}(): sequences: no sequences given")
    motions = []
    for i, item in enumerate(items):
        where = f"sequences[{i}]"
        if isinstance(item, (str, os.PathLike)):
            paths = _switchdyn.expand_paths([os.fspath(item)]) if os.path.isdir(item) else [os.fspath(item)]
            if not paths:
                raise ValueError(f"{where}: {os.fspath(item)}: no motion files in this folder")
            motions += [read_motion(p, fps=read_fps) for p in paths]
            continue
        if isinstance(item, Motion):
            m = Motion(item.data, item.columns, item.fps, item.name, item.source or where, item.joints, item.joint_parent)
        else:
            m = Motion(item, columns, fps or 0.0, f"sequence{i}", where)
        if fps is not None and isinstance(item, Motion) and not m.fps:
            m.fps = float(fps)
        data = m.data
        if not isinstance(data, np.ndarray):
            try:
                data = np.asarray(data, dtype=np.float64)
            except (TypeError, ValueError):
                raise TypeError(f"{where}: expected a float64 array, got {type(m.data).__name__}") from None
        if data.dtype.kind != "f":
            raise TypeError(f"{where}: expected a float64 array (float32 is converted), got dtype {data.dtype}")
        if data.ndim != 2:
            raise ValueError(f"{where}: expected a 2-D array (frames x channels), got shape {data.shape}")
        m.data = np.ascontiguousarray(data, dtype=np.float64)  # no copy when it already is
        if m.columns is None:
            m.columns = [f"c{j}" for j in range(m.data.shape[1])]  # as the CLI names .npy channels
        motions.append(m)
    return motions


def _handover(motions):
    return [(m.data, [str(c) for c in m.columns], float(m.fps), str(m.name), str(m.source)) for m in motions]


def _distinct_names(motions, function):
    seen = {}
    for i, m in enumerate(motions):
        if m.name in seen:
            raise ValueError(f"{function}(): sequences {seen[m.name]} and {i} are both named '{m.name}'; "
                             "results are keyed by name: give each a distinct Motion.name")
        seen[m.name] = i


# ---------------------------------------------------------------------------------------------
# Results


class Result(dict):
    """A dict of numpy arrays (and names) whose keys are also attributes: ``r.states`` is
    ``r["states"]``."""

    def __getattr__(self, key):
        try:
            return self[key]
        except KeyError:
            raise AttributeError(key) from None

    def __repr__(self):
        parts = []
        for k, v in self.items():
            parts.append(f"{k}=array{v.shape}" if isinstance(v, np.ndarray) else f"{k}={v!r}")
        return "Result(" + ", ".join(parts) + ")"


class Results(list):
    """One :class:`Result` per sequence, in order, with ``metrics`` (a dict: the CLI's
    metrics.json) where the command has them; ``results["name"]`` finds a sequence by name."""

    metrics = None

    def __getitem__(self, key):
        if isinstance(key, str):
            for r in self:
                if r.get("name") == key:
                    return r
            raise KeyError(key)
        return list.__getitem__(self, key)


def _results(dicts, metrics=None):
    out = Results(Result(d) for d in dicts)
    out.metrics = metrics
    return out


# ---------------------------------------------------------------------------------------------
# Fitting


def _progress_callback(progress, tokens):
    if progress is None or progress is False:
        return None
    if callable(progress):
        return progress
    if progress is True:
        # The CLI's progress line (tools/progress.h): rewritten in place on a terminal, elsewhere
        # a line at most every log interval; the last one is printed by fit().
        max_rounds = _switchdyn.max_rounds(tokens)
        terminal = sys.stderr.isatty()
        state = {"last": None, "printed": -1e300}

        def line(round_, elbo_per_entry, seconds):
            left = _switchdyn.estimate_seconds_left(round_, max_rounds, seconds)
            text = _switchdyn.format_progress_line("fit", round_, max_rounds, elbo_per_entry, seconds, left)
            state["last"] = text
            if terminal:
                sys.stderr.write("\r" + text + "\033[K")
            elif seconds - state["printed"] >= _switchdyn.progress_log_interval:
                sys.stderr.write(text + "\n")
                state["printed"], state["last"] = seconds, None
            sys.stderr.flush()

        def finish():
            if terminal:
                sys.stderr.write("\n")
            elif state["last"]:
                sys.stderr.write(state["last"] + "\n")
        line.finish = finish
        return line
    raise TypeError(f"fit(): progress: expected None, True or a callable(round, elbo_per_entry, seconds), got {progress!r}")


def fit(sequences, states=None, latent=None, lags=None, seed=None, threads=None, progress=None, fps=None, columns=None,
        **options):
    """Fits a model to ``sequences``, as ``switchdyn fit`` does; returns a :class:`Model`.

    sequences: a list of 2-D float64 arrays (frames x channels, NaN = missing; float32 is
        converted, other dtypes raise TypeError), :class:`Motion` objects (read_motion), or paths
        of motion files or folders (read as ``switchdyn fit --data`` reads them). Every sequence
        must have the same channels.
    states, latent, lags, seed, threads: the model's shape and the fit's seed and threads, as
        ``--states``, ``--latent``, ``--lags`` (e.g. ``(1, 2)``), ``--seed``, ``--threads``;
        None: the CLI's default (%(defaults)s).
    progress: None (silent), True (the CLI's progress line on stderr), or a callable
        ``progress(round, elbo_per_entry, seconds)`` called after each round; an exception it
        raises ends the fit and propagates.
    fps: the frame rate of array sequences (needed by ``segment_duration``), as ``--fps`` gives
        it for CSV files. columns: names of the array sequences' channels (default c0, c1, ...).
    options: the CLI's fit options in snake_case (``switchdyn fit --help`` says what each does):
        %(options)s.
        Switches take True/False, lists become comma-separated values.

    The fit runs without the GIL; Ctrl-C (SIGINT) ends it after the round in progress with
    KeyboardInterrupt, and nothing is written, unless ``checkpoint="FILE"`` was given: then the
    CLI's checkpoint is written there first, and ``resume="FILE"`` continues it. The same data, options and seed give the same
    model, byte for byte in its saved file, as the CLI's. Raises ValueError with the CLI's
    message for a bad value or bad data (e.g. a sequence whose every value is missing); where
    the ELBO stayed non-finite, warns (RuntimeWarning) and returns the last good round's model,
    with ``report["numerical_failure"]`` set."""
    options = dict(options, states=states, latent=latent, lags=lags, seed=seed, threads=threads)
    tokens = _tokens("fit", options)
    motions = _as_motions(sequences, "fit", fps=fps, columns=columns)
    callback = _progress_callback(progress, tokens)
    impl = _switchdyn.fit(_handover(motions), tokens, callback)
    if hasattr(callback, "finish"):
        callback.finish()
    model = Model(impl)
    if model.report["numerical_failure"]:
        # The CLI writes such a model and exits 1; here it is returned, with a warning.
        warnings.warn(f"fit: {model.report['stop_reason']}; the model is the last good round's", RuntimeWarning,
                      stacklevel=2)
    return model


def _fit_doc():
    d = _switchdyn.fit_defaults()
    defaults = (f"states={d['states']}, latent from the data (the principal components that explain 95% of "
                f"the variance, 2 to 10; model.report['latent_choice'] says why), lags={tuple(d['lags'])}, "
                f"seed={d['seed']}, threads={d['threads']}")
    names = [n for n in option_names("fit") if n not in ("states", "latent", "lags", "seed", "threads")]
    listed = textwrap.fill(", ".join(names), width=88, initial_indent=" " * 8, subsequent_indent=" " * 8).strip()
    return fit.__doc__ % {"defaults": defaults, "options": listed}


fit.__doc__ = _fit_doc()


def load(path):
    """Loads a model file written by ``switchdyn fit`` or :meth:`Model.save`; returns a
    :class:`Model`. Raises FileNotFoundError for a missing file and ValueError (the CLI's
    message) for a file that is not a valid model (version, checksum, shapes)."""
    path = os.fspath(path)
    if not os.path.exists(path):
        raise FileNotFoundError(f"{path}: no such file")
    return Model(_switchdyn.load(path))


class Model:
    """A fitted model (from :func:`fit` or :func:`load`).

    Attributes: ``states``, ``latent``, ``lags``, ``columns`` (the channels it was fitted on),
    ``fps`` (of the training data; 0 when unknown), ``seed``, ``fit_options`` (the line the model
    file records), ``report`` (of the fit that made it: rounds, converged, seconds, brief,
    history as round, seconds, elbo, elbo_per_entry rows; empty for a loaded model).

    Methods take ``sequences`` as :func:`fit` does; paths are read at the model's frame rate, as
    the CLI's commands read ``--data``. Each runs without the GIL."""

    def __init__(self, impl):
        self._impl = impl

    states = property(lambda self: self._impl.states, doc="Number of motion states S.")
    latent = property(lambda self: self._impl.latent, doc="Latent dimension K.")
    lags = property(lambda self: tuple(self._impl.lags), doc="The transition's lags.")
    columns = property(lambda self: list(self._impl.columns), doc="The channels the model was fitted on.")
    fps = property(lambda self: self._impl.fps, doc="Frame rate of the training data (0: unknown).")
    seed = property(lambda self: self._impl.seed, doc="The fit's seed.")
    fit_options = property(lambda self: self._impl.fit_options, doc="The options line of the model file.")
    report = property(lambda self: Result(self._impl.report), doc="The fit's report (empty for a loaded model).")

    def __repr__(self):
        return f"switchdyn.Model(states={self.states}, latent={self.latent}, lags={self.lags}, channels={len(self.columns)})"

    def _motions(self, sequences, function):
        motions = _as_motions(sequences, function, read_fps=self.fps if self.fps > 0 else None)
        _distinct_names(motions, function)
        return motions

    def save(self, path):
        """Writes the model file (the CLI's format, read by ``switchdyn infer --model``),
        atomically: the file appears complete or not at all."""
        self._impl.save(os.fspath(path))

    def to_bytes(self):
        """The model file's contents, as :meth:`save` writes them."""
        return self._impl.serialize()

    def infer(self, sequences, protocol=None, predictor=None, seed=None, threads=None, advanced=None):
        """Inference on new data, as ``switchdyn infer``; returns :class:`Results`, one per sequence:

        ``prediction``, ``prediction_sd`` (one-step-ahead, T x D, the data's units),
        ``reconstruction`` (T x D), ``states`` (most likely state per frame, T),
        ``state_probabilities`` (T x S), ``latents``, ``latent_sd`` (T x K), ``log_density``
        (T, the filtered protocol's log p(x_t | x_<t); None under smoothed), ``metrics`` (this
        sequence's scores) and ``name``; ``results.metrics`` is the whole metrics.json as a dict.

        protocol: "smoothed" (default) or "filtered"; predictor: "combined" (default),
        "residual-carry", "latent", ...; seed, threads as the CLI's options; advanced={"state_posterior":
        "filtered"} as ``--advanced state-posterior=filtered``.
        The arrays equal what ``switchdyn infer`` writes to DIR/NAME/*.csv."""
        motions = self._motions(sequences, "infer")
        tokens = _tokens("infer", dict(protocol=protocol, predictor=predictor, seed=seed, threads=threads,
                                       advanced=advanced))
        dicts, metrics_text = self._impl.infer(_handover(motions), tokens)
        metrics = json.loads(metrics_text)
        for d in dicts:
            d["metrics"] = metrics.get("sequences", {}).get(d["name"], {})
        return _results(dicts, metrics)

    def segment(self, sequences, method=None, min_duration=None, seed=None, threads=None):
        """Segments sequences into motion states, as ``switchdyn segment``; returns
        :class:`Results`, one per sequence: ``states`` (T, after ``min_duration``),
        ``state_probabilities`` (T x S), ``segments`` (a dict of arrays start, end (inclusive
        frames), state, mean_posterior, duration), ``name``.

        method: "marginal" (default: each frame's most likely state) or "viterbi";
        min_duration: shortest segment in frames (default 1)."""
        motions = self._motions(sequences, "segment")
        tokens = _tokens("segment", dict(method=method, min_duration=min_duration, seed=seed, threads=threads))
        out = self._impl.segment(_handover(motions), tokens)
        for d in out:
            d["segments"] = Result(d["segments"])
        return _results(out)

    def generate(self, sequence, steps=None, state=None, samples=None, seed=None, threads=None):
        """Rolls the learnt dynamics forward from the first max(lags) frames of ``sequence``, as
        ``switchdyn generate``; returns a :class:`Result`: ``frames`` (steps x D, the mean path),
        ``states`` (its state per step), ``samples`` and ``sample_states`` (lists, one per
        sampled path), ``columns``.

        steps: default 100; state: hold one state (default: they switch); samples: sampled
        paths beside the mean (default 0)."""
        motions = self._motions(sequence, "generate")
        if len(motions) != 1:
            raise ValueError(f"generate(): expected one seed sequence, got {len(motions)}")
        tokens = _tokens("generate", dict(steps=steps, state=state, samples=samples, seed=seed, threads=threads))
        return Result(self._impl.generate(_handover(motions)[0], tokens))

    def forecast(self, sequences, steps=None, samples=None, holdout=None, seed=None, threads=None):
        """Forecasts the frames after each sequence, as ``switchdyn forecast``; returns
        :class:`Results`: ``forecast``, ``forecast_sd`` (steps x D), ``states`` (steps), ``name``.

        steps: default ``holdout``, else 30; samples: sampled paths (default 200); holdout: leave
        the last H frames out of the context (they are what the forecast predicts)."""
        motions = self._motions(sequences, "forecast")
        tokens = _tokens("forecast", dict(steps=steps, samples=samples, holdout=holdout, seed=seed, threads=threads))
        return _results(self._impl.forecast(_handover(motions), tokens))

    def impute(self, sequences, imputer=None, seed=None, threads=None):
        """Fills the missing (NaN) entries, as ``switchdyn impute``; returns :class:`Results`:
        ``imputed`` (T x D, observed entries kept), ``imputed_sd`` (T x D, 0 where observed),
        ``name``. imputer: "combined" (default), "residual-spline", "residual-interpolation" or
        "posterior-mean"."""
        motions = self._motions(sequences, "impute")
        tokens = _tokens("impute", dict(imputer=imputer, seed=seed, threads=threads))
        return _results(self._impl.impute(_handover(motions), tokens))
