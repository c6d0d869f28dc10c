#include "tools/experiment_command.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <sstream>

#include "datasets/csv.h"
#include "datasets/errors.h"
#include "datasets/hide.h"
#include "datasets/motion_file.h"
#include "datasets/pendulum.h"
#include "datasets/switching_linear.h"
#include "datasets/switching_oscillator.h"
#include "solvers/evaluate/baseline_segmenters.h"
#include "datasets/preprocess.h"
#include "solvers/evaluate/fill_combination.h"
#include "solvers/evaluate/gap_filling.h"
#include "solvers/evaluate/marker_fills.h"
#include "solvers/evaluate/metrics.h"
#include "solvers/infer/apply_model.h"
#include "solvers/evaluate/label_scoring.h"
#include "solvers/infer/inference.h"
#include "solvers/infer/segment.h"
#include "tools/arguments.h"
#include "tools/experiment_config.h"
#include "tools/experiment_report.h"
#include "tools/forecast_experiment.h"
#include "tools/progress.h"

namespace switchdyn {
namespace fs = std::filesystem;
namespace {

struct Split {
  std::vector<Sequence> train, test;
  std::vector<std::vector<int>> test_labels;  // empty when unlabelled
};

Split load_split(const DatasetSpec& d) {
  Split split;
  const std::string simulate = d.text("simulate", "");
  if (simulate == "pendulum") {
    PendulumOptions o;
    o.num_frames = static_cast<int>(d.number("frames", 400));
    const Sequence all = simulate_pendulum(o);
    const int half = all.num_frames() / 2;
    split.train = {frames_of(all, 0, half, "_train")};
    split.test = {frames_of(all, half, all.num_frames(), "_test")};
    split.test_labels = {pendulum_swing_direction(split.test[0])};
    return split;
  }
  // A labelled simulation: the draw of one seed trains, the next seed's is the test.
  auto simulated = [&](auto simulate_with, auto options, uint64_t train_seed) {
    options.num_frames = static_cast<int>(d.number("frames", 600));
    options.seed = train_seed;
    const LabelledSequence train = simulate_with(options);
    options.seed = train_seed + 1;
    const LabelledSequence test = simulate_with(options);
    split.train = {train.sequence};
    split.test = {test.sequence};
    split.test_labels = {test.labels};
    return split;
  };
  if (simulate == "oscillator") return simulated(simulate_switching_oscillator, SwitchingOscillatorOptions(), 1);
  if (simulate == "switching_linear") return simulated(simulate_switching_linear, SwitchingLinearOptions(), 0);
  if (!simulate.empty()) {
    throw InputError("[" + d.name + "] simulate: expected pendulum, oscillator or switching_linear, got '" + simulate + "'");
  }
  LoadOptions load;
  load.skeleton = d.text("skeleton", "");
  load.preprocess.fps = d.number("fps", 0.0);
  if (d.has("joints")) {
    std::stringstream list(d.text("joints", ""));
    for (std::string j; std::getline(list, j, ',');) load.preprocess.keep.push_back(j);
  }
  load.preprocess.root_relative = d.text("root_relative", "no") == "yes";
  if (!d.has("train")) throw InputError("[" + d.name + "] needs train paths or simulate");
  for (const std::string& p : expand_motion_paths(d.fields.at("train"))) split.train.push_back(load_motion_file(p, load));
  if (d.has("test")) {
    for (const std::string& p : expand_motion_paths(d.fields.at("test"))) split.test.push_back(load_motion_file(p, load));
  } else {
    // No test files: the last `holdout` fraction of each sequence is the test data.
    const double holdout = d.number("holdout", 0.3);
    std::vector<Sequence> whole = split.train;
    split.train.clear();
    for (const Sequence& s : whole) {
      const int test_frames = std::max(3, static_cast<int>(s.num_frames() * holdout));
      split.train.push_back(frames_of(s, 0, s.num_frames() - test_frames, ""));
      split.test.push_back(frames_of(s, s.num_frames() - test_frames, s.num_frames(), ""));
    }
  }
  if (d.text("labels", "") == "pendulum") {
    for (const Sequence& s : split.test) split.test_labels.push_back(pendulum_swing_direction(s));
  }
  return split;
}

// The classical segmenters switchdyn's states are measured against (solvers/evaluate/baseline_segmenters.h).
const struct {
  const char* name;
  StatePaths (*segment)(const std::vector<const RowMatrix*>&, const BaselineOptions&);
} kBaselineSegmenters[] = {{"k-means on frames", kmeans_frames},
                           {"Gaussian HMM on 5 principal components", gaussian_hmm},
                           {"sticky AR-HMM on 5 principal components", sticky_ar_hmm}};

struct Variant {
  std::string name;
  ModelConfig config;
  StateSource states_from = FitOptions().states_from;
  double initial_state_confidence = FitOptions().initial_state_confidence;
  int state_warmup_rounds = FitOptions().state_warmup_rounds;
  Prefit prefit = FitOptions().prefit;
  StopRule stop = FitOptions().stop;
};

std::vector<Variant> variants_for(const DatasetSpec& d) {
  ModelConfig full;
  full.num_states = static_cast<int>(d.number("states", 2));
  full.latent_dim = static_cast<int>(d.number("latent", 2));
  full.lags = parse_lags(d.text("lags", "1,2"));
  std::vector<Variant> out = {{"full model (gated, recurrent)", full}};
  // The paper's model: q(s) from the deep prior's transition densities (fit --states-from dynamics).
  Variant paper_states{"full model, the paper's states (--states-from dynamics)", full};
  paper_states.states_from = StateSource::kDynamics;
  out.push_back(paper_states);
  // A segmentation-first setting: no pre-fit, the initial states held at 0.999 for 40 rounds.
  Variant confident{"full model, confident initial states held 40 rounds", full};
  confident.initial_state_confidence = 0.999;
  confident.state_warmup_rounds = 40;
  confident.prefit = Prefit::kNone;  // its own initial assignment, held, not a pre-fit's start
  out.push_back(confident);
  // The other segmentation-first setting: fit --prefit linear.
  Variant linear_prefit{"full model, linear pre-fit", full};
  linear_prefit.prefit = Prefit::kLinear;
  out.push_back(linear_prefit);
  Variant mlp{"Table 1 network (mlp)", full};
  mlp.config.transition = TransitionType::kMlp;
  out.push_back(mlp);
  Variant no_switch{"w/o switching (S=1)", full};
  no_switch.config.num_states = 1;
  out.push_back(no_switch);
  Variant first_order{"lags {1}", full};
  first_order.config.lags = {1};
  out.push_back(first_order);
  Variant rslds{"linear, recurrent (rSLDS-like)", full};
  rslds.config.transition = TransitionType::kLinear;
  out.push_back(rslds);
  Variant slds{"linear, non-recurrent (SLDS-like)", rslds.config};
  slds.name = "linear, non-recurrent (SLDS-like)";
  slds.config.switching = SwitchType::kNonRecurrent;
  out.push_back(slds);
  // No switching and linear dynamics: the plain linear dynamical system (Kalman-filter-like).
  Variant lds{"linear, one state (LDS-like)", rslds.config};
  lds.config.num_states = 1;
  out.push_back(lds);
  // The full model, S = 1 and the LDS with the rounds chosen on held-out ends (fit --stop validation).
  for (Variant v : {out.front(), no_switch, lds}) {
    v.name += ", --stop validation";
    v.stop = StopRule::kValidation;
    out.push_back(v);
  }
  return out;
}

struct Scores {
  std::vector<double> nrmse, combined_nrmse, adaptive_nrmse, carry_nrmse, latent_nrmse, fit_seconds, accuracy, nmi;
};


// The baseline segmenters on the test sequences themselves (they have no model to carry over):
// rows with their state accuracy and NMI, no prediction.
std::string baseline_segmenter_rows(const Split& split, int states, const std::vector<uint64_t>& seeds) {
  std::vector<const RowMatrix*> values;
  std::vector<int> truth;
  for (size_t n = 0; n < split.test.size(); ++n) {
    values.push_back(&split.test[n].values);
    truth.insert(truth.end(), split.test_labels[n].begin(), split.test_labels[n].end());
  }
  const int labels = *std::max_element(truth.begin(), truth.end()) + 1;
  std::ostringstream out;
  for (const auto& b : kBaselineSegmenters) {
    Scores scores;
    for (uint64_t seed : seeds) {
      BaselineOptions o;
      o.num_states = states;
      o.seed = seed;
      std::vector<int> path;
      for (const std::vector<int>& p : b.segment(values, o)) path.insert(path.end(), p.begin(), p.end());
      scores.accuracy.push_back(matched_accuracy(path, truth, states, labels));
      scores.nmi.push_back(normalized_mutual_information(path, truth));
    }
    out << "| " << b.name << " (on the test sequences) | – | – | – | – | – | – | " << median_range(scores.accuracy, "%.3f") << " | "
        << median_range(scores.nmi, "%.3f") << " |\n";
  }
  return out.str();
}

std::string run_dataset(const DatasetSpec& d, const std::vector<uint64_t>& seeds, StatePosterior family, bool quiet) {
  const Split split = load_split(d);
  std::ostringstream out;
  long train_frames = 0, test_frames = 0;
  for (const auto& s : split.train) train_frames += s.num_frames();
  for (const auto& s : split.test) test_frames += s.num_frames();
  out << "### " << d.name << "\n\n" << split.train.size() << " training sequences (" << train_frames << " frames), "
      << split.test.size() << " test sequences (" << test_frames << " frames), D = " << split.train.front().num_channels()
      << "; seeds " << seeds.size() << ". Test one-step NRMSE % (smoothed protocol): median (range).\n\n";
  const bool labelled = !split.test_labels.empty();
  out << "| model | NRMSE (corrected) | NRMSE (combined, default) | NRMSE (adaptive) | NRMSE (residual-carry) | NRMSE (paper's W z^ + b) | fit s |"
      << (labelled ? " state accuracy | NMI |" : "") << "\n|---|---|---|---|---|---|---|" << (labelled ? "---|---|" : "") << "\n";
  ErrorSums persistence, velocity;
  for (const Variant& v : variants_for(d)) {
    Scores scores;
    for (uint64_t seed : seeds) {
      FitOptions options;
      options.seed = seed;
      options.initial_state_confidence = v.initial_state_confidence;
      options.state_warmup_rounds = v.state_warmup_rounds;
      options.state_posterior = family;
      options.prefit = v.prefit;
      options.stop = v.stop;
      options.states_from = v.states_from;
      options.on_round = make_fit_progress(options.max_rounds, quiet, d.name + ": " + v.name + " seed " + std::to_string(seed));
      const auto start = std::chrono::steady_clock::now();
      const FitResult fit = fit_model(split.train, v.config, options);
      options.on_round = nullptr;
      scores.fit_seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      InferOptions infer;
      infer.seed = seed;
      infer.state_posterior = family;
      const InferenceRun run = run_inference(fit.model, split.test, PredictionProtocol::kSmoothed, infer);
      scores.nrmse.push_back(run.corrected_prediction_error.nrmse_percent());
      scores.combined_nrmse.push_back(run.combined_prediction_error.nrmse_percent());
      scores.adaptive_nrmse.push_back(run.adaptive_prediction_error.nrmse_percent());
      scores.carry_nrmse.push_back(run.carry_prediction_error.nrmse_percent());
      scores.latent_nrmse.push_back(run.latent_prediction_error.nrmse_percent());
      persistence = run.persistence_error;
      velocity = run.velocity_error;
      if (labelled) {
        std::vector<int> states, truth;
        for (size_t n = 0; n < run.sequences.size(); ++n) {
          const std::vector<int> s = most_likely_states(run.sequences[n].posterior.state_prob);
          states.insert(states.end(), s.begin(), s.end());
          truth.insert(truth.end(), split.test_labels[n].begin(), split.test_labels[n].end());
        }
        const int labels = *std::max_element(truth.begin(), truth.end()) + 1;
        scores.accuracy.push_back(matched_accuracy(states, truth, v.config.num_states, labels));
        scores.nmi.push_back(normalized_mutual_information(states, truth));
      }
      if (!quiet) {
        std::fprintf(stderr, "[%s] %s seed %llu: NRMSE %.3f (latent %.3f), fit %.2f s\n", d.name.c_str(), v.name.c_str(),
                     static_cast<unsigned long long>(seed), scores.nrmse.back(), scores.latent_nrmse.back(),
                     scores.fit_seconds.back());
      }
    }
    out << "| " << v.name << " (S=" << v.config.num_states << ", K=" << v.config.latent_dim << ", lags {"
        << format_lags(v.config.lags) << "}) | " << median_range(scores.nrmse, "%.2f") << " | "
        << median_range(scores.combined_nrmse, "%.2f") << " | " << median_range(scores.adaptive_nrmse, "%.2f") << " | "
        << median_range(scores.carry_nrmse, "%.2f") << " | " << median_range(scores.latent_nrmse, "%.2f") << " | " << median_range(scores.fit_seconds, "%.2f") << " |";
    if (labelled) out << " " << median_range(scores.accuracy, "%.3f") << " | " << median_range(scores.nmi, "%.3f") << " |";
    out << "\n";
  }
  // A baseline predicts the same whatever the predictor column, and has no fit or states.
  auto baseline_row = [&](const char* name, const ErrorSums& error) {
    char line[256];
    std::snprintf(line, sizeof line, "| %s | %.2f | %.2f | %.2f | %.2f | %.2f | – |%s\n", name, error.nrmse_percent(),
                  error.nrmse_percent(), error.nrmse_percent(), error.nrmse_percent(), error.nrmse_percent(),
                  labelled ? " – | – |" : "");
    out << line;
  };
  baseline_row("persistence x^_t = x_{t-1}", persistence);
  baseline_row("constant velocity x^_t = 2 x_{t-1} - x_{t-2}", velocity);
  if (labelled) out << baseline_segmenter_rows(split, static_cast<int>(d.number("states", 2)), seeds);
  out << "\n";
  return out.str();
}

// The sequences of a segmentation block: each `sequence` line's trials one after another, each
// frame labelled with its trial's label.
struct LabelledData {
  std::vector<Sequence> sequences;
  std::vector<std::vector<int>> labels;
  std::vector<std::string> label_names;
};

LabelledData load_labelled_sequences(const DatasetSpec& d) {
  LoadOptions load;
  load.preprocess.fps = d.number("fps", 0.0);
  load.preprocess.root_relative = d.text("root_relative", "no") == "yes";
  load.preprocess.first_frame = static_cast<int>(d.number("first_frame", 0));
  LabelledData out;
  std::vector<Sequence> parts;
  std::vector<int> labels;
  const std::vector<std::string>& words = d.fields.at("sequence");
  for (size_t i = 0; i < words.size();) {
    if (words[i].empty()) {
      out.sequences.push_back(concatenated(parts, "sequence" + std::to_string(out.sequences.size() + 1)));
      out.labels.push_back(labels);
      parts.clear();
      labels.clear();
      ++i;
      continue;
    }
    const auto known = std::find(out.label_names.begin(), out.label_names.end(), words[i]);
    const int label = static_cast<int>(known - out.label_names.begin());
    if (known == out.label_names.end()) out.label_names.push_back(words[i]);
    parts.push_back(load_motion_file(words[i + 1], load));
    labels.insert(labels.end(), parts.back().num_frames(), label);
    i += 2;
  }
  return out;
}

// States against labels: scores of one seed's segmentation.
struct SegmentationScores {
  std::vector<double> accuracy, nmi, boundary_f1, seconds;
  void add(const std::vector<std::vector<int>>& states, const LabelledData& data, int num_states, int tolerance, double s) {
    const LabelScores score = score_against_labels(states, data.labels, num_states, static_cast<int>(data.label_names.size()), tolerance);
    accuracy.push_back(score.matched_accuracy);
    nmi.push_back(score.nmi);
    boundary_f1.push_back(score.boundaries.f1);
    seconds.push_back(s);
  }
  std::string row(const std::string& name) const {
    return "| " + name + " | " + median_range(accuracy, "%.3f") + " | " + median_range(nmi, "%.3f") + " | " +
           median_range(boundary_f1, "%.3f") + " | " + median_range(seconds, "%.2f") + " |\n";
  }
};

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// A labelled segmentation benchmark: switchdyn's states (fit, then inference on the same
// sequences, most likely state per frame) and the baseline segmenters', against the labels.
std::string run_segmentation(const DatasetSpec& d, const std::vector<uint64_t>& seeds, StatePosterior family, bool quiet) {
  const LabelledData data = load_labelled_sequences(d);
  const int states = static_cast<int>(d.number("states", static_cast<double>(data.label_names.size())));
  const double rate = data.sequences.front().frame_rate;
  const int tolerance = rate > 0 ? static_cast<int>(std::lround(0.5 * rate)) : 5;
  long frames = 0;
  for (const Sequence& s : data.sequences) frames += s.num_frames();
  std::ostringstream out;
  out << "### " << d.name << " (segmentation)\n\n" << data.sequences.size() << " sequences (" << frames << " frames, D = "
      << data.sequences.front().num_channels() << "), labels:";
  for (const std::string& l : data.label_names) out << " " << l;
  out << "; S = " << states << ", seeds " << seeds.size() << ". Each method segments the sequences it is fitted to; "
      << "matched accuracy (Hungarian), NMI, boundary F1 within " << tolerance << " frames: median (range).\n\n"
      << "| method | matched accuracy | NMI | boundary F1 | s |\n|---|---|---|---|---|\n";
  ModelConfig config;
  config.num_states = states;
  config.latent_dim = static_cast<int>(d.number("latent", 5));
  config.lags = parse_lags(d.text("lags", "1,2"));
  std::vector<Variant> variants = {{"switchdyn, full model", config}};
  Variant paper_states{"switchdyn, the paper's states (--states-from dynamics)", config};
  paper_states.states_from = StateSource::kDynamics;
  variants.push_back(paper_states);
  for (const Variant& v : variants) {
    SegmentationScores scores;
    for (uint64_t seed : seeds) {
      FitOptions options;
      options.seed = seed;
      options.state_posterior = family;
      options.states_from = v.states_from;
      options.on_round = make_fit_progress(options.max_rounds, quiet, d.name + ": " + v.name + " seed " + std::to_string(seed));
      const auto start = std::chrono::steady_clock::now();
      const FitResult fit = fit_model(data.sequences, v.config, options);
      InferOptions infer;
      infer.seed = seed;
      infer.state_posterior = family;
      const InferenceRun run = run_inference(fit.model, data.sequences, PredictionProtocol::kSmoothed, infer);
      std::vector<std::vector<int>> paths;
      for (const SequenceInference& s : run.sequences) paths.push_back(most_likely_states(s.posterior.state_prob));
      scores.add(paths, data, states, tolerance, seconds_since(start));
    }
    out << scores.row(v.name + " (S=" + std::to_string(states) + ", K=" + std::to_string(config.latent_dim) + ", lags {" +
                      format_lags(config.lags) + "})");
  }
  std::vector<const RowMatrix*> values;
  for (const Sequence& s : data.sequences) values.push_back(&s.values);
  for (const auto& b : kBaselineSegmenters) {
    SegmentationScores scores;
    for (uint64_t seed : seeds) {
      BaselineOptions o;
      o.num_states = states;
      o.seed = seed;
      const auto start = std::chrono::steady_clock::now();
      scores.add(b.segment(values, o), data, states, tolerance, seconds_since(start));
    }
    out << scores.row(b.name);
  }
  out << "\n";
  return out.str();
}

std::string run_imputation(const DatasetSpec& d, const std::vector<uint64_t>& seeds, StatePosterior family, bool quiet) {
  LoadOptions load;
  load.preprocess.fps = d.number("fps", 0.0);
  std::vector<Sequence> data;
  for (const std::string& p : expand_motion_paths(d.fields.at("train"))) data.push_back(load_motion_file(p, load));
  std::vector<double> gap;
  if (d.has("hide_gap")) {
    for (const std::string& v : d.fields.at("hide_gap")) gap.push_back(std::stod(v));
  }
  if (gap.size() != 2) gap = {0.1, 1.0};
  std::ostringstream out;
  out << "### " << d.name << " (imputation)\n\nThe recording with its real gaps (" << 100 * missing_fraction(data.front())
      << "% missing, " << data.front().frame_rate << " fps), a further " << 100 * d.number("hide", 0.1)
      << "% of the observed entries hidden in whole-marker gaps of " << gap[0] << "–" << gap[1]
      << " s; the model is fitted to the gappy data and fills the hidden entries. RMSE on the hidden entries, in the "
      << "data's units, median (range) over the seeds; by gap length: the run of missing frames that holds each hidden "
      << "entry (a hidden gap that meets a real one is longer), medians; wins: seeds on which the row beats every "
      << "baseline (the last four rows); the fills from other markers fall back to the cubic spline where they have nothing "
      << "to go on:\n\n| method | RMSE | ";
  for (const GapLengthBin& bin : kGapLengthBins) out << bin.label() << " | ";
  out << "wins | fit s |\n|---|---|---|---|---|---|---|\n";
  ModelConfig config;
  config.num_states = static_cast<int>(d.number("states", 2));
  config.latent_dim = static_cast<int>(d.number("latent", 8));
  config.lags = parse_lags(d.text("lags", "1,2"));
  constexpr size_t kBins = std::size(kGapLengthBins);
  // The model's rows, then the rigid-body fill over every marker weighted by rigidity (one of the
  // combined imputer's candidates, no model), then the baselines.
  const std::vector<std::string> names = {"combined (impute's default)", "residual spline", "residual interpolation",
                                          "posterior mean", "rigid body, every marker weighted by rigidity (combined's candidate)",
                                          "linear interpolation", "cubic spline", "PCA regression (Gløersen & Federolf)",
                                          "rigid body (3 donors, the labs' fill)"};
  constexpr size_t kFirstModelFree = 4, kFirstBaseline = 5;
  std::vector<std::vector<double>> overall(names.size()), by_bin(names.size() * kBins);
  std::vector<double> fit_seconds, coverage;
  std::vector<int> wins(names.size(), 0);
  for (uint64_t seed : seeds) {
    std::vector<Sequence> hidden_data;
    std::vector<HiddenMask> masks;
    for (const Sequence& s : data) {
      HideOptions h;
      h.fraction = d.number("hide", 0.1);
      h.seed = seed;
      h.min_length = std::max(1, static_cast<int>(gap[0] * s.frame_rate));
      h.max_length = std::max(h.min_length, static_cast<int>(gap[1] * s.frame_rate));
      HiddenSequence hidden = hide_entries(s, h);
      hidden_data.push_back(hidden.sequence);
      masks.push_back(hidden.mask);
    }
    FitOptions options;
    options.seed = seed;
    options.state_posterior = family;
    options.on_round = make_fit_progress(options.max_rounds, quiet, d.name + " seed " + std::to_string(seed));
    const auto start = std::chrono::steady_clock::now();
    const FitResult fit = fit_model(hidden_data, config, options);
    options.on_round = nullptr;
    fit_seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    InferOptions infer;
    infer.seed = seed;
    infer.state_posterior = family;
    std::vector<ErrorSums> sums(names.size() * (kBins + 1));
    CalibrationSums calibration;
    for (size_t n = 0; n < data.size(); ++n) {
      const RowMatrix truth = masks[n].select(data[n].values, RowMatrix::Constant(masks[n].rows(), masks[n].cols(), std::nan("")));
      const RowMatrix& gappy = hidden_data[n].values;
      const int width = has_xyz_triplets(data[n].columns) ? 3 : 1;
      const Imputation combined = impute_combined(fit.model, hidden_data[n], fit.posteriors[n], infer);
      const RowMatrix& recon = combined.recon_mean;
      const std::vector<RowMatrix> fills = {combined.mean,
                                            fill_with_residual_spline(gappy, recon),
                                            fill_with_residual_interpolation(gappy, recon),
                                            gappy.array().isNaN().select(recon, gappy),
                                            width == 3 ? fill_cubic_spline(fill_rigid_body(gappy, rigidity_weighted_donors()))
                                                       : fill_cubic_spline(gappy),
                                            fill_linear(gappy),
                                            fill_cubic_spline(gappy),
                                            fill_cubic_spline(fill_pca_regression(gappy, width)),
                                            width == 3 ? fill_cubic_spline(fill_rigid_body(gappy)) : fill_cubic_spline(gappy)};
      calibration += calibration_sums(truth, combined.mean, combined.sd, 0);
      for (size_t m = 0; m < fills.size(); ++m) {
        sums[m * (kBins + 1)] += error_sums(truth, fills[m]);
        for (size_t b = 0; b < kBins; ++b) {
          sums[m * (kBins + 1) + b + 1] += error_sums(truth_in_gap_bin(truth, gappy, data[n].frame_rate, kGapLengthBins[b]), fills[m]);
        }
      }
    }
    double best_baseline = std::numeric_limits<double>::infinity();
    for (size_t m = kFirstBaseline; m < names.size(); ++m) best_baseline = std::min(best_baseline, sums[m * (kBins + 1)].rmse());
    for (size_t m = 0; m < names.size(); ++m) {
      overall[m].push_back(sums[m * (kBins + 1)].rmse());
      if (overall[m].back() < best_baseline) ++wins[m];
      for (size_t b = 0; b < kBins; ++b) {
        const ErrorSums& e = sums[m * (kBins + 1) + b + 1];
        if (e.count) by_bin[m * kBins + b].push_back(e.rmse());
      }
    }
    coverage.push_back(calibration.coverage_95());
    if (!quiet) {
      std::fprintf(stderr, "[%s] seed %llu:", d.name.c_str(), static_cast<unsigned long long>(seed));
      for (size_t m = 0; m < names.size(); ++m) std::fprintf(stderr, " %s %.4g%s", names[m].c_str(), overall[m].back(), m + 1 < names.size() ? "," : "");
      std::fprintf(stderr, " (fit %.1f s)\n", fit_seconds.back());
    }
  }
  const std::string shape = "S=" + std::to_string(config.num_states) + ", K=" + std::to_string(config.latent_dim) +
                            ", lags {" + format_lags(config.lags) + "}";
  for (size_t m = 0; m < names.size(); ++m) {
    out << "| " << names[m] << (m < kFirstModelFree ? " (" + shape + ")" : std::string()) << " | " << median_range(overall[m], "%.4g");
    for (size_t b = 0; b < kBins; ++b) out << " | " << median_range(by_bin[m * kBins + b], "%.4g").substr(0, median_range(by_bin[m * kBins + b], "%.4g").find(' '));
    out << " | " << (m < kFirstBaseline ? std::to_string(wins[m]) + " of " + std::to_string(seeds.size()) : std::string("–")) << " | "
        << (m == 0 ? median_range(fit_seconds, "%.1f") : m < kFirstModelFree ? std::string("(same fit)") : std::string("–")) << " |\n";
  }
  out << "\nThe combined imputer's sd: " << median_range(coverage, "%.3f") << " of the hidden entries within ±1.96 sd.\n\n";
  return out.str();
}

// The file's text, or "" when there is none yet.
std::string read_text_if_exists(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return in ? std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()) : std::string();
}

}  // namespace

