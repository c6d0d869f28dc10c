// switchdyn._switchdyn: the library under the Python package switchdyn (switchdyn/__init__.py,
// which turns keyword arguments into command-line tokens and documents the API). Every option
// is parsed and validated by the CLI's own functions (tools/fit_arguments.h,
// tools/analysis_options.h, tools/data_options.h) from those tokens, so the defaults and the
// error messages are the CLI's. The GIL is released while the library computes; a fit checks
// Python's signals after each round, so Ctrl-C ends it with KeyboardInterrupt.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <csignal>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "datasets/errors.h"
#include "datasets/motion_file.h"
#include "datasets/pendulum.h"
#include "solvers/infer/apply_model.h"
#include "solvers/train/checkpoint.h"
#include "solvers/train/fit.h"
#include "solvers/evaluate/gap_filling.h"
#include "solvers/infer/generate.h"
#include "solvers/infer/inference.h"
#include "solvers/evaluate/metrics.h"
#include "solvers/model/model_io.h"
#include "solvers/train/restarts.h"
#include "solvers/infer/segment.h"
#include "tools/analysis_options.h"
#include "tools/arguments.h"
#include "tools/data_options.h"
#include "tools/fit_arguments.h"
#include "tools/progress.h"

namespace py = pybind11;

namespace switchdyn {
namespace {

using Tokens = std::vector<std::string>;
using Array = py::array_t<double, py::array::c_style>;

// A numpy array that owns the matrix (moved, not copied); freed when numpy lets it go.
py::array to_numpy(RowMatrix&& matrix) {
  auto* owner = new RowMatrix(std::move(matrix));
  py::capsule release(owner, [](void* p) { delete static_cast<RowMatrix*>(p); });
  const auto rows = static_cast<py::ssize_t>(owner->rows()), cols = static_cast<py::ssize_t>(owner->cols());
  return py::array_t<double>({rows, cols}, {cols * static_cast<py::ssize_t>(sizeof(double)), static_cast<py::ssize_t>(sizeof(double))},
                             owner->data(), release);
}

py::array to_numpy(const RowMatrix& matrix) { return to_numpy(RowMatrix(matrix)); }

py::array to_numpy(Eigen::VectorXd&& vector) {
  auto* owner = new Eigen::VectorXd(std::move(vector));
  py::capsule release(owner, [](void* p) { delete static_cast<Eigen::VectorXd*>(p); });
  return py::array_t<double>({static_cast<py::ssize_t>(owner->size())}, {static_cast<py::ssize_t>(sizeof(double))},
                             owner->data(), release);
}

py::array to_numpy(const std::vector<int>& values) {
  py::array_t<long> out(static_cast<py::ssize_t>(values.size()));
  auto view = out.mutable_unchecked<1>();
  for (size_t i = 0; i < values.size(); ++i) view(static_cast<py::ssize_t>(i)) = values[i];
  return std::move(out);
}

// One sequence as the Python layer hands it over: (values T x D float64, row-major, columns,
// frame rate or 0, name, source for messages).
using PySequence = std::tuple<Array, Tokens, double, std::string, std::string>;

Sequence to_sequence(const PySequence& in) {
  const Array& values = std::get<0>(in);
  if (values.ndim() != 2) throw InputError(std::get<4>(in) + ": expected a 2-D array (frames x channels)");
  Sequence s;
  s.values = Eigen::Map<const RowMatrix>(values.data(), values.shape(0), values.shape(1));
  s.columns = std::get<1>(in);
  s.frame_rate = std::get<2>(in);
  s.name = std::get<3>(in);
  s.source = std::get<4>(in);
  if (static_cast<long>(s.columns.size()) != s.values.cols()) {
    throw InputError(s.source + ": " + std::to_string(s.columns.size()) + " column names for " +
                     std::to_string(s.values.cols()) + " channels");
  }
  return s;
}

std::vector<Sequence> to_sequences(const std::vector<PySequence>& in) {
  std::vector<Sequence> out;
  out.reserve(in.size());
  for (const PySequence& s : in) out.push_back(to_sequence(s));
  return out;
}

py::dict sequence_dict(Sequence&& s) {
  py::dict d;
  d["name"] = s.name;
  d["columns"] = s.columns;
  d["fps"] = s.frame_rate;
  d["source"] = s.source;
  d["joints"] = s.joints;
  d["joint_parent"] = s.joint_parent;
  d["data"] = to_numpy(std::move(s.values));
  return d;
}

// The options read_motion takes: the data options less those that name files or hide entries.
std::set<std::string> read_valued_options() {
  std::set<std::string> options = data_valued_options();
  for (const char* name : {"--data", "--hide", "--hide-gap", "--hide-gap-frames", "--hide-seed"}) options.erase(name);
  return options;
}

py::dict read_motion(const std::string& path, const Tokens& tokens) {
  const Arguments a(tokens, read_valued_options(), data_flag_options());
  const LoadOptions options = load_options_from(a);
  Sequence s;
  PreprocessReport report;
  {
    py::gil_scoped_release release;
    s = load_motion_file(path, options, &report);
  }
  py::dict d = sequence_dict(std::move(s));
  d["report"] = report.source_rate > 0 ? report.BriefReport() : std::string();
  return d;
}

py::list expand_paths(const Tokens& paths) {
  py::list out;
  for (const std::string& p : expand_motion_paths(paths)) out.append(p);
  return out;
}

py::dict fit_report_dict(const FitReport& r) {
  py::dict d;
  d["rounds"] = r.rounds;
  d["converged"] = r.converged;
  d["numerical_failure"] = r.numerical_failure;
  d["stop_reason"] = r.stop_reason;
  d["seconds"] = r.seconds;
  d["elbo_per_entry"] = r.final_terms.elbo_per_entry();
  d["brief"] = r.BriefReport();
  const long n = static_cast<long>(r.history.size());
  RowMatrix history(n, 4);
  for (long i = 0; i < n; ++i) {
    const RoundRecord& h = r.history[static_cast<size_t>(i)];
    history.row(i) << h.round, h.seconds, h.terms.elbo(), h.terms.elbo_per_entry();
  }
  d["history"] = to_numpy(std::move(history));  // round, seconds, elbo, elbo_per_entry
  return d;
}

// A fitted model, with the report of the fit that made it (empty for a loaded one).
struct PyModel {
  Model model;
  py::dict report;
};

// The options fit() accepts: the CLI fit's, less its outputs (--model, --history, --verbose, --quiet).
std::set<std::string> fit_valued_options() {
  std::set<std::string> options = fit_model_options();
  options.insert(fit_checkpoint_options().begin(), fit_checkpoint_options().end());
  return options;
}

PyModel fit(const std::vector<PySequence>& input, const Tokens& tokens, py::object progress) {
  const Arguments a(tokens, fit_valued_options(), fit_tuning_flags());
  ModelConfig config = model_config_from(a);
  FitOptions options = fit_options_from(a);
  const RestartOptions restarts = restart_options_from(a);
  FitCheckpoint resume;
  checkpoint_options_from(a, restarts, &options, &resume);
  const std::vector<Sequence> sequences = to_sequences(input);
  const std::string latent_note = latent_dim_from_data(a, sequences, options, &config);
  // After each round, with the GIL: Python's signal handlers run (Ctrl-C raises
  // KeyboardInterrupt there), then the progress callback; an exception from either ends the fit
  // and reaches the caller. With a checkpoint file, a KeyboardInterrupt is held instead and the
  // round's end writes the checkpoint and stops the fit, as SIGINT does to the CLI's fit; rounds
  // that write none (a pre-fit) raise it at once. The callback is captured by pointer: copying a
  // py::object needs the GIL.
  volatile std::sig_atomic_t stop = 0;
  std::unique_ptr<py::error_already_set> held;
  py::object* callback = &progress;
  const bool checkpointing = !options.checkpoint_path.empty();
  if (checkpointing) options.interrupt = &stop;
  options.on_round = [callback, checkpointing, &stop, &held](int round, const ElboTerms& terms, double seconds) {
    py::gil_scoped_acquire gil;
    if (held) throw *held;  // a round since the interrupt wrote no checkpoint
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      // Python runs its signal handlers in the callback too: Ctrl-C may surface there.
      if (!callback->is_none()) (*callback)(round, terms.elbo_per_entry(), seconds);
    } catch (py::error_already_set& e) {
      if (!checkpointing || !e.matches(PyExc_KeyboardInterrupt)) throw;
      held = std::make_unique<py::error_already_set>(e);
      stop = SIGINT;
    }
  };
  FitResult result;
  RestartReport restart_report;
  try {
    py::gil_scoped_release release;
    result = restarts.restarts > 1 ? fit_with_restarts(sequences, config, options, restarts, &restart_report)
                                   : fit_model(sequences, config, options);
  } catch (const FitInterrupted& e) {
    if (!held) throw;
    const std::string note = e.checkpoint_written()
                                 ? std::string(e.what()) + "; checkpoint written to " + options.checkpoint_path +
                                       " (continue with resume=\"" + options.checkpoint_path + "\")"
                                 : std::string(e.what()) + "; no checkpoint written";
    PyErr_SetString(PyExc_KeyboardInterrupt, note.c_str());
    throw py::error_already_set();
  }
  PyModel out{std::move(result.model), fit_report_dict(result.report)};
  if (!latent_note.empty()) out.report["latent_choice"] = latent_note;
  if (restarts.restarts > 1) out.report["restarts"] = restart_report.BriefReport();
  return out;
}

// After each round of inference, with the GIL: Python's signal handlers (Ctrl-C raises
// KeyboardInterrupt, which ends the inference).
InferOptions interruptible(InferOptions options) {
  options.on_round = [](int, const ElboTerms&, double) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  };
  return options;
}

