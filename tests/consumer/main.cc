// Embeds switchdyn in another program through its installed umbrella header and package config:
// reads a CSV it writes itself, fits, infers, segments, and saves and reloads the model.
// Usage: consumer FOLDER (where the CSV and the model file go).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <switchdyn/switchdyn.h>

namespace {

// Two regimes of a planar oscillation, 120 frames each: slow and wide, then fast and narrow.
bool write_motion_csv(const std::string& path) {
  std::ofstream out(path);
  out << "hand_x,hand_y\n";
  double phase = 0.0;
  for (int t = 0; t < 240; ++t) {
    const bool fast = t >= 120;
    phase += fast ? 0.45 : 0.15;
    const double radius = fast ? 0.5 : 1.0;
    out << radius * std::cos(phase) << "," << radius * std::sin(phase) << "\n";
  }
  return static_cast<bool>(out);
}

int fail(const char* what) {
  std::fprintf(stderr, "consumer: %s\n", what);
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return fail("usage: consumer FOLDER");
  const std::string folder = argv[1];
  switchdyn::retain_freed_memory();  // what it returns depends on the C library
  try {
    if (!write_motion_csv(folder + "/motion.csv")) return fail("cannot write motion.csv in the folder given");
    const switchdyn::Sequence data = switchdyn::load_motion_file(folder + "/motion.csv", switchdyn::LoadOptions());
    if (data.num_frames() != 240 || data.num_channels() != 2) return fail("the CSV did not read back as 240 x 2");

    switchdyn::FitOptions options;
    options.max_rounds = 15;
    const switchdyn::FitResult fit = switchdyn::fit_model({data}, switchdyn::ModelConfig(), options);

    const switchdyn::InferenceRun run = switchdyn::run_inference(
        fit.model, {data}, switchdyn::PredictionProtocol::kSmoothed, switchdyn::InferOptions());
    const double nrmse = run.prediction_error.nrmse_percent();
    if (!std::isfinite(nrmse)) return fail("the one-step prediction error is not finite");

    const int min_duration = 5;  // frames
    const std::vector<int> states =
        switchdyn::segment_states(fit.model, run.sequences[0].posterior, /*viterbi=*/true, min_duration);
    const std::vector<switchdyn::Segment> segments =
        switchdyn::segments_from_states(states, run.sequences[0].posterior.state_prob);
    if (segments.empty() || segments.front().start != 0 || segments.back().end != data.num_frames() - 1) {
      return fail("the segments do not cover the frames");
    }

    // The reloaded model segments the data exactly as the fitted one.
    switchdyn::save_model(fit.model, folder + "/model.txt");
    const switchdyn::Model loaded = switchdyn::load_model(folder + "/model.txt");
    const std::vector<switchdyn::RowMatrix> normalised = switchdyn::normalise_for_model(loaded, {data});
    const switchdyn::VariationalParams posterior =
        switchdyn::infer_posteriors(loaded, normalised, switchdyn::InferOptions()).front();
    if (switchdyn::segment_states(loaded, posterior, /*viterbi=*/true, min_duration) != states) {
      return fail("the reloaded model segments the data differently");
    }

    std::printf("consumer: %s; one-step NRMSE %.3f%%; %zu segments\n", fit.report.BriefReport().c_str(), nrmse,
                segments.size());
  } catch (const switchdyn::InputError& e) {
    return fail(e.what());
  }
  return 0;
}
