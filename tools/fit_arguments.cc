#include "tools/fit_arguments.h"

#include <algorithm>

#include "datasets/output_folder.h"
#include "solvers/train/initialize.h"

namespace switchdyn {

const std::set<std::string>& fit_tuning_options() {
  static const std::set<std::string> options = {"--transition", "--switching", "--kl-weight", "--max-rounds",
                                                "--min-rounds", "--iterations", "--generative-iterations", "--window", "--tolerance",
                                                "--min-obs-sd", "--strategy", "--normalize", "--state-warmup", "--prefit", "--prefit-rounds", "--init",
                                                "--initial-state-confidence", "--transition-frames", "--min-state-weight", "--state-prior-sd",
                                                "--state-posterior", "--stop", "--states-from", "--segment-duration"};
  return options;
}

const std::set<std::string>& fit_tuning_flags() {
  static const std::set<std::string> flags = {"--sampled-reconstruction", "--learn-initial-priors"};
  return flags;
}

const std::set<std::string>& fit_model_options() {
  static const std::set<std::string> options = [] {
    std::set<std::string> o = fit_tuning_options();
    o.insert({"--states", "--latent", "--lags", "--seed", "--threads", "--restarts", "--restart-criterion"});
    return o;
  }();
  return options;
}

ModelConfig model_config_from(const Arguments& a) {
  ModelConfig c;
  c.num_states = static_cast<int>(a.integer_or("--states", c.num_states, 1, 64));
  c.latent_dim = static_cast<int>(a.integer_or("--latent", c.latent_dim, 1, 256));
  if (a.has("--lags")) c.lags = parse_lags(a.text("--lags"));
  if (a.has("--transition")) c.transition = parse_transition_type(a.text("--transition"));
  if (a.has("--switching")) c.switching = parse_switch_type(a.text("--switching"));
  c.validate();
  return c;
}

FitOptions fit_options_from(const Arguments& a) {
  FitOptions o;
  o.seed = static_cast<uint64_t>(a.integer_or("--seed", 0, 0, 1L << 62));
  o.num_threads = static_cast<int>(a.integer_or("--threads", 1, 1, 256));
  o.kl_weight = a.number_or("--kl-weight", o.kl_weight, 1e-9, 1e6);
  o.max_rounds = static_cast<int>(a.integer_or("--max-rounds", o.max_rounds, 1, 1000000));
  o.min_rounds = static_cast<int>(a.integer_or("--min-rounds", std::min(o.min_rounds, o.max_rounds), 1, o.max_rounds));
  o.iterations_per_round = static_cast<int>(a.integer_or("--iterations", o.iterations_per_round, 1, 1000));
  o.generative_iterations =
      static_cast<int>(a.integer_or("--generative-iterations", o.generative_iterations, 1, 1000));
  o.convergence_window = static_cast<int>(a.integer_or("--window", o.convergence_window, 1, 1000));
  o.state_warmup_rounds = static_cast<int>(a.integer_or("--state-warmup", o.state_warmup_rounds, 0, 1000000));
  if (a.has("--prefit")) o.prefit = parse_prefit(a.text("--prefit"));
  o.prefit_rounds = static_cast<int>(a.integer_or("--prefit-rounds", o.prefit_rounds, 0, 1000000));
  o.initial_state_confidence = a.number_or("--initial-state-confidence", o.initial_state_confidence, 0.5, 0.9999);
  o.transition_frames = static_cast<int>(a.integer_or("--transition-frames", o.transition_frames, 0, 100000000));
  o.min_state_weight = a.number_or("--min-state-weight", o.min_state_weight, 0.0, 0.5);
  o.state_prior_sd = a.number_or("--state-prior-sd", o.state_prior_sd, 0.0, 1e6);
  o.elbo_tolerance = a.number_or("--tolerance", o.elbo_tolerance, 0.0, 1.0);
  o.min_obs_sd = a.number_or("--min-obs-sd", o.min_obs_sd, 1e-8, 1e3);
  o.sampled_reconstruction = a.has("--sampled-reconstruction");
  o.learn_initial_priors = a.has("--learn-initial-priors");
  if (a.has("--strategy")) o.strategy = parse_solve_strategy(a.text("--strategy"));
  if (a.has("--normalize")) o.normalization = parse_normalization_mode(a.text("--normalize"));
  if (a.has("--init")) o.initialization = parse_initialization_method(a.text("--init"));
  if (a.has("--state-posterior")) o.state_posterior = parse_state_posterior(a.text("--state-posterior"));
  if (a.has("--states-from")) o.states_from = parse_state_source(a.text("--states-from"));
  o.segment_duration = a.number_or("--segment-duration", 0.0, 0.0, 1e6);
  if (a.has("--stop")) o.stop = parse_stop_rule(a.text("--stop"));
  return o;
}

const std::set<std::string>& fit_checkpoint_options() {
  static const std::set<std::string> options = {"--checkpoint", "--checkpoint-every", "--resume"};
  return options;
}

void checkpoint_options_from(const Arguments& a, const RestartOptions& restarts, FitOptions* options, FitCheckpoint* resume) {
  if (a.has("--checkpoint-every") && !a.has("--checkpoint")) throw UsageError("--checkpoint-every needs --checkpoint FILE");
  options->checkpoint_every = static_cast<int>(a.integer_or("--checkpoint-every", 10, 1, 1000000));
  if (a.has("--checkpoint")) {
    options->checkpoint_path = a.text("--checkpoint");
    check_output_file(options->checkpoint_path, "--checkpoint");
  }
  if (restarts.restarts > 1 && (a.has("--checkpoint") || a.has("--resume"))) {
    throw UsageError("--restarts cannot be combined with --checkpoint or --resume");
  }
  if (a.has("--resume")) {
    *resume = load_checkpoint(a.text("--resume"));
    options->resume_from = resume;
    // Resuming keeps checkpointing to the same file unless told otherwise.
    if (options->checkpoint_path.empty()) options->checkpoint_path = a.text("--resume");
  }
}

RestartOptions restart_options_from(const Arguments& a) {
  RestartOptions o;
  o.restarts = static_cast<int>(a.integer_or("--restarts", 1, 1, 1000));
  o.criterion = parse_restart_criterion(a.text_or("--restart-criterion", "prediction"));
  return o;
}

InferOptions infer_options_from(const Arguments& a) {
  InferOptions o;
  o.seed = static_cast<uint64_t>(a.integer_or("--seed", 0, 0, 1L << 62));
  o.num_threads = static_cast<int>(a.integer_or("--threads", 1, 1, 256));
  if (a.has("--state-posterior")) o.state_posterior = parse_state_posterior(a.text("--state-posterior"));
  return o;
}

}  // namespace switchdyn