// The normalised sequences and their posteriors under the model (infer_posteriors).
struct Posteriors {
  std::vector<Sequence> sequences;
  std::vector<RowMatrix> normalised;
  std::vector<VariationalParams> q;
};

Posteriors infer_for(const Model& model, const std::vector<PySequence>& input, const Arguments& a) {
  Posteriors p;
  p.sequences = to_sequences(input);
  const InferOptions options = interruptible(infer_options_from(a));
  py::gil_scoped_release release;
  p.normalised = normalise_for_model(model, p.sequences);
  p.q = infer_posteriors(model, p.normalised, options);
  return p;
}

py::tuple infer(const PyModel& m, const std::vector<PySequence>& input, const Tokens& tokens) {
  const Arguments a(tokens, inference_options(), {});
  const PredictionProtocol protocol = protocol_from(a);
  const Predictor predictor = predictor_from(a);
  const InferOptions options = interruptible(infer_options_from(a));
  const std::vector<Sequence> sequences = to_sequences(input);
  InferenceRun run;
  std::string metrics;
  {
    py::gil_scoped_release release;
    run = run_inference(m.model, sequences, protocol, options, predictor);
    metrics = metrics_json(run);
  }
  py::list out;
  for (SequenceInference& s : run.sequences) {
    py::dict d;
    d["name"] = s.name;
    d["columns"] = s.columns;
    d["states"] = to_numpy(most_likely_states(s.posterior.state_prob));
    d["latent_sd"] = to_numpy(RowMatrix(s.posterior.log_sd.array().exp().matrix()));
    d["prediction"] = to_numpy(std::move(s.prediction.mean));
    d["prediction_sd"] = to_numpy(std::move(s.prediction.sd));
    d["reconstruction"] = to_numpy(std::move(s.reconstruction.mean));
    d["state_probabilities"] = to_numpy(std::move(s.posterior.state_prob));
    d["latents"] = to_numpy(std::move(s.posterior.mean));
    d["log_density"] = s.log_density.size() > 0 ? py::object(to_numpy(std::move(s.log_density))) : py::none();
    out.append(d);
  }
  return py::make_tuple(out, metrics);
}

