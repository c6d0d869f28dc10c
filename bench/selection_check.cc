// Model-selection check on data with a known number of states (docs/model_selection.md): per
// seed, simulates data with 3 regimes, writes it as CSV (so that the `switchdyn select` runs in
// the docs can read it), runs the selection over S = 1..5 (K = 2, lags {1,2}, 5 blocked folds)
// and prints which S each criterion recommends.
//  - linear: the switching linear model class (datasets/switching_linear.h, its defaults);
//  - oscillator: the switching oscillator with three speeds and radii (radius eases between
//    regimes, so transitions are nonlinear transients of their own).
// The fitted models' transition is the last argument (default gated, the CLI's default).
// RESTARTS 0 only writes the data (DIR/KIND3_seedN.csv) and its regimes (..._labels.csv); for
// linear data the generating model's held-out scores go to stderr (RESTARTS -1: and no selection).
// usage: switchdyn_selection_check OUT_DIR [SEEDS] [JOBS] [linear|oscillator] [RESTARTS] [gated|linear|mlp] [FRAMES] [FITS] [PREFIT]

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "ceres_model/transition.h"
#include "datasets/csv.h"
#include "datasets/switching_linear.h"
#include "datasets/switching_oscillator.h"
#include "solvers/runtime/allocator.h"
#include "solvers/train/model_selection.h"
#include "solvers/model/normalization.h"

using namespace switchdyn;

SwitchingOscillatorOptions three_regimes(uint64_t seed) {
  SwitchingOscillatorOptions o;
  o.num_frames = 600;
  o.num_channels = 6;
  o.angular_speeds = {0.08, 0.3, 0.6};
  o.radii = {1.0, 0.5, 1.4};
  o.noise_sd = 0.02;
  o.seed = seed;
  o.map_seed = 7;
  return o;
}

// The generating model of simulate_switching_linear as a switchdyn Model (linear transitions,
// plain Markov switching, the true map), in the normalisation a fit on `data` would use: its
// held-out scores are what a fit that recovered the truth would get (the oracle).
Model true_linear_model(const SwitchingLinearOptions& o, const Sequence& data) {
  ModelConfig c;
  c.num_states = static_cast<int>(o.angular_speeds.size());
  c.latent_dim = 2;
  c.lags = {1, 2};
  c.transition = TransitionType::kLinear;
  c.switching = SwitchType::kNonRecurrent;
  Model m;
  m.columns = data.columns;
  m.normalization = Normalization::compute({&data.values}, NormalizationMode::kChannelMeanGlobalScale);
  m.params = GenerativeParams::zeros(c, data.num_channels());
  const Eigen::VectorXd inv_scale = m.normalization.scale.cwiseInverse();
  m.params.set_emission(inv_scale.asDiagonal() * switching_linear_map(o), -m.normalization.offset.cwiseProduct(inv_scale));
  m.params.obs_sd = o.noise_sd * inv_scale(0);
  const TransitionLayout layout = m.params.layout();
  for (int s = 0; s < c.num_states; ++s) {
    std::vector<double>& w = m.params.transition[s];
    const double r = o.decays[s], a = o.angular_speeds[s];
    const double lag1[4] = {r * std::cos(a), -r * std::sin(a), r * std::sin(a), r * std::cos(a)};
    for (int i = 0; i < 4; ++i) w[layout.linear(0) + i] = lag1[i];
    // log sd passes through kLogSdLimit * tanh(x / kLogSdLimit).
    for (int i = 0; i < 2; ++i) w[layout.log_sd_head() + i] = kLogSdLimit * std::atanh(std::log(o.process_sd) / kLogSdLimit);
    for (int to = 0; to < c.num_states; ++to) {
      m.params.switch_bias[s][to] = std::log(to == s ? o.stay_probability : (1.0 - o.stay_probability) / (c.num_states - 1));
    }
    m.params.initial_state_logits[s] = s == 0 ? 0.0 : -5.0;
  }
  for (std::vector<double>& prior : m.params.initial_latent) {
    prior = {0.0, 0.0, std::log(0.5), std::log(0.5)};
  }
  return m;
}

