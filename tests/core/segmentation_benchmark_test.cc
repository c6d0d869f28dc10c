// Regression test on the stitched real benchmark of docs/results.md: CMU walking, running and
// picking up a ball, three trials one after another per sequence, labelled by activity.
#include <gtest/gtest.h>

#include <filesystem>

#include "datasets/motion_file.h"
#include "solvers/evaluate/baseline_segmenters.h"
#include "solvers/infer/inference.h"
#include "solvers/evaluate/label_scoring.h"
#include "solvers/evaluate/metrics.h"

namespace switchdyn {
namespace {

const std::string kCmu = std::string(SWITCHDYN_SHARED_DATASETS) + "/cmu";

struct Stitched {
  std::vector<Sequence> sequences;
  std::vector<std::vector<int>> labels;  // 0 walk, 1 run, 2 pick-up
};

Stitched stitched() {
  LoadOptions load;
  load.preprocess.fps = 30;
  load.preprocess.root_relative = true;
  load.preprocess.first_frame = 1;  // the T-pose
  Stitched out;
  const std::vector<std::vector<std::pair<std::string, int>>> plan = {{{"35_01", 0}, {"35_17", 1}, {"64_29", 2}},
                                                                      {{"35_02", 0}, {"64_29", 2}, {"35_23", 1}}};
  for (const auto& trials : plan) {
    std::vector<Sequence> parts;
    std::vector<int> labels;
    for (const auto& [name, label] : trials) {
      parts.push_back(load_motion_file(kCmu + "/" + name + ".bvh", load));
      labels.insert(labels.end(), parts.back().num_frames(), label);
    }
    out.sequences.push_back(concatenated(parts, "stitched" + std::to_string(out.sequences.size())));
    out.labels.push_back(labels);
  }
  return out;
}

// Measured at seeds 0-2: matched accuracy 0.926, 0.885, 0.890 (NMI 0.79, 0.69, 0.72); the sticky
// AR-HMM baseline 0.63-0.72 (NMI 0.41-0.48), the paper's states 0.48-0.70 (NMI 0.11-0.39).
TEST(SegmentationBenchmark, DefaultStatesFollowTheActivitiesOfStitchedCmuTrials) {
  if (!std::filesystem::exists(kCmu + "/64_29.bvh")) GTEST_SKIP() << "reference data not found at " << kCmu;
  const Stitched data = stitched();
  ModelConfig config;
  config.num_states = 3;
  config.latent_dim = 5;
  std::vector<const RowMatrix*> values;
  for (const Sequence& s : data.sequences) values.push_back(&s.values);
  for (uint64_t seed : {0, 1}) {
    FitOptions options;
    options.seed = seed;
    const FitResult fit = fit_model(data.sequences, config, options);
    InferOptions infer;
    infer.seed = seed;
    const InferenceRun run = run_inference(fit.model, data.sequences, PredictionProtocol::kSmoothed, infer);
    std::vector<std::vector<int>> states;
    for (const SequenceInference& s : run.sequences) states.push_back(most_likely_states(s.posterior.state_prob));
    const LabelScores ours = score_against_labels(states, data.labels, 3, 3, 15);
    BaselineOptions b;
    b.num_states = 3;
    b.seed = seed;
    const LabelScores arhmm = score_against_labels(sticky_ar_hmm(values, b), data.labels, 3, 3, 15);
    EXPECT_GE(ours.matched_accuracy, 0.85) << "seed " << seed;
    EXPECT_GE(ours.nmi, 0.65) << "seed " << seed;
    EXPECT_GT(ours.matched_accuracy, arhmm.matched_accuracy + 0.1) << "seed " << seed;
    EXPECT_GT(ours.nmi, arhmm.nmi + 0.1) << "seed " << seed;
  }
}

}  // namespace
}  // namespace switchdyn