py::dict segments_dict(const std::vector<Segment>& segments) {
  const long n = static_cast<long>(segments.size());
  py::dict d;
  std::vector<int> start(n), end(n), state(n), duration(n);
  Eigen::VectorXd mean_posterior(n);
  for (long i = 0; i < n; ++i) {
    const Segment& s = segments[static_cast<size_t>(i)];
    start[i] = s.start, end[i] = s.end, state[i] = s.state, duration[i] = s.duration();
    mean_posterior[i] = s.mean_posterior;
  }
  d["start"] = to_numpy(start);
  d["end"] = to_numpy(end);
  d["state"] = to_numpy(state);
  d["mean_posterior"] = to_numpy(std::move(mean_posterior));
  d["duration"] = to_numpy(duration);
  return d;
}

py::list segment(const PyModel& m, const std::vector<PySequence>& input, const Tokens& tokens) {
  std::set<std::string> accepted = segment_options();
  accepted.insert(model_command_options().begin(), model_command_options().end());
  const Arguments a(tokens, accepted, {});
  const SegmentSettings settings = segment_settings_from(a);
  Posteriors p = infer_for(m.model, input, a);
  py::list out;
  for (size_t n = 0; n < p.q.size(); ++n) {
    const VariationalParams& q = p.q[n];
    const std::vector<int> states = segment_states(m.model, q, settings.viterbi, settings.min_duration);
    py::dict d;
    d["name"] = p.sequences[n].name;
    d["segments"] = segments_dict(segments_from_states(states, q.state_prob));
    d["states"] = to_numpy(states);
    d["state_probabilities"] = to_numpy(q.state_prob);
    out.append(d);
  }
  return out;
}