int main(int argc, char** argv) {
  switchdyn::retain_freed_memory();  // solvers/runtime/allocator.h: every solve reallocates
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR [SEEDS] [JOBS] [linear|oscillator] [RESTARTS] [gated|linear|mlp] [FRAMES] [FITS] [one-state|linear|none]\n", argv[0]);
    return 2;
  }
  const std::string out = argv[1];
  const int seeds = argc > 2 ? std::atoi(argv[2]) : 5;
  const int jobs = argc > 3 ? std::atoi(argv[3]) : 2;
  const std::string kind = argc > 4 ? argv[4] : "linear";
  const int restarts = argc > 5 ? std::atoi(argv[5]) : 1;
  ModelConfig base;
  if (argc > 6) base.transition = parse_transition_type(argv[6]);
  const int frames = argc > 7 ? std::atoi(argv[7]) : 600;
  const int fits = argc > 8 ? std::atoi(argv[8]) : 1;  // per fold and setting: 1, as the docs' tables were made
  const Prefit prefit = argc > 9 ? parse_prefit(argv[9]) : FitOptions().prefit;
  if (kind != "linear" && kind != "oscillator") {
    std::fprintf(stderr, "data: expected linear or oscillator, got '%s'\n", kind.c_str());
    return 2;
  }
  std::filesystem::create_directories(out);
  const std::vector<ModelConfig> grid = selection_grid(base, {1, 2, 3, 4, 5}, {2}, {{1, 2}});
  std::printf("| seed |");
  for (int i = 0; i < kNumCriteria; ++i) std::printf(" %s |", to_string(static_cast<Criterion>(i)).c_str());
  std::printf("\n|---|---|---|---|---|\n");
  for (int seed = 0; seed < seeds; ++seed) {
    LabelledSequence data;
    if (kind == "linear") {
      SwitchingLinearOptions o;
      o.seed = static_cast<uint64_t>(seed);
      o.map_seed = 7;
      o.num_frames = frames;
      data = simulate_switching_linear(o);
    } else {
      SwitchingOscillatorOptions o = three_regimes(static_cast<uint64_t>(seed));
      o.num_frames = frames;
      data = simulate_switching_oscillator(o);
    }
    const std::string stem = out + "/" + kind + "3_seed" + std::to_string(seed);
    write_csv(stem + ".csv", data.sequence.columns, data.sequence.values);
    RowMatrix labels(static_cast<long>(data.labels.size()), 1);
    for (size_t t = 0; t < data.labels.size(); ++t) labels(static_cast<long>(t), 0) = data.labels[t];
    write_csv(stem + "_labels.csv", {"regime"}, labels);
    if (restarts == 0) continue;  // only the data
    if (kind == "linear") {
      // The oracle's held-out scores on the same blocks (mean over folds).
      SwitchingLinearOptions o;
      o.seed = static_cast<uint64_t>(seed);
      o.map_seed = 7;
      o.num_frames = frames;
      double predictive = 0.0, elbo = 0.0;
      const std::vector<DataSplit> splits = fold_splits({data.sequence}, 5, 6);
      for (const DataSplit& split : splits) {
        const HeldoutScores h = score_heldout(true_linear_model(o, data.sequence), split.test, InferOptions());
        predictive += h.predictive_per_frame / splits.size();
        elbo += h.elbo_per_frame / splits.size();
      }
      std::fprintf(stderr, "seed %d: true model held-out predictive %.4f, ELBO %.4f per frame\n", seed, predictive, elbo);
    }
    if (restarts < 0) continue;  // only the data and the true model's scores
    SelectionOptions options;
    options.fit.seed = static_cast<uint64_t>(seed);
    options.jobs = jobs;
    options.restarts.restarts = restarts;
    options.seeds = fits;
    options.fit.prefit = prefit;
    const SelectionResult r = run_selection(fold_splits({data.sequence}, 5, 6), grid, options);
    // Mean and SE of every score per setting, beside the data.
    if (FILE* f = std::fopen((out + "/" + kind + "3_seed" + std::to_string(seed) + "_scores.csv").c_str(), "w")) {
      std::fprintf(f, "states");
      for (int i = 0; i < kNumCriteria; ++i) {
        const std::string name = to_string(static_cast<Criterion>(i));
        std::fprintf(f, ",%s_mean,%s_se,%s_within", name.c_str(), name.c_str(), name.c_str());
      }
      std::fprintf(f, "\n");
      for (size_t g = 0; g < r.settings.size(); ++g) {
        std::fprintf(f, "%d", r.settings[g].config.num_states);
        for (int i = 0; i < kNumCriteria; ++i) {
          std::fprintf(f, ",%.4f,%.4f,%d", r.settings[g].mean[i], r.settings[g].se[i], static_cast<int>(r.choice[i].within[g]));
        }
        std::fprintf(f, "\n");
      }
      std::fclose(f);
    }
    std::printf("| %d |", seed);
    for (int i = 0; i < kNumCriteria; ++i) std::printf(" S=%d |", r.settings[r.choice[i].chosen].config.num_states);
    std::printf("\n");
    std::fflush(stdout);
  }
  return 0;
}