int run_experiment(const std::vector<std::string>& args) {
  const Arguments a(args, {"--config", "--out", "--seeds", "--only", "--state-posterior"}, {"--quiet"});
  const bool quiet = a.has("--quiet");
  const std::string config_path = a.text("--config");
  const std::string out = a.text_or("--out", "experiment.md");
  ExperimentConfig config = read_config(config_path);
  if (a.has("--seeds")) {
    config.seeds.clear();
    for (long s = 0; s < a.integer_or("--seeds", 3, 1, 1000); ++s) config.seeds.push_back(static_cast<uint64_t>(s));
  }
  const StatePosterior family =
      a.has("--state-posterior") ? parse_state_posterior(a.text("--state-posterior")) : kDefaultStatePosterior;
  std::ostringstream report;
  report << "## switchdyn experiment\n\nMade by `switchdyn experiment --config " << config_path;
  if (a.has("--seeds")) report << " --seeds " << config.seeds.size();
  if (a.has("--state-posterior")) report << " --state-posterior " << to_string(family);
  report << "` (switchdyn " << library_version() << "; q(s): " << to_string(family) << ").\n\n";
  for (const DatasetSpec& d : config.datasets) {
    if (a.has("--only") && d.name != a.text("--only")) continue;
    const std::vector<uint64_t> seeds = a.has("--seeds") ? config.seeds : d.seeds_or(config.seeds);
    report << (d.has("hide")        ? run_imputation(d, seeds, family, quiet)
               : d.has("sequence")  ? run_segmentation(d, seeds, family, quiet)
               : d.has("recording") ? run_forecast_block(d, seeds, family, quiet)
                                    : run_dataset(d, seeds, family, quiet));
  }
  write_file_atomically(out, merge_generated_sections(read_text_if_exists(out), report.str()));
  std::fputs(report.str().c_str(), stdout);
  return 0;
}

}  // namespace switchdyn
