// switchdyn: the command-line tool. Dispatches to a subcommand and reports errors once:
// exit 2 for bad usage or input, 1 for failures at run time.

#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <utility>
#include <vector>

#include "datasets/keypoints.h"
#include "solvers/runtime/allocator.h"
#include "tools/cli.h"
#include "tools/data_options.h"
#include "tools/viz_commands.h"

namespace {

constexpr const char* kUsage = R"(switchdyn: switching dynamical latent models of 3D skeletal motion

usage:
  switchdyn fit   --data PATH [PATH...] --model OUT [--states S] [--latent K] [--lags 1,2]
                  [--transition mlp|gated|linear] [--switching recurrent|nonrecurrent]
                  [--seed N] [--threads N] [--kl-weight B] [--max-rounds N] [--min-rounds N]
                  [--iterations N] [--window N] [--tolerance T] [--min-obs-sd SD] [--strategy alternating|joint]
                  [--state-warmup N] [--initial-state-confidence P] [--prefit one-state|linear|none]
                  [--prefit-rounds N] [--transition-frames N] [--min-state-weight W] [--state-prior-sd SD]
                  [--state-posterior chain|filtered] [--states-from data|dynamics] [--segment-duration SECONDS]
                  [--normalize channel-mean|global|channel|none] [--sampled-reconstruction]
                  [--learn-initial-priors] [--history FILE.csv] [--verbose | --quiet]
                  [--checkpoint FILE [--checkpoint-every N]] [--resume FILE]
                  [--init pca|random] [--restarts N [--restart-criterion prediction|elbo]]
                  [--stop elbo|validation] [--generative-iterations N]
                  --states-from: the motion states from an AR-HMM on the data's principal
                  coordinates, fitted first (data, default), or the paper's q(s) from the deep
                  prior's transition densities (dynamics)
                  --segment-duration: the expected length of a segment in seconds (a sticky
                  prior on the states' transitions; default: the data decide)
                  --stop: when the fit proper ends: the ELBO's convergence rule (elbo, default),
                  or after the number of rounds (of 5, 10, 20, 40, 80) whose model best predicts
                  the held-out last 15% of each training sequence, refitted on all of it
                  (validation: several times the fit time, measured in docs/results.md;
                  --max-rounds caps the checks)
                  --checkpoint: the full fit state every N rounds (default 10) and on
                  SIGINT/SIGTERM (exit 130/143); --resume continues it to the same model
                  --restarts: N fits from seeds seed + i*1000003, poor ones (by ELBO) stopped at
                  round 20; kept: the lowest one-step NRMSE on the training data
                  (prediction, default), or the best training ELBO; prints their spread and
                  state agreement
                  --iterations: accepted steps per round (2); --transition-frames: frames drawn
                  by q(s) for each state's transition-weight step (512, drawn where the data
                  have more than twice as many; 0 = all)
                  --state-posterior: q(s) as a Markov chain by forward-backward (chain, default)
                  or independent frames by the paper's forward sweep, eq. 7 (filtered)
                  --prefit: the first --prefit-rounds rounds (one-state 15, linear 8) fit a simpler model that the fit
                  starts from: one state, copied into every state (default), or each transition's
                  linear part, planted into the network (states that the linear model finds)
                  --state-prior-sd: after the one-state pre-fit, each state's transition weights
                  get the prior N(shared weights, SD^2) (default 1; 0 = none)
  switchdyn infer --model MODEL --data PATH [PATH...] --out DIR [--protocol smoothed|filtered]
                  [--predictor corrected|combined|residual-carry|latent] [--state-posterior chain|filtered]
                  [--seed N] [--threads N] [--quiet]
                  --protocol filtered also writes each frame's one-step predictive log density
                  (NAME/log_density.csv)
  switchdyn segment  --model M --data PATH... --out DIR [--method marginal|viterbi] [--min-duration N]
                  [--labels FILE|DIR [--boundary-tolerance S | --boundary-tolerance-frames N]]
                  per-frame states, segments table and per-state summaries (share, mean and
                  median segment length)
                  --labels: score the states against per-frame labels, a CSV with a header row
                  and one label (integer or name; empty = unlabelled) per frame of the data as
                  the model sees it (after resampling to its frame rate); FILE for one
                  sequence, DIR/NAME.csv for each sequence NAME; writes label_scores.json
                  (matched accuracy, NMI, boundary precision/recall/F1) and confusion.csv
                  --boundary-tolerance: a state change within S seconds of a label change is
                  a hit (default 0.2)
  switchdyn generate --model M --data SEED --out FILE.csv [--state S] [--steps H] [--samples N]
                  roll the learned dynamics from the first max(lags) frames of SEED
  switchdyn forecast --model M --data PATH... --out DIR [--steps H] [--samples N] [--holdout H]
                  forecasts from the end of each sequence with sd (--holdout: score the last H frames)
  switchdyn impute   --model M --data PATH... --out DIR
                  [--imputer combined|residual-spline|residual-interpolation|posterior-mean] [--hide F ...]
                  fill missing entries (default combined: the posterior mean corrected by the
                  channel's residual splined across the gap, averaged with a cubic spline, PCA
                  regression on the other markers and a rigid-body fill, weighted by gap length
                  on gaps hidden in the data itself; residual-spline, residual-interpolation: that
                  residual correction alone; sd: the validation error spread over each gap, or the
                  posterior's widened by the residual's drift); with --hide, score every imputer
                  and baseline, overall and by gap length (0.1-0.5, 0.5-1, 1-2 s)
  switchdyn select --data PATH... --out DIR [--states 1..8] [--latent 2,5,10] [--lags 1,2 [1 ...]]
                  [--folds N | --holdout F] [--seeds N] [--restarts N] [--restart-criterion C] [--threads N]
                  [--criterion predictive|elbo|nrmse|bic] [--title T] [fit options]
                  fit the grid on each split (N folds, default 5; or the last F held out), score
                  the held-out one-step predictive log-likelihood (default), held-out ELBO/frame,
                  held-out NRMSE and training BIC; recommend the smallest model within 1 SE of
                  the best (docs/model_selection.md); --seeds: fits per setting and split (3)
  switchdyn compare-states --models A.sdm B.sdm --data PATH... | --infer DIR_A DIR_B [--out FILE.csv]
                  match the states of two fits one-to-one (Hungarian, on posterior overlap)
  switchdyn experiment --config FILE [--out FILE.md] [--seeds N] [--only NAME]
                  [--state-posterior chain|filtered] [--quiet]
                  the paper's tables: full model, ablations and baselines over seeds
  switchdyn convert --in FILE [--skeleton ASF] --out FILE.csv [data options]
                  write a motion file's joint/marker coordinates as CSV (<joint>_x,_y,_z)
  switchdyn demo  [--out DIR] [--frames T] [--noise SD] [--seed N] [--threads N]
                  simulate a pendulum, fit its first half, predict its second half
)" R"(
figures, viewer and BVH export (docs/visualisation.md):
)";
constexpr const char* kUsageRest = R"(
PATH is a motion file (.bvh, .amc with --skeleton, .c3d, .csv, .npy, .h5) or a folder of them; each
file is one sequence named by its file stem. A CSV has a header row of column names and one
row per frame; an empty cell or NaN is a missing value. Keypoint trackers' files are read
directly (docs/formats.md): DeepLabCut .csv/.h5, SLEAP analysis .h5, anipose 3-D .csv; each
individual of a multi-animal file is a sequence named FILE_INDIVIDUAL.
)";

