// switchdyn: the command-line tool. Dispatches to a subcommand and reports errors once:
// exit 2 for bad usage or input, 1 for failures at run time.

#include <glog/logging.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "datasets/keypoints.h"
#include "solvers/runtime/allocator.h"
#include "solvers/runtime/distributed.h"
#ifdef SWITCHDYN_HAVE_MPI
#include "solvers/runtime/distributed_mpi.h"
#endif
#include "tools/arguments.h"
#include "tools/cli.h"
#include "tools/data_options.h"
#include "tools/fit_arguments.h"
#include "tools/viz_commands.h"

namespace {

constexpr const char* kOverview = R"(switchdyn: switching dynamical latent models of 3D skeletal motion

usage: switchdyn COMMAND [options]      (switchdyn COMMAND --help: that command's options)

fit a model and apply it:
  switchdyn fit         fit a model to motion files: .bvh .amc .c3d .csv .npy, tracker files
  switchdyn segment     motion states per frame, the segments, per-state summaries
  switchdyn infer       posteriors, one-step predictions with sd, scores beside the baselines
  switchdyn impute      fill missing entries (marker gaps), with sd
  switchdyn forecast    forecasts with sd from the end of each sequence
  switchdyn generate    motion rolled out by the learned dynamics, of one state or switching
choose and compare models:
  switchdyn select      fit a grid of states, latent sizes and lags; recommend by held-out scores
  switchdyn compare-states   match the states of two fits one-to-one
  switchdyn experiment  the paper's tables: full model, ablations, baselines, over seeds
data, figures and viewer:
  switchdyn convert     a motion file's coordinates as CSV
  switchdyn plot        figures: segmentation, prediction, ELBO, flow field, generated motion
  switchdyn view        a browser page: the skeleton coloured by its states
  switchdyn export-bvh  positions back onto a skeleton as BVH
  switchdyn demo        simulate a pendulum, fit it, predict it (no data needed)

Common options: --seed N, --threads N and --quiet behave alike on every command that fits or
infers; the data options (--fps, --root-relative, --joints, ...) on every command that reads
data; --v N raises the verbosity of glog, Ceres' logger (to stderr). Reference: docs/cli.md
(every option), docs/advanced.md, docs/formats.md.
)";

constexpr const char* kUsage = R"(switchdyn: switching dynamical latent models of 3D skeletal motion

usage:
  switchdyn fit   --data PATH [PATH...] --model OUT [--states S] [--latent K] [--lags 1,2]
                  [--transition gated|mlp|linear] [--segment-duration SECONDS]
                  [--seed N] [--threads N] [--max-rounds N] [--min-rounds N] [--stop elbo|validation]
                  [--restarts N] [--checkpoint FILE [--checkpoint-every N]] [--resume FILE]
                  [--history FILE.csv] [--verbose | --quiet] [--advanced KEY=VALUE ...]
                  --states: motion states (default 2)
                  --latent: latent dimensions (default: from the data, the principal components
                  that explain 95% of the variance, 2 to 10; printed)
                  --lags: the latents' lags of the dynamics (default 1,2)
                  --transition: the state dynamics' network: the authors' code's gated variant
                  (gated, default), the paper's MLP (mlp), or linear
                  --segment-duration: the expected length of a segment in seconds (a sticky
                  prior on the states' transitions; default: the data decide)
                  --max-rounds, --min-rounds: bounds on the fitting rounds (150, 10)
                  --stop: when the fit ends: the ELBO's convergence rule (elbo, default), or the
                  number of rounds whose model best predicts the held-out last 15% of each
                  training sequence, refitted on all of it (validation; several times slower)
                  --restarts: N fits from seeds seed + i*1000003, poor ones (by ELBO) stopped at
                  round 20; kept: the lowest one-step NRMSE on the training data
                  --checkpoint: the full fit state every N rounds (default 10) and on
                  SIGINT/SIGTERM (exit 130/143); --resume continues it to the same model
                  --advanced: the paper's ablations and solver settings (`switchdyn fit
                  --advanced help`, docs/advanced.md)
                  mpirun -np N switchdyn fit ...: the sequences' and states' solves shared over N
                  MPI ranks, the model byte-identical to one process's; rank 0 writes the files
                  (docs/scaling.md; `switchdyn --version` says whether this build has MPI)
  switchdyn infer --model MODEL --data PATH [PATH...] --out DIR [--protocol smoothed|filtered]
                  [--predictor corrected|combined|adaptive|residual-carry|latent] [--advanced state-posterior=chain|filtered]
                  [--seed N] [--threads N] [--quiet]
                  --predictor: the one-step forecast; default combined: the fitted model's
                  (corrected), dynamics learnt online on the data in the model's latent
                  coordinates (adaptive), persistence and constant velocity, each frame weighted
                  by their recent errors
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
                  regression on the other markers and a rigid-body fill from every marker
                  weighted by its rigidity, weighted by gap length on gaps hidden in the data
                  itself, then pulled softly to the marker's distances to its most rigid
                  neighbours; residual-spline, residual-interpolation: that
                  residual correction alone; sd: the validation error spread over each gap, or the
                  posterior's widened by the residual's drift); with --hide, score every imputer
                  and baseline, overall and by gap length (0.1-0.5, 0.5-1, 1-2 s)
  switchdyn select --data PATH... --out DIR [--states 1..8] [--latent 2,5,10] [--lags 1,2 [1 ...]]
                  [--folds N | --holdout F] [--seeds N] [--restarts N] [--threads N]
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
  switchdyn convert --in FILE [--skeleton ASF] --out FILE.csv [data options] [--quiet]
                  write a motion file's joint/marker coordinates as CSV (<joint>_x,_y,_z)
  switchdyn demo  [--out DIR] [--frames T] [--noise SD] [--seed N] [--threads N] [--quiet]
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

// glog, the logger of Ceres (and of any Google library a pipeline links): its messages go to
// stderr, never to log files a command-line run would leave behind; `--v N` raises the
// verbosity of its VLOG(N) messages and `--logtostderr` is accepted as Google's tools accept it.
// Both are taken out of the command's arguments, valid with every command.
std::vector<std::string> apply_logging_options(std::vector<std::string> args) {
  FLAGS_logtostderr = true;
  std::vector<std::string> rest;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    std::string level;
    if (arg == "--logtostderr") continue;
    if (arg == "--v") {
      if (i + 1 == args.size()) throw switchdyn::UsageError("--v: needs a verbosity level, e.g. --v 1");
      level = args[++i];
    } else if (arg.rfind("--v=", 0) == 0) {
      level = arg.substr(4);
    } else {
      rest.push_back(arg);
      continue;
    }
    char* end = nullptr;
    const long v = std::strtol(level.c_str(), &end, 10);
    if (level.empty() || *end != '\0' || v < 0 || v > 10) {
      throw switchdyn::UsageError("--v: expected a verbosity level 0..10, got '" + level + "'");
    }
    FLAGS_v = static_cast<int>(v);
  }
  return rest;
}

}  // namespace

int main(int argc, char** argv) {
  switchdyn::retain_freed_memory();  // solvers/runtime/allocator.h: every solve reallocates
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "help")) {
    std::fputs(kOverview, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const std::string command = argv[1];
  if (command == "--version") {
    std::printf("switchdyn: reads .bvh .amc .c3d .csv .npy%s\n",
                switchdyn::hdf5_supported() ? " .h5 (HDF5 tracker files: yes)" : " (HDF5 tracker files: no, built without HDF5)");
#ifdef SWITCHDYN_HAVE_MPI
    std::printf("switchdyn: MPI fits (mpirun -np N switchdyn fit): yes\n");
#else
    std::printf("switchdyn: MPI fits (mpirun -np N switchdyn fit): no, built without MPI\n");
#endif
    return 0;
  }
  google::InitGoogleLogging(argv[0]);
  std::vector<std::string> args;
  try {
    args = apply_logging_options(std::vector<std::string>(argv + 2, argv + argc));
  } catch (const switchdyn::UsageError& e) {
    std::fprintf(stderr, "switchdyn %s: %s\n", command.c_str(), e.what());
    return 2;
  }
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--help" || args[i] == "-h") {
      if (print_command_usage(command)) return 0;
      std::fputs(kOverview, stdout);
      return 0;
    }
    if (args[i] == "--advanced" && i + 1 < args.size() && args[i + 1] == "help") {
      switchdyn::print_advanced_settings();
      return 0;
    }
  }
  // Under mpirun: fit shares its rounds over the ranks; every other command would run N
  // copies writing the same files, so it is refused.
  if (switchdyn::launched_by_mpi()) {
#ifdef SWITCHDYN_HAVE_MPI
    if (command != "fit") {
      std::fprintf(stderr, "switchdyn %s: runs in one process; only fit is shared over MPI ranks (run it without mpirun)\n",
                   command.c_str());
      return 2;
    }
    const std::unique_ptr<switchdyn::ProcessGroup> group = switchdyn::start_mpi(&argc, &argv);
    switchdyn::set_process_group(group.get());
    const int code = switchdyn::run_command(command, args);
    switchdyn::set_process_group(nullptr);
    return code;  // after MPI_Finalize (group's destructor): rank 0 has written the model by then
#else
    std::fprintf(stderr,
                 "switchdyn %s: this build has no MPI (configured with SWITCHDYN_MPI=OFF or without libopenmpi-dev), so "
                 "each of mpirun's copies would fit alone: run it without mpirun, or rebuild with MPI\n",
                 command.c_str());
    return 2;
#endif
  }
  return switchdyn::run_command(command, args);
}