py::dict generate(const PyModel& m, const PySequence& seed_sequence, const Tokens& tokens) {
  std::set<std::string> accepted = generate_options();
  accepted.insert(model_command_options().begin(), model_command_options().end());
  const Arguments a(tokens, accepted, {});
  const ModelConfig& c = m.model.config();
  const GenerateOptions o = generate_options_from(a, c);
  Posteriors p = infer_for(m.model, {seed_sequence}, a);
  GeneratedFrames paths;
  {
    py::gil_scoped_release release;
    paths = generate_from(m.model, p.q.front(), o);
  }
  py::dict d;
  d["frames"] = to_numpy(std::move(paths.frames));
  d["states"] = to_numpy(paths.states);
  py::list samples, sample_states;
  for (size_t i = 0; i < paths.samples.size(); ++i) {
    samples.append(to_numpy(std::move(paths.samples[i])));
    sample_states.append(to_numpy(paths.sample_states[i]));
  }
  d["samples"] = samples;
  d["sample_states"] = sample_states;
  d["columns"] = m.model.columns;
  return d;
}

py::list forecast(const PyModel& m, const std::vector<PySequence>& input, const Tokens& tokens) {
  std::set<std::string> accepted = forecast_options();
  accepted.insert(model_command_options().begin(), model_command_options().end());
  const Arguments a(tokens, accepted, {});
  const ForecastSettings settings = forecast_settings_from(a);
  const InferOptions options = interruptible(infer_options_from(a));
  const Model& model = m.model;
  const int lag = model.config().max_lag();
  py::list out;
  for (const PySequence& in : input) {
    const Sequence full = to_sequence(in);
    Sequence context;
    FrameForecast f;
    {
      py::gil_scoped_release release;
      // As `switchdyn forecast`: from the context's posterior.
      context = forecast_context(full, settings.holdout, lag);
      const std::vector<RowMatrix> x = normalise_for_model(model, {context});
      const VariationalParams q = infer_posteriors(model, x, options).front();
      f = forecast_after(model, x[0], q, settings.steps, settings.samples, settings.seed);
    }
    py::dict d;
    d["name"] = context.name;
    d["forecast"] = to_numpy(std::move(f.mean));
    d["forecast_sd"] = to_numpy(std::move(f.sd));
    d["states"] = to_numpy(f.states);
    out.append(d);
  }
  return out;
}

py::list impute(const PyModel& m, const std::vector<PySequence>& input, const Tokens& tokens) {
  std::set<std::string> accepted = impute_options();
  accepted.insert(model_command_options().begin(), model_command_options().end());
  const Arguments a(tokens, accepted, {});
  const Imputer imputer = imputer_from(a);
  Posteriors p = infer_for(m.model, input, a);
  py::list out;
  for (size_t n = 0; n < p.q.size(); ++n) {
    const Sequence& s = p.sequences[n];
    Imputation imputation;
    {
      py::gil_scoped_release release;
      imputation = imputer == Imputer::kCombined
                       ? impute_combined(m.model, s, p.q[n], interruptible(infer_options_from(a)))
                       : impute_from(m.model, s.values, p.q[n], imputer);
    }
    py::dict d;
    d["name"] = s.name;
    d["imputed"] = to_numpy(std::move(imputation.mean));
    d["imputed_sd"] = to_numpy(std::move(imputation.sd));
    out.append(d);
  }
  return out;
}

std::vector<std::string> sorted(const std::set<std::string>& names) { return {names.begin(), names.end()}; }

std::set<std::string> with(std::set<std::string> a, const std::set<std::string>& b) {
  a.insert(b.begin(), b.end());
  return a;
}

}  // namespace
}  // namespace switchdyn

