#include "solvers/train/fit.h"

// fit_model: the data normalised, the model initialised, the state layer fitted, then the
// pre-fit (prefit.h) and the fit proper's rounds (rounds.h), with checkpoints. The measurements
// behind the constants of the round loop: docs/design_measurements.md.

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <future>
#include <sstream>

#include "datasets/errors.h"
#include "solvers/runtime/distributed.h"
#include "solvers/runtime/parallel.h"
#include "solvers/train/ar_hmm.h"
#include "solvers/train/checkpoint.h"
#include "solvers/train/initialize.h"
#include "solvers/train/prefit.h"
#include "solvers/train/rounds.h"
#include "solvers/infer/predict.h"
#include "solvers/train/validated_rounds.h"
#include "solvers/model/value_range.h"

#ifndef SWITCHDYN_VERSION
#define SWITCHDYN_VERSION "unknown"
#endif

namespace switchdyn {

std::string library_version() { return SWITCHDYN_VERSION; }

std::string to_string(Prefit prefit) {
  switch (prefit) {
    case Prefit::kNone: return "none";
    case Prefit::kOneState: return "one-state";
    case Prefit::kLinear: return "linear";
  }
  return "?";
}

int default_prefit_rounds(Prefit prefit) { return prefit == Prefit::kLinear ? 8 : 15; }

Prefit parse_prefit(const std::string& text) {
  for (Prefit p : {Prefit::kNone, Prefit::kOneState, Prefit::kLinear}) {
    if (text == to_string(p)) return p;
  }
  throw InputError("--prefit: expected none, one-state or linear, got '" + text + "'");
}

std::string to_string(StopRule rule) { return rule == StopRule::kValidation ? "validation" : "elbo"; }

StopRule parse_stop_rule(const std::string& text) {
  if (text == "elbo") return StopRule::kElbo;
  if (text == "validation") return StopRule::kValidation;
  throw InputError("--stop: expected elbo or validation, got '" + text + "'");
}

std::string to_string(SolveStrategy strategy) { return strategy == SolveStrategy::kJoint ? "joint" : "alternating"; }

SolveStrategy parse_solve_strategy(const std::string& text) {
  if (text == "alternating") return SolveStrategy::kAlternating;
  if (text == "joint") return SolveStrategy::kJoint;
  throw InputError("--strategy: expected alternating or joint, got '" + text + "'");
}

std::string to_string(StateSource source) { return source == StateSource::kData ? "data" : "dynamics"; }

StateSource parse_state_source(const std::string& text) {
  if (text == "data") return StateSource::kData;
  if (text == "dynamics") return StateSource::kDynamics;
  throw InputError("--states-from: expected data or dynamics, got '" + text + "'");
}

std::string FitOptions::describe() const {
  std::ostringstream out;
  out << "max_rounds=" << max_rounds << " min_rounds=" << min_rounds << " iterations_per_round=" << iterations_per_round
      << " convergence_window=" << convergence_window << " elbo_tolerance=" << elbo_tolerance
      << " kl_weight=" << kl_weight << " sampled_reconstruction=" << sampled_reconstruction
      << " learn_initial_priors=" << learn_initial_priors << " min_obs_sd=" << min_obs_sd << " strategy=" << to_string(strategy)
      << " normalize=" << to_string(normalization) << " generative_iterations=" << generative_iterations
      << " state_warmup_rounds=" << state_warmup_rounds << " initial_state_confidence=" << initial_state_confidence
      << " transition_frames=" << transition_frames << " min_state_weight=" << min_state_weight << " state_prior_sd=" << state_prior_sd
      << " state_posterior=" << to_string(state_posterior)
      << " threads=" << num_threads << " seed=" << seed;
  if (initialization != InitializationMethod::kPca) out << " init=" << to_string(initialization);
  out << " prefit=" << to_string(prefit) << " prefit_rounds=" << prefit_rounds_used();
  if (stop != StopRule::kElbo) out << " stop=" << to_string(stop);
  if (states_from != StateSource::kData) out << " states_from=" << to_string(states_from);
  if (segment_duration > 0) out << " segment_duration=" << segment_duration;
  return out.str();
}

SolveTimes& SolveTimes::operator+=(const SolveTimes& other) {
  solves += other.solves;
  iterations += other.iterations;
  total += other.total;
  linear_solver += other.linear_solver;
  jacobian_evaluation += other.jacobian_evaluation;
  residual_evaluation += other.residual_evaluation;
  return *this;
}

SolverTimes& SolverTimes::operator+=(const SolverTimes& other) {
  variational += other.variational;
  generative += other.generative;
  joint += other.joint;
  return *this;
}

std::string FitReport::BriefReport() const {
  std::ostringstream out;
  const char* ending = numerical_failure      ? "stopped (non-finite ELBO)"
                       : !validation.empty() ? "stopped at the rounds chosen on held-out ends"
                       : converged           ? "converged"
                                             : "stopped at max rounds";
  out << ending << " after " << rounds << " rounds in " << seconds << " s; " << final_terms.brief();
  if (!validation.empty()) {
    out << "; fit proper's rounds chosen by held-out one-step NRMSE %:";
    for (const ValidationCheck& c : validation) out << " " << c.rounds << ":" << c.nrmse;
    out << " -> " << validated_rounds;
  }
  return out.str();
}

void validate_training_data(const std::vector<Sequence>& sequences, const ModelConfig& config) {
  config.validate();
  if (sequences.empty()) throw InputError("--data: no sequences given");
  const Sequence& first = sequences.front();
  long frames = 0;
  for (const Sequence& s : sequences) {
    const std::string where = s.source.empty() ? s.name : s.source;
    if (s.columns != first.columns) {
      throw InputError(where + ": columns differ from those of " + (first.source.empty() ? first.name : first.source) +
                       " (" + std::to_string(s.columns.size()) + " vs " + std::to_string(first.columns.size()) +
                       " columns); every sequence of a fit must have the same channels in the same order");
    }
    if (s.num_frames() < config.max_lag() + 1) {
      throw InputError(where + ": " + std::to_string(s.num_frames()) + " frames, but lags up to " +
                       std::to_string(config.max_lag()) + " need at least " + std::to_string(config.max_lag() + 1));
    }
    if (s.values.array().isNaN().all()) throw InputError(where + ": every value is missing");
    check_value_range(s);
    check_channel_spread(s);
    frames += s.num_frames();
  }
  for (int c = 0; c < first.num_channels(); ++c) {
    bool any = false;
    for (const Sequence& s : sequences) any = any || !s.values.col(c).array().isNaN().all();
    if (!any) throw InputError("channel '" + first.columns[c] + "' is missing in every frame of every sequence; drop it");
  }
  if (frames < config.num_states) {
    throw InputError("--states " + std::to_string(config.num_states) + " is more than the " + std::to_string(frames) +
                     " frames of data");
  }
}

namespace {

// A checkpoint continues only the fit it came from: same options, channels and data.
void check_checkpoint_matches(const FitCheckpoint& cp, const Model& model, const ModelConfig& config,
                              const std::vector<RowMatrix>& data) {
  const std::string what = "--resume: the checkpoint is of another fit: ";
  const ModelConfig& c = cp.model.params.config;
  if (c.num_states != config.num_states || c.latent_dim != config.latent_dim || c.lags != config.lags ||
      c.transition != config.transition || c.switching != config.switching) {
    throw InputError(what + "it has S=" + std::to_string(c.num_states) + " K=" + std::to_string(c.latent_dim) + " lags {" +
                     format_lags(c.lags) + "} " + to_string(c.transition) + ", this fit S=" + std::to_string(config.num_states) +
                     " K=" + std::to_string(config.latent_dim) + " lags {" + format_lags(config.lags) + "} " +
                     to_string(config.transition));
  }
  if (cp.model.fit_options != model.fit_options) {
    throw InputError(what + "its options are '" + cp.model.fit_options + "', this fit's are '" + model.fit_options + "'");
  }
  if (cp.model.columns != model.columns) throw InputError(what + "its channels differ from the data's");
  if (cp.model.training_frames != model.training_frames || cp.posteriors.size() != data.size()) {
    throw InputError(what + "it was fitted on " + std::to_string(cp.posteriors.size()) + " sequences of " +
                     std::to_string(cp.model.training_frames) + " frames, the data has " + std::to_string(data.size()) +
                     " of " + std::to_string(model.training_frames));
  }
  for (size_t n = 0; n < data.size(); ++n) {
    if (cp.posteriors[n].num_frames() != data[n].rows()) throw InputError(what + "sequence " + std::to_string(n + 1) + " has other frames");
  }
  if ((cp.model.normalization.offset.array() != model.normalization.offset.array()).any() ||
      (cp.model.normalization.scale.array() != model.normalization.scale.array()).any()) {
    throw InputError(what + "the data's normalisation differs (other values in the files?)");
  }
}

}  // namespace

FitResult fit_model(const std::vector<Sequence>& sequences, const ModelConfig& config, const FitOptions& options) {
  validate_training_data(sequences, config);
  if (options.segment_duration > 0 && uses_state_layer(config, options) && !(sequences.front().frame_rate > 0)) {
    const std::string where = sequences.front().source.empty() ? sequences.front().name : sequences.front().source;
    throw InputError(where + ": --segment-duration is in seconds, but the data has no frame rate (give it with --fps)");
  }
  if (options.stop == StopRule::kValidation) return fit_with_validated_rounds(sequences, config, options);
  FitResult result;
  Model& model = result.model;
  model.columns = sequences.front().columns;
  model.seed = options.seed;
  model.fit_options = options.describe();
  model.library_version = library_version();
  model.frame_rate = sequences.front().frame_rate;

  std::vector<const RowMatrix*> raw;
  for (const Sequence& s : sequences) raw.push_back(&s.values);
  model.normalization = Normalization::compute(raw, options.normalization);
  std::vector<RowMatrix> data;
  std::vector<RangeOfFrames> ranges;
  for (const Sequence& s : sequences) {
    data.push_back(model.normalization.apply(s.values));
    ranges.push_back({0, s.num_frames()});
    model.training_frames += s.num_frames();
  }

  if (options.processes && options.processes->size() > 1) {
    if (options.strategy == SolveStrategy::kJoint) {
      throw InputError("--strategy joint solves one problem over every sequence in one process: run it without mpirun");
    }
    std::vector<const double*> blocks;
    std::vector<long> sizes;
    for (const RowMatrix& x : data) blocks.push_back(x.data()), sizes.push_back(x.size());
    std::ostringstream text;
    text << options.describe() << ' ' << config.num_states << ' ' << config.latent_dim << ' ' << format_lags(config.lags)
         << ' ' << to_string(config.transition) << ' ' << to_string(config.switching);
    check_same_on_every_rank(*options.processes, fingerprint(blocks, sizes, text.str()), "data or options");
  }
  std::mt19937_64 rng(options.seed);
  // The state layer reads only the data and its own generator: with threads to spare it is
  // fitted while the model is initialised (on one thread) and pre-fitted, each on the threads
  // the other leaves idle; on one thread, where it is applied.
  std::future<ArHmmFit> state_layer;
  if (uses_state_layer(config, options)) {
    const auto policy = options.num_threads > 1 ? std::launch::async : std::launch::deferred;
    state_layer = std::async(policy, [&] { return fit_state_layer(data, model.frame_rate, config, options); });
  }
  const int prefit_rounds = prefit_length(options, config);
  // The one-state pre-fit reads neither the state layer nor what it plants: it fits one
  // transition from the latents alone and then gives it to every state, and its q(s) is 1. So
  // the layer goes on beside the pre-fit and its states are assigned after it (the switching
  // depends on the states only), with the same result as before the pre-fit. Nothing reads
  // initialize_model's own state assignment then, so it is not made.
  const bool layer_beside_prefit =
      state_layer.valid() && !options.resume_from && options.prefit == Prefit::kOneState && prefit_rounds > 0;
  if (options.resume_from) {
    check_checkpoint_matches(*options.resume_from, model, config, data);
    model.params = options.resume_from->model.params;
    result.posteriors = options.resume_from->posteriors;  // the random state is restored by run_rounds
  } else {
    model.params = GenerativeParams::zeros(config, sequences.front().num_channels());
    InitializationOptions init;
    init.min_obs_sd = options.min_obs_sd;
    init.state_confidence = options.initial_state_confidence;
    init.method = options.initialization;
    init.initial_assignment = !layer_beside_prefit;
    initialize_model(pointers(data), init, &rng, &model.params, &result.posteriors);
  }
  auto apply_state_layer = [&]() {
    const ArHmmFit layer = state_layer.get();
    model.state_layer = layer.model;
    parallel_for(static_cast<int>(data.size()), options.num_threads, [&](int n) {
      result.posteriors[n].state_evidence = ar_hmm_log_evidence(layer.model, data[n]);
    });
    if (options.resume_from) return;
    if (layer_beside_prefit) {
      assign_states(layer.state_prob, options.initial_state_confidence, &model.params, &result.posteriors);
    } else {
      initialize_from_states(layer.state_prob, options.initial_state_confidence, &model.params, &result.posteriors);
    }
  };
  if (state_layer.valid() && !layer_beside_prefit) apply_state_layer();

  RoundSettings settings{options.max_rounds, options.min_rounds, options.iterations_per_round,
                               options.convergence_window, options.elbo_tolerance, options.kl_weight,
                               options.sampled_reconstruction, options.learn_initial_priors, true, options.strategy, options.num_threads,
                               options.min_obs_sd, options.on_round};
  settings.generative_iterations = options.generative_iterations;
  settings.on_model = options.on_model;
  settings.state_warmup_rounds = options.state_warmup_rounds;
  settings.transition_frames = options.transition_frames;
  settings.min_state_weight = options.min_state_weight;
  settings.state_posterior = options.state_posterior;
  settings.checkpoint_every = options.checkpoint_every;
  settings.interrupt = options.interrupt;
  settings.processes = options.processes;
  FitReport prefit_report;  // of the pre-fit, when there is one
  FitCheckpoint main_phase;
  settings.resume = options.resume_from;
  if (options.resume_from && prefit_rounds > 0) {
    main_phase = main_phase_of(*options.resume_from, prefit_rounds, &prefit_report);
    settings.resume = &main_phase;
  }
  if (!options.checkpoint_path.empty()) {
    settings.save_checkpoint = [&](const FitCheckpoint& state) {
      FitCheckpoint cp = state;
      if (prefit_rounds > 0) {
        cp.history = after_prefit(prefit_report, prefit_rounds, state.history);
        cp.next_round += prefit_rounds;
      }
      const GenerativeParams params = cp.model.params;
      cp.model = model;  // provenance, normalisation and columns of this fit
      cp.model.params = params;
      if (!options.processes || options.processes->rank() == 0) save_checkpoint(cp, options.checkpoint_path);
    };
  }
  if (prefit_rounds > 0 && !options.resume_from) {
    RoundSettings first = settings;
    first.max_rounds = first.min_rounds = prefit_rounds;
    first.save_checkpoint = nullptr;
    first.on_model = nullptr;
    prefit_report = run_prefit(options.prefit, pointers(data), ranges, first, &rng, &model.params, &result.posteriors);
  }
  if (layer_beside_prefit) apply_state_layer();
  settings.round_offset = prefit_rounds;
  settings.seconds_offset = prefit_report.seconds;
  if (!prefit_report.history.empty()) settings.elbo_before = prefit_report.history.back().terms.elbo_per_entry();
  // After the one-state pre-fit every state's transition is the same, so q(s) computed from
  // them would forget the initial assignment: the first round of the fit proper keeps it, and
  // each state's network first moves towards its own frames.
  if (prefit_rounds > 0 && options.prefit == Prefit::kOneState) {
    settings.state_warmup_rounds = std::max(settings.state_warmup_rounds, 1);
    // The prior's centre: the pre-fit's transition, now every state's (a resumed fit's from its
    // checkpoint; one of format 1 has none, its fit had no prior, and goes on without it).
    if (options.state_prior_sd > 0.0) {
      settings.transition_prior_centre =
          options.resume_from ? options.resume_from->transition_prior_centre : model.params.transition.front();
      if (!settings.transition_prior_centre.empty()) settings.transition_prior_sd = options.state_prior_sd;
    }
  }
  result.report = run_rounds(pointers(data), ranges, settings, &rng, &model.params, &result.posteriors);
  if (prefit_rounds > 0) result.report = after_prefit(prefit_report, prefit_rounds, std::move(result.report));
  model.carry_sd = carried_residual_sd(model.params, pointers(data), result.posteriors);
  model.error_autocorrelation = carried_error_autocorrelation(model.params, pointers(data), result.posteriors);
  return result;
}

bool uses_state_layer(const ModelConfig& config, const FitOptions& options) {
  return options.states_from == StateSource::kData && config.num_states > 1;
}

ArHmmFit fit_state_layer(const std::vector<RowMatrix>& normalised, double frame_rate, const ModelConfig& config,
                         const FitOptions& options) {
  // Its own generator, seeded from the fit's seed: the layer is refitted identically on
  // --resume and by the validation checks, and the fit's own stream is left as it was.
  ArHmmOptions layer_options;
  layer_options.states = config.num_states;
  layer_options.seed = options.seed;
  layer_options.segment_frames = options.segment_duration * frame_rate;
  layer_options.num_threads = options.num_threads;
  return fit_ar_hmm(pointers(normalised), layer_options);
}
}  // namespace switchdyn
