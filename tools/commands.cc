#include "tools/commands.h"

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "datasets/csv.h"
#include "datasets/errors.h"
#include "datasets/output_folder.h"
#include "datasets/pendulum.h"
#include "solvers/train/checkpoint.h"
#include "solvers/runtime/distributed.h"
#include "solvers/train/fit.h"
#include "solvers/infer/inference.h"
#include "solvers/model/model_io.h"
#include "solvers/train/restarts.h"
#include "tools/analysis_options.h"
#include "tools/arguments.h"
#include "tools/data_options.h"
#include "tools/cli.h"
#include "tools/fit_arguments.h"
#include "tools/state_usage.h"
#include "tools/progress.h"

namespace switchdyn {
namespace {

std::set<std::string> fit_command_options() {
  std::set<std::string> options = fit_model_options();
  options.insert(fit_checkpoint_options().begin(), fit_checkpoint_options().end());
  options.insert({"--model", "--history"});
  return options;
}
std::set<std::string> fit_command_flags() {
  std::set<std::string> flags = fit_tuning_flags();
  flags.insert({"--verbose", "--quiet"});
  return flags;
}
std::set<std::string> infer_command_options() {
  std::set<std::string> options = inference_options();
  options.insert({"--model", "--out"});
  return options;
}
const std::set<std::string> kInferFlags = {"--quiet"};


// The signal that asked a fit to stop (SIGINT, SIGTERM); the round loop checks it.
volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void request_stop(int signal) {
  g_stop_signal = signal;
  std::signal(signal, SIG_DFL);  // a second one stops at once
}

void print_inference_summary(const InferenceRun& run) {
  std::printf("%-24s %8s %18s %18s %18s %18s\n", "sequence", "frames", "prediction NRMSE%", "recon NRMSE%",
              "persistence NRMSE%", "velocity NRMSE%");
  for (const auto& s : run.sequences) {
    std::printf("%-24s %8d %18.3f %18.3f %18.3f %18.3f\n", s.name.c_str(), s.posterior.num_frames(),
                s.prediction_error.nrmse_percent(), s.reconstruction_error.nrmse_percent(),
                s.persistence_error.nrmse_percent(), s.velocity_error.nrmse_percent());
  }
  std::printf("%-24s %8s %18.3f %18.3f %18.3f %18.3f   (%s protocol, %s predictor, %.3f s)\n", "overall", "",
              run.prediction_error.nrmse_percent(), run.reconstruction_error.nrmse_percent(),
              run.persistence_error.nrmse_percent(), run.velocity_error.nrmse_percent(), to_string(run.protocol).c_str(),
              to_string(run.predictor).c_str(), run.seconds);
  std::printf("baselines: persistence x^_t = x_{t-1}; velocity x^_t = 2 x_{t-1} - x_{t-2} (constant velocity)\n");
  std::printf("prediction NRMSE%% by predictor: corrected (rho %.2f, from the training fit) %.3f, combined (the "
              "default: corrected, adaptive, persistence and constant velocity, online) %.3f, adaptive (dynamics learnt online) %.3f, residual-carry %.3f, "
              "latent (paper: W z^ + b) %.3f\n",
              run.error_autocorrelation, run.corrected_prediction_error.nrmse_percent(),
              run.combined_prediction_error.nrmse_percent(), run.adaptive_prediction_error.nrmse_percent(),
              run.carry_prediction_error.nrmse_percent(),
              run.latent_prediction_error.nrmse_percent());
  std::printf("prediction sd (%s): %.1f%% of the entries within +-1.96 sd (95%% if calibrated), rms standardised "
              "error %.2f (1)\n",
              to_string(run.predictor).c_str(), 100.0 * run.prediction_calibration.coverage_95(),
              run.prediction_calibration.z_rms());
  std::printf("log likelihood per frame (data units): ELBO %.4g", elbo_per_frame(run));
  if (run.protocol == PredictionProtocol::kFiltered) {
    std::printf(", one-step predictive %.4g (each frame's in NAME/log_density.csv)", predictive_log_density_per_frame(run));
  }
  std::printf("\n");
}

}  // namespace

int run_fit(const std::vector<std::string>& args) {
  const Arguments a(args, with_data_options(fit_command_options()), with_data_flags(fit_command_flags()));
  const std::string model_path = a.text("--model");
  ModelConfig config = model_config_from(a);
  FitOptions options = fit_options_from(a);
  if (a.has("--verbose") && a.has("--quiet")) throw UsageError("--verbose and --quiet cannot be given together");
  // Under mpirun every rank fits; rank 0 alone shows progress and writes files.
  options.processes = process_group();
  const bool writer = !options.processes || options.processes->rank() == 0;
  // Checked before the fit, so that an overnight run cannot end in an unwritable path.
  if (writer) check_output_file(model_path, "--model");
  if (writer && a.has("--history")) check_output_file(a.text("--history"), "--history");
  if (!writer) {
    options.on_round = nullptr;
  } else if (a.has("--verbose")) {
    options.on_round = [](int round, const ElboTerms& terms, double seconds) {
      std::fprintf(stderr, "round %4d  %.3f s  ELBO/entry %.6f  %s\n", round, seconds, terms.elbo_per_entry(), terms.brief().c_str());
    };
  } else {
    options.on_round = make_fit_progress(options.max_rounds, a.has("--quiet"));
  }
  const RestartOptions restarts = restart_options_from(a);
  FitCheckpoint resume;
  checkpoint_options_from(a, restarts, &options, &resume);
  const std::vector<Sequence> sequences = load_data(a).sequences;
  const std::string latent_note = latent_dim_from_data(a, sequences, options, &config);
  if (!latent_note.empty()) std::printf("fit: %s\n", latent_note.c_str());
  // With a checkpoint, SIGINT/SIGTERM end the round in progress, write the checkpoint and exit.
  if (!options.checkpoint_path.empty()) {
    options.interrupt = &g_stop_signal;
    std::signal(SIGINT, request_stop);
    std::signal(SIGTERM, request_stop);
  }
  FitResult result;
  RestartReport restart_report;
  try {
    result = restarts.restarts > 1 ? fit_with_restarts(sequences, config, options, restarts, &restart_report)
                                   : fit_model(sequences, config, options);
  } catch (const FitInterrupted& e) {
    options.on_round = nullptr;
    if (!writer) return 128 + static_cast<int>(g_stop_signal ? g_stop_signal : SIGTERM);
    const char* signal_name = g_stop_signal == SIGINT ? "SIGINT" : "SIGTERM";
    if (e.checkpoint_written()) {
      std::fprintf(stderr, "switchdyn fit: %s by %s; checkpoint written to %s (continue with --resume %s)\n", e.what(),
                   signal_name, options.checkpoint_path.c_str(), options.checkpoint_path.c_str());
    } else {
      std::fprintf(stderr, "switchdyn fit: %s, by %s; no checkpoint written (the checks write none; any earlier %s is as it was)\n", e.what(),
                   signal_name, options.checkpoint_path.c_str());
    }
    return 128 + static_cast<int>(g_stop_signal);
  }
  options.on_round = nullptr;  // ends the progress line before the summary
  if (a.has("--verbose")) {
    // Where the rounds' time went; under MPI each rank's own share (to see the balance).
    const SolverTimes& t = result.report.solver_times;
    const std::string who = options.processes && options.processes->size() > 1
                                ? "rank " + std::to_string(options.processes->rank()) + " of " +
                                      std::to_string(options.processes->size())
                                : "one process";
    std::fprintf(stderr, "%s: %d variational solves %.3f s, %d generative solves %.3f s, rounds %.3f s\n", who.c_str(),
                 t.variational.solves, t.variational.total, t.generative.solves, t.generative.total, result.report.seconds);
  }
  if (!writer) return result.report.numerical_failure ? 1 : 0;
  save_model(result.model, model_path);
  if (result.report.numerical_failure) {
    if (a.has("--history")) write_fit_history(result.report, a.text("--history"));
    std::fprintf(stderr, "switchdyn fit: error: %s; written to %s\n", result.report.stop_reason.c_str(), model_path.c_str());
    return 1;
  }
  if (a.has("--history")) write_fit_history(result.report, a.text("--history"));
  std::printf("fit: %zu sequences, %ld frames, S=%d K=%d lags {%s} %s: %s\n", sequences.size(), result.model.training_frames,
              config.num_states, config.latent_dim, format_lags(config.lags).c_str(), to_string(config.transition).c_str(),
              result.report.BriefReport().c_str());
  if (restarts.restarts > 1) std::printf("restarts: %s\n", restart_report.BriefReport().c_str());
  if (config.num_states > 1) print_state_usage(result.posteriors, config.num_states, result.model.frame_rate);
  std::printf("model written to %s\n", model_path.c_str());
  return 0;
}

int run_infer(const std::vector<std::string>& args) {
  const Arguments a(args, with_data_options(infer_command_options()), with_data_flags(kInferFlags));
  const Model model = load_model(a.text("--model"));
  const std::string out = a.text("--out");
  const PredictionProtocol protocol = protocol_from(a);
  const Predictor predictor = predictor_from(a);
  InferOptions options = infer_options_from(a);
  // Data at the model's frame rate unless --fps says otherwise.
  const LoadedData data = load_data(a, model.frame_rate);
  require_distinct_names(data);
  StagedFolder staged(out, "--out");
  options.on_round = make_fit_progress(options.max_rounds, a.has("--quiet"), "infer");
  InferenceRun run = run_inference(model, data.sequences, protocol, options, predictor);
  options.on_round = nullptr;  // ends the progress line before the summary
  if (!data.hidden.empty()) score_imputation(data.originals, data.hidden, &run);
  write_inference_outputs(run, staged.path());
  for (size_t n = 0; n < data.hidden.size(); ++n) {
    write_hidden_entries(staged.path() + "/" + data.sequences[n].name + "/hidden.csv", data.originals[n], data.hidden[n]);
  }
  staged.commit();
  print_inference_summary(run);
  if (run.scored_imputation) {
    std::printf("imputation of %ld hidden entries: RMSE %.6g (NRMSE %.3f%%)\n", run.imputation_error.count,
                run.imputation_error.rmse(), run.imputation_error.nrmse_percent());
  }
  std::printf("outputs written to %s\n", out.c_str());
  return 0;
}

int run_convert(const std::vector<std::string>& args) {
  const Arguments a(args, with_data_options({"--in", "--out"}), with_data_flags({"--quiet"}));
  const bool quiet = a.has("--quiet");
  if (a.has("--data")) throw UsageError("convert reads one file: use --in FILE, not --data");
  const std::string in = a.text("--in"), out = a.text("--out");
  check_output_file(out, "--out");
  PreprocessReport report;
  Sequence s = load_motion_file(in, load_options_from(a), &report);
  if (!quiet) std::fprintf(stderr, "%s: %s\n", in.c_str(), report.BriefReport().c_str());
  if (a.has("--hide")) {
    // Write the data with the hidden entries missing, and which they were beside it.
    const HiddenSequence hidden = hide_with_options(a, s, 0);
    const std::string hidden_path = out.substr(0, out.rfind('.')) + ".hidden.csv";
    write_hidden_entries(hidden_path, s, hidden.mask);
    if (!quiet) {
      std::fprintf(stderr, "hid %ld of %ld observed entries; their values are in %s\n", hidden.num_hidden,
                   hidden.num_observed, hidden_path.c_str());
    }
    s = hidden.sequence;
  }
  write_csv(out, s.columns, s.values);
  std::printf("wrote %d frames x %d channels to %s\n", s.num_frames(), s.num_channels(), out.c_str());
  return 0;
}

int run_demo(const std::vector<std::string>& args) {
  const Arguments a(args, {"--out", "--frames", "--seed", "--threads", "--noise"}, {"--quiet"});
  const bool quiet = a.has("--quiet");
  const std::string out = a.text_or("--out", "demo_out");
  PendulumOptions pendulum;
  pendulum.num_frames = static_cast<int>(a.integer_or("--frames", 400, 20, 1000000));
  pendulum.noise_sd = a.number_or("--noise", 0.0, 0.0, 10.0);
  const Sequence all = simulate_pendulum(pendulum);
  const int half = all.num_frames() / 2;
  Sequence train = all, test = all;
  train.name = "pendulum_train";
  train.values = all.values.topRows(half);
  test.name = "pendulum_test";
  test.values = all.values.bottomRows(all.num_frames() - half);

  std::filesystem::create_directories(out);
  write_csv(out + "/pendulum_train.csv", all.columns, train.values);
  write_csv(out + "/pendulum_test.csv", all.columns, test.values);
  FitOptions options;
  options.seed = static_cast<uint64_t>(a.integer_or("--seed", 0, 0, 1L << 62));
  options.num_threads = static_cast<int>(a.integer_or("--threads", 1, 1, 256));
  const ModelConfig config;  // S=2, K=2, lags {1,2}: the paper's pendulum settings
  if (!quiet) {
    std::printf("demo: simulated pendulum, %d frames (theta0 = %.2f rad, dt = %.3f s); fit on the first %d, test on the last %d\n",
                all.num_frames(), pendulum.initial_angle, pendulum.time_step, half, all.num_frames() - half);
  }
  const FitResult fit = fit_model({train}, config, options);
  save_model(fit.model, out + "/model.sdm");
  if (!quiet) std::printf("fit: %s\n", fit.report.BriefReport().c_str());
  InferOptions infer;
  infer.seed = options.seed;
  for (PredictionProtocol protocol : {PredictionProtocol::kSmoothed, PredictionProtocol::kFiltered}) {
    const InferenceRun run = run_inference(fit.model, {test}, protocol, infer);
    write_inference_outputs(run, out + "/" + to_string(protocol));
    if (!quiet) print_inference_summary(run);
    if (protocol == PredictionProtocol::kSmoothed && !quiet) {
      // The pendulum's true state is its swing direction: the sign of the angular velocity.
      const std::vector<int> truth = pendulum_swing_direction(test);
      const std::vector<int> states = most_likely_states(run.sequences[0].posterior.state_prob);
      std::printf("segmentation accuracy vs swing direction: %.3f (0.5 is chance)\n",
                  matched_accuracy(states, truth, config.num_states, 2));
    }
  }
  std::printf("outputs written to %s (model.sdm, smoothed/, filtered/)\n", out.c_str());
  return 0;
}

}  // namespace switchdyn