PYBIND11_MODULE(_switchdyn, m) {
  using namespace switchdyn;
  m.doc() = "The compiled core of the switchdyn package; use the functions of `switchdyn` instead.";
  // Bad input (an option value, a file, a sequence) is the CLI's UsageError or InputError:
  // ValueError here, with the CLI's message.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const UsageError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  m.attr("version") = library_version();

  // Accepted option names (command-line spelling) per function: the Python layer checks
  // keyword arguments against them, so an unknown one is a TypeError naming it.
  py::dict names;
  names["read_motion"] = py::make_tuple(sorted(read_valued_options()), sorted(data_flag_options()));
  names["fit"] = py::make_tuple(sorted(fit_valued_options()), sorted(fit_tuning_flags()));
  names["infer"] = py::make_tuple(sorted(inference_options()), Tokens{});
  names["segment"] = py::make_tuple(sorted(with(segment_options(), model_command_options())), Tokens{});
  names["generate"] = py::make_tuple(sorted(with(generate_options(), model_command_options())), Tokens{});
  names["forecast"] = py::make_tuple(sorted(with(forecast_options(), model_command_options())), Tokens{});
  names["impute"] = py::make_tuple(sorted(with(impute_options(), model_command_options())), Tokens{});
  m.attr("option_names") = names;

  m.def("read_motion", &read_motion, py::arg("path"), py::arg("tokens"));
  // Negative: the simulator's default.
  m.def("simulate_pendulum", [](int frames, double noise, long seed) {
    PendulumOptions o;
    if (frames >= 0) o.num_frames = frames;
    if (noise >= 0) o.noise_sd = noise;
    if (seed >= 0) o.seed = static_cast<uint64_t>(seed);
    if (o.num_frames < 3) throw InputError("simulate_pendulum: frames must be at least 3, got " + std::to_string(o.num_frames));
    Sequence s = simulate_pendulum(o);
    s.name = "pendulum";
    return sequence_dict(std::move(s));
  });
  // The model shape a fit gets from no options (the CLI's defaults), for the docstring.
  m.def("fit_defaults", [] {
    const Arguments none({}, fit_valued_options(), fit_tuning_flags());
    const ModelConfig c = model_config_from(none);
    const FitOptions o = fit_options_from(none);
    py::dict d;
    d["seed"] = o.seed;
    d["threads"] = o.num_threads;
    d["states"] = c.num_states;
    d["latent"] = c.latent_dim;
    d["lags"] = c.lags;
    return d;
  });
  m.def("expand_paths", &expand_paths, py::arg("paths"));
  m.def("format_progress_line", &ProgressPrinter::format_line, py::arg("label"), py::arg("round"), py::arg("max_rounds"),
        py::arg("elbo_per_entry"), py::arg("seconds"), py::arg("seconds_left"));
  m.attr("progress_log_interval") = ProgressOptions().log_interval_s;
  m.def("estimate_seconds_left", &estimate_seconds_left, py::arg("round"), py::arg("max_rounds"), py::arg("seconds"));
  m.def("max_rounds", [](const Tokens& tokens) {
    return fit_options_from(Arguments(tokens, fit_valued_options(), fit_tuning_flags())).max_rounds;
  });

  py::class_<PyModel>(m, "Model")
      .def_property_readonly("states", [](const PyModel& p) { return p.model.config().num_states; })
      .def_property_readonly("latent", [](const PyModel& p) { return p.model.config().latent_dim; })
      .def_property_readonly("lags", [](const PyModel& p) { return p.model.config().lags; })
      .def_property_readonly("columns", [](const PyModel& p) { return p.model.columns; })
      .def_property_readonly("fps", [](const PyModel& p) { return p.model.frame_rate; })
      .def_property_readonly("seed", [](const PyModel& p) { return p.model.seed; })
      .def_property_readonly("fit_options", [](const PyModel& p) { return p.model.fit_options; })
      .def_property_readonly("training_frames", [](const PyModel& p) { return p.model.training_frames; })
      .def_property_readonly("report", [](const PyModel& p) { return p.report; })
      .def("save", [](const PyModel& p, const std::string& path) { save_model(p.model, path); })
      .def("serialize", [](const PyModel& p) { return py::bytes(serialize_model(p.model)); })
      .def("infer", &infer)
      .def("segment", &segment)
      .def("generate", &generate)
      .def("forecast", &forecast)
      .def("impute", &impute);

  m.def("fit", [](const std::vector<PySequence>& input, const Tokens& tokens, py::object progress) {
    return fit(input, tokens, std::move(progress));
  });
  m.def("load", [](const std::string& path) {
    PyModel p;
    p.model = load_model(path);
    return p;
  });
}