// Every command's usage block: the lines from "  switchdyn COMMAND" to the next such line.
std::vector<std::pair<std::string, std::string>> usage_blocks() {
  std::string text = kUsage;
  for (const char* part : {switchdyn::kPlotUsage, switchdyn::kViewUsage, switchdyn::kExportBvhUsage}) text += part;
  std::vector<std::pair<std::string, std::string>> blocks;
  size_t at = 0;
  while (at < text.size()) {
    size_t end = text.find('\n', at);
    end = end == std::string::npos ? text.size() : end + 1;
    const std::string line = text.substr(at, end - at);
    constexpr const char* kPrefix = "  switchdyn ";
    if (line.rfind(kPrefix, 0) == 0) {
      const std::string rest = line.substr(std::strlen(kPrefix));
      blocks.push_back({rest.substr(0, rest.find(' ')), line});
    } else if (!blocks.empty() && line.rfind("    ", 0) == 0) {
      blocks.back().second += line;
    }
    at = end;
  }
  return blocks;
}

// `switchdyn COMMAND --help`: that command's usage (and the data options where it reads data);
// false for an unknown command.
bool print_command_usage(const std::string& command) {
  std::string usage;
  for (const auto& [name, block] : usage_blocks()) {
    if (name == command) usage += block;
  }
  if (usage.empty()) return false;
  std::printf("usage:\n%s", usage.c_str());
  if (usage.find("--data") != std::string::npos || usage.find("data options") != std::string::npos) {
    std::printf("%s%s", kUsageRest, switchdyn::kDataOptionsUsage);
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  switchdyn::retain_freed_memory();  // solvers/runtime/allocator.h: every solve reallocates
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "help")) {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    for (const char* part : {switchdyn::kPlotUsage, switchdyn::kViewUsage, switchdyn::kExportBvhUsage, kUsageRest}) {
      std::fputs(part, argc < 2 ? stderr : stdout);
    }
    std::fputs(switchdyn::kDataOptionsUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const std::string command = argv[1];
  if (command == "--version") {
    std::printf("switchdyn: reads .bvh .amc .c3d .csv .npy%s\n",
                switchdyn::hdf5_supported() ? " .h5 (HDF5 tracker files: yes)" : " (HDF5 tracker files: no, built without HDF5)");
    return 0;
  }
  const std::vector<std::string> args(argv + 2, argv + argc);
  for (const std::string& arg : args) {
    if (arg == "--help" || arg == "-h") {
      if (print_command_usage(command)) return 0;
      std::fputs(kUsage, stdout);
      for (const char* part : {switchdyn::kPlotUsage, switchdyn::kViewUsage, switchdyn::kExportBvhUsage, kUsageRest}) {
        std::fputs(part, stdout);
      }
      std::fputs(switchdyn::kDataOptionsUsage, stdout);
      return 0;
    }
  }
  return switchdyn::run_command(command, args);
}
