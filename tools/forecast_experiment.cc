#include "tools/forecast_experiment.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "datasets/errors.h"
#include "datasets/motion_file.h"
#include "solvers/infer/inference.h"
#include "solvers/train/fit.h"
#include "solvers/train/latent_size.h"
#include "tools/progress.h"

namespace switchdyn {
namespace {

struct Recording {
  std::string path, skeleton;
};

std::vector<Recording> recordings_of(const DatasetSpec& d) {
  std::vector<Recording> out;
  const std::vector<std::string>& words = d.fields.at("recording");
  for (size_t i = 0; i < words.size();) {
    Recording r{words[i], ""};
    if (i + 1 < words.size() && !words[i + 1].empty()) r.skeleton = words[++i];
    out.push_back(r);
    i += 2;  // past the path (or skeleton) and the line's empty entry
  }
  return out;
}

std::vector<std::string> coordinates_of(const DatasetSpec& d) {
  const std::vector<std::string> out = d.has("coordinates") ? d.fields.at("coordinates") : std::vector<std::string>{"world"};
  for (const std::string& c : out) {
    if (c != "world" && c != "root-relative") {
      throw InputError("[" + d.name + "] coordinates: expected world or root-relative, got '" + c + "'");
    }
  }
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Test NRMSE % of each predictor over the seeds, and the baselines (the same for every seed).
struct ForecastScores {
  std::vector<double> corrected, adaptive, combined, carry, latent, reconstruction, fit_seconds;
  double persistence = 0.0, velocity = 0.0;
  int latent_dim = 0;
  long train_frames = 0, test_frames = 0;
};

ForecastScores score_recording(const DatasetSpec& d, const Recording& r, bool root_relative,
                               const std::vector<uint64_t>& seeds, StatePosterior family, bool quiet) {
  LoadOptions load;
  load.skeleton = r.skeleton;
  load.preprocess.fps = d.number("fps", 0.0);
  load.preprocess.root_relative = root_relative;
  const Sequence all = load_motion_file(r.path, load);
  const int test_frames = std::max(3, static_cast<int>(all.num_frames() * d.number("holdout", 0.3)));
  const std::vector<Sequence> train = {frames_of(all, 0, all.num_frames() - test_frames, "")};
  const std::vector<Sequence> test = {frames_of(all, all.num_frames() - test_frames, all.num_frames(), "")};
  ForecastScores scores;
  scores.train_frames = train.front().num_frames();
  scores.test_frames = test_frames;
  ModelConfig config;
  config.num_states = static_cast<int>(d.number("states", 2));
  config.lags = parse_lags(d.text("lags", "1,2"));
  config.latent_dim = d.has("latent") ? static_cast<int>(d.number("latent", 2))
                                      : choose_latent_dim(train, FitOptions().normalization).latent_dim;
  scores.latent_dim = config.latent_dim;
  const std::string label = d.name + ": " + std::filesystem::path(r.path).stem().string();
  for (uint64_t seed : seeds) {
    FitOptions options;
    options.seed = seed;
    options.state_posterior = family;
    options.on_round = make_fit_progress(options.max_rounds, quiet, label + " seed " + std::to_string(seed));
    const auto start = std::chrono::steady_clock::now();
    const FitResult fit = fit_model(train, config, options);
    scores.fit_seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    InferOptions infer;
    infer.seed = seed;
    infer.state_posterior = family;
    const InferenceRun run = run_inference(fit.model, test, PredictionProtocol::kFiltered, infer);
    scores.corrected.push_back(run.corrected_prediction_error.nrmse_percent());
    scores.combined.push_back(run.combined_prediction_error.nrmse_percent());
    scores.adaptive.push_back(run.adaptive_prediction_error.nrmse_percent());
    scores.carry.push_back(run.carry_prediction_error.nrmse_percent());
    scores.latent.push_back(run.latent_prediction_error.nrmse_percent());
    scores.reconstruction.push_back(run.reconstruction_error.nrmse_percent());
    scores.persistence = run.persistence_error.nrmse_percent();
    scores.velocity = run.velocity_error.nrmse_percent();
  }
  return scores;
}

}  // namespace

std::string run_forecast_block(const DatasetSpec& d, const std::vector<uint64_t>& seeds, StatePosterior family, bool quiet) {
  std::ostringstream out;
  out << "### " << d.name << " (forecast)\n\n"
      << "Each recording's last " << d.number("holdout", 0.3) * 100 << "% is predicted by a model fitted to the rest, "
      << "under the filtered protocol (frame t from the frames before t only); S = " << d.number("states", 2)
      << ", K " << (d.has("latent") ? "= " + d.text("latent", "") : std::string("from the data")) << ", seeds "
      << seeds.size() << ". Test one-step NRMSE %: median (range). \"corrected\" is the fitted dynamics' forecast, "
      << "\"adaptive\" the dynamics learnt online on the recording in the model's latent coordinates, \"combined\" "
      << "(the default) the two mixed online with persistence and constant velocity; **bold**: the row's best.\n\n"
      << "| recording | coordinates | frames fit / predicted | K | corrected (fitted dynamics) | adaptive | combined "
         "(default) | residual-carry | paper's W z^ + b | persistence | constant velocity | reconstruction | fit s |\n"
      << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  int rows = 0, model_wins = 0, adaptive_wins = 0, combined_wins = 0;
  for (const Recording& r : recordings_of(d)) {
    for (const std::string& coordinates : coordinates_of(d)) {
      const ForecastScores s = score_recording(d, r, coordinates == "root-relative", seeds, family, quiet);
      const double baseline = std::min(s.persistence, s.velocity);
      const double best = std::min({baseline, median(s.corrected), median(s.adaptive), median(s.combined)});
      auto cell = [&](const std::vector<double>& v) {
        const std::string text = median_range(v, "%.3f");
        return median(v) == best ? "**" + text + "**" : text;
      };
      auto baseline_cell = [&](double v) {
        char text[32];
        std::snprintf(text, sizeof text, "%.3f", v);
        return v == best ? "**" + std::string(text) + "**" : std::string(text);
      };
      ++rows;
      model_wins += median(s.corrected) < baseline;
      adaptive_wins += median(s.adaptive) < baseline;
      combined_wins += median(s.combined) < baseline;
      out << "| " << std::filesystem::path(r.path).filename().string() << " | " << coordinates << " | " << s.train_frames
          << " / " << s.test_frames << " | " << s.latent_dim << " | " << cell(s.corrected) << " | " << cell(s.adaptive) << " | " << cell(s.combined)
          << " | " << median_range(s.carry, "%.3f") << " | " << median_range(s.latent, "%.3f") << " | "
          << baseline_cell(s.persistence) << " | " << baseline_cell(s.velocity) << " | "
          << median_range(s.reconstruction, "%.2f") << " | " << median_range(s.fit_seconds, "%.1f") << " |\n";
    }
  }
  out << "\nBoth baselines beaten (medians) on " << rows << " rows: by the fitted dynamics (corrected) on " << model_wins
      << ", by the adaptive forecast on " << adaptive_wins << ", by the combined predictor on " << combined_wins << ".\n\n";
  return out.str();
}

}  // namespace switchdyn
