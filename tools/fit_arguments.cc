#include "tools/fit_arguments.h"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <sstream>

#include "datasets/output_folder.h"
#include "solvers/train/initialize.h"
#include "solvers/train/latent_size.h"

namespace switchdyn {

const std::vector<AdvancedSetting>& fit_advanced_settings() {
  static const std::vector<AdvancedSetting> settings = {
      {"switching", "recurrent|nonrecurrent", "recurrent",
       "p(s_t | s_{t-1}, z_{t-1}) (the paper's recurrent switching) or p(s_t | s_{t-1})"},
      {"states-from", "data|dynamics", "data",
       "the motion states from an AR-HMM on the data's principal coordinates (data), or the paper's q(s) "
       "from the deep prior's transition densities (dynamics)"},
      {"state-posterior", "chain|filtered", "chain",
       "q(s) as a Markov chain by forward-backward, or independent frames by the paper's forward sweep (eq. 7)"},
      {"prefit", "one-state|linear|none", "one-state",
       "a simpler model fitted first: one state copied into every state, each transition's linear part, or none"},
      {"prefit-rounds", "N", "15 one-state, 8 linear", "rounds of the pre-fit, before the fit proper's"},
      {"state-prior-sd", "SD", "1",
       "after the one-state pre-fit, each state's transition weights get the prior N(shared weights, SD^2); 0 = none"},
      {"kl-weight", "B", "1", "the weight of the KL terms in the ELBO (beta; 1 is the ELBO itself)"},
      {"sampled-reconstruction", "", "off",
       "the reconstruction term at one sample of z_t (the paper's estimator) instead of its exact expectation"},
      {"learn-initial-priors", "", "off", "learn the prior of the first frames' latents instead of N(0, I)"},
      {"init", "pca|random", "pca", "initialise the emission and latents by PCA, or at random (the paper's)"},
      {"normalize", "channel-mean|global|channel|none", "channel-mean",
       "standardisation of the data before fitting (stored in the model)"},
      {"min-obs-sd", "SD", "0.01", "floor of the emission noise sd, in normalised units"},
      {"iterations", "N", "2", "accepted Levenberg-Marquardt steps per round and sub-problem"},
      {"window", "N", "5", "rounds per window of the ELBO's convergence rule"},
      {"tolerance", "T", "0.0001", "relative ELBO gain per window below which the fit has converged"},
      {"restart-criterion", "prediction|elbo", "prediction",
       "which of --restarts N fits is kept: the lowest one-step NRMSE on the training data, or the best ELBO"},
  };
  return settings;
}

namespace {

bool is_flag(const AdvancedSetting& s) { return s.value.empty(); }

const AdvancedSetting* find_advanced(const std::string& key) {
  for (const AdvancedSetting& s : fit_advanced_settings()) {
    if (s.key == key) return &s;
  }
  return nullptr;
}

std::string advanced_keys() {
  std::string keys;
  for (const AdvancedSetting& s : fit_advanced_settings()) keys += (keys.empty() ? "" : ", ") + s.key;
  return keys;
}

// A choice parsed by the library's own parser, its error naming the setting as the user gave it.
template <typename Parse>
auto advanced_choice(const Arguments& adv, const std::string& key, Parse parse) {
  try {
    return parse(adv.text("--advanced " + key));
  } catch (const std::exception& e) {
    const std::string what = e.what();
    throw UsageError("--advanced " + key + ":" + what.substr(what.find(':') + 1));
  }
}

}  // namespace

Arguments advanced_arguments(const Arguments& a, const std::set<std::string>& only) {
  std::vector<std::string> tokens;
  std::set<std::string> valued, flags;
  for (const AdvancedSetting& s : fit_advanced_settings()) (is_flag(s) ? flags : valued).insert("--advanced " + s.key);
  for (const std::string& item : a.list("--advanced")) {
    const std::string key = item.substr(0, item.find('='));
    const AdvancedSetting* setting = find_advanced(key);
    if (!setting || (!only.empty() && !only.count(key))) {
      std::string keys = advanced_keys();
      if (!only.empty()) {
        keys.clear();
        for (const std::string& k : only) keys += (keys.empty() ? "" : ", ") + k;
      }
      throw UsageError("--advanced: unknown setting '" + key + "' (settings here: " + keys +
                       "; `switchdyn fit --advanced help` describes them)");
    }
    const bool has_value = item.find('=') != std::string::npos;
    if (is_flag(*setting) && has_value) throw UsageError("--advanced " + key + ": a switch, it takes no value");
    if (!is_flag(*setting) && !has_value) {
      throw UsageError("--advanced " + key + ": needs a value, as " + key + "=" + setting->value);
    }
    tokens.push_back("--advanced " + item);
  }
  try {
    return Arguments(tokens, valued, flags);
  } catch (const UsageError& e) {
    const std::string what = e.what();
    throw UsageError(what.rfind("option ", 0) == 0 ? what.substr(7) : what);  // "option --advanced x given twice"
  }
}

void print_advanced_settings() {
  std::printf("switchdyn fit --advanced KEY=VALUE [KEY=VALUE ...]   (also select; infer takes state-posterior)\n"
              "Settings for the paper's ablations and for solver experts; the defaults are the settings that\n"
              "docs/results.md measured best. A switch is given by its KEY alone.\n\n");
  for (const AdvancedSetting& s : fit_advanced_settings()) {
    const std::string form = is_flag(s) ? s.key : s.key + "=" + s.value;
    std::printf("  %s   (default %s)\n", form.c_str(), s.defaults.c_str());
    // The description in lines of at most 90 characters, indented under the setting.
    std::string line;
    std::istringstream words(s.description);
    for (std::string word; words >> word;) {
      if (!line.empty() && line.size() + 1 + word.size() > 90) {
        std::printf("      %s\n", line.c_str());
        line.clear();
      }
      line += (line.empty() ? "" : " ") + word;
    }
    if (!line.empty()) std::printf("      %s\n", line.c_str());
  }
}

const std::set<std::string>& fit_tuning_options() {
  static const std::set<std::string> options = {"--transition", "--max-rounds", "--min-rounds", "--stop",
                                                "--segment-duration", "--advanced"};
  return options;
}

const std::set<std::string>& fit_tuning_flags() {
  static const std::set<std::string> flags = {};
  return flags;
}

const std::set<std::string>& fit_model_options() {
  static const std::set<std::string> options = [] {
    std::set<std::string> o = fit_tuning_options();
    o.insert({"--states", "--latent", "--lags", "--seed", "--threads", "--restarts"});
    return o;
  }();
  return options;
}

std::string latent_dim_from_data(const Arguments& a, const std::vector<Sequence>& sequences, const FitOptions& options,
                                 ModelConfig* config) {
  if (a.has("--latent")) return "";
  validate_training_data(sequences, *config);  // the PCA below needs the fit's checks first
  const LatentSizeChoice choice = choose_latent_dim(sequences, options.normalization);
  config->latent_dim = choice.latent_dim;
  config->validate();
  return choice.explanation();
}

SwitchType switching_from(const Arguments& a) {
  const Arguments adv = advanced_arguments(a);
  return adv.has("--advanced switching") ? advanced_choice(adv, "switching", parse_switch_type) : ModelConfig().switching;
}

ModelConfig model_config_from(const Arguments& a) {
  ModelConfig c;
  c.num_states = static_cast<int>(a.integer_or("--states", c.num_states, 1, 64));
  c.latent_dim = static_cast<int>(a.integer_or("--latent", c.latent_dim, 1, 256));
  if (a.has("--lags")) c.lags = parse_lags(a.text("--lags"));
  if (a.has("--transition")) c.transition = parse_transition_type(a.text("--transition"));
  c.switching = switching_from(a);
  c.validate();
  return c;
}

FitOptions fit_options_from(const Arguments& a) {
  const Arguments adv = advanced_arguments(a);
  FitOptions o;
  o.seed = static_cast<uint64_t>(a.integer_or("--seed", 0, 0, 1L << 62));
  o.num_threads = static_cast<int>(a.integer_or("--threads", 1, 1, 256));
  o.max_rounds = static_cast<int>(a.integer_or("--max-rounds", o.max_rounds, 1, 1000000));
  o.min_rounds = static_cast<int>(a.integer_or("--min-rounds", std::min(o.min_rounds, o.max_rounds), 1, o.max_rounds));
  o.segment_duration = a.number_or("--segment-duration", 0.0, 0.0, 1e6);
  if (a.has("--stop")) o.stop = parse_stop_rule(a.text("--stop"));
  o.kl_weight = adv.number_or("--advanced kl-weight", o.kl_weight, 1e-9, 1e6);
  o.iterations_per_round = static_cast<int>(adv.integer_or("--advanced iterations", o.iterations_per_round, 1, 1000));
  o.convergence_window = static_cast<int>(adv.integer_or("--advanced window", o.convergence_window, 1, 1000));
  o.prefit_rounds = static_cast<int>(adv.integer_or("--advanced prefit-rounds", o.prefit_rounds, 0, 1000000));
  o.state_prior_sd = adv.number_or("--advanced state-prior-sd", o.state_prior_sd, 0.0, 1e6);
  o.elbo_tolerance = adv.number_or("--advanced tolerance", o.elbo_tolerance, 0.0, 1.0);
  o.min_obs_sd = adv.number_or("--advanced min-obs-sd", o.min_obs_sd, 1e-8, 1e3);
  o.sampled_reconstruction = adv.has("--advanced sampled-reconstruction");
  o.learn_initial_priors = adv.has("--advanced learn-initial-priors");
  if (adv.has("--advanced prefit")) o.prefit = advanced_choice(adv, "prefit", parse_prefit);
  if (adv.has("--advanced normalize")) o.normalization = advanced_choice(adv, "normalize", parse_normalization_mode);
  if (adv.has("--advanced init")) o.initialization = advanced_choice(adv, "init", parse_initialization_method);
  if (adv.has("--advanced state-posterior")) {
    o.state_posterior = advanced_choice(adv, "state-posterior", parse_state_posterior);
  }
  if (adv.has("--advanced states-from")) o.states_from = advanced_choice(adv, "states-from", parse_state_source);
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
  const Arguments adv = advanced_arguments(a);
  if (adv.has("--advanced restart-criterion")) {
    o.criterion = advanced_choice(adv, "restart-criterion", parse_restart_criterion);
  }
  return o;
}

InferOptions infer_options_from(const Arguments& a) {
  InferOptions o;
  o.seed = static_cast<uint64_t>(a.integer_or("--seed", 0, 0, 1L << 62));
  o.num_threads = static_cast<int>(a.integer_or("--threads", 1, 1, 256));
  const Arguments adv = advanced_arguments(a, {"state-posterior"});
  if (adv.has("--advanced state-posterior")) {
    o.state_posterior = advanced_choice(adv, "state-posterior", parse_state_posterior);
  }
  return o;
}

}  // namespace switchdyn
