// switchdyn compare-states: aligns the state labels of two fits. Either two models inferred on
// the same data (two seeds, or two subjects' models on one subject's motion), or two `infer`
// output folders of the same sequences. States are matched one-to-one by how much their
// posteriors overlap (Hungarian assignment, solvers/evaluate/state_matching.h).

#include <cstdio>
#include <map>
#include <sstream>

#include "datasets/csv.h"
#include "datasets/errors.h"
#include "datasets/output_folder.h"
#include "plots/motion_inputs.h"
#include "solvers/train/fit.h"
#include "solvers/model/model_io.h"
#include "solvers/evaluate/state_matching.h"
#include "tools/arguments.h"
#include "tools/data_options.h"
#include "tools/selection_commands.h"

namespace switchdyn {
namespace {

struct LabelledPosteriors {
  std::vector<std::string> names;
  std::vector<RowMatrix> a, b;
  std::string label_a, label_b;
};

LabelledPosteriors from_models(const Arguments& args) {
  const std::vector<std::string> paths = args.list("--models");
  if (paths.size() != 2) throw UsageError("--models: expected two model files, got " + std::to_string(paths.size()));
  const Model first = load_model(paths[0]), second = load_model(paths[1]);
  const LoadedData data = load_data(args, first.frame_rate);
  InferOptions options;
  options.seed = static_cast<uint64_t>(args.integer_or("--seed", 0, 0, 1L << 62));
  options.num_threads = static_cast<int>(args.integer_or("--threads", 1, 1, 256));
  LabelledPosteriors p;
  p.label_a = paths[0];
  p.label_b = paths[1];
  // Only q(s) is compared: the posteriors alone, without the predictions infer also makes.
  const std::vector<VariationalParams> qa = infer_posteriors(first, normalise_for_model(first, data.sequences), options);
  const std::vector<VariationalParams> qb = infer_posteriors(second, normalise_for_model(second, data.sequences), options);
  for (size_t n = 0; n < data.sequences.size(); ++n) {
    p.names.push_back(data.sequences[n].name);
    p.a.push_back(qa[n].state_prob);
    p.b.push_back(qb[n].state_prob);
  }
  return p;
}

LabelledPosteriors from_infer_folders(const Arguments& args) {
  const std::vector<std::string> dirs = args.list("--infer");
  if (dirs.size() != 2) throw UsageError("--infer: expected two infer output folders, got " + std::to_string(dirs.size()));
  std::map<std::string, RowMatrix> second;
  for (const std::string& folder : infer_folders(dirs[1])) {
    const StatePath path = read_states_csv(folder + "/states.csv");
    second[path.name] = path.probabilities;
  }
  LabelledPosteriors p;
  p.label_a = dirs[0];
  p.label_b = dirs[1];
  for (const std::string& folder : infer_folders(dirs[0])) {
    const StatePath path = read_states_csv(folder + "/states.csv");
    const auto it = second.find(path.name);
    if (it == second.end()) continue;
    p.names.push_back(path.name);
    p.a.push_back(path.probabilities);
    p.b.push_back(it->second);
  }
  if (p.names.empty()) throw InputError("--infer: " + dirs[0] + " and " + dirs[1] + " share no sequence names");
  return p;
}

}  // namespace

int run_compare_states(const std::vector<std::string>& args) {
  const Arguments a(args, with_data_options({"--models", "--infer", "--out", "--seed", "--threads"}), with_data_flags({}));
  if (a.has("--models") == a.has("--infer")) {
    throw UsageError("give --models A.sdm B.sdm with --data, or --infer DIR_A DIR_B");
  }
  if (a.has("--infer") && a.has("--data")) throw UsageError("--infer compares saved posteriors; --data goes with --models");
  if (a.has("--out")) check_output_file(a.text("--out"), "--out");
  const LabelledPosteriors p = a.has("--models") ? from_models(a) : from_infer_folders(a);
  const StateMatching m = match_states(p.a, p.b);
  long frames = 0;
  for (const RowMatrix& q : p.a) frames += q.rows();
  std::printf("compare-states: %zu sequences, %ld frames; A = %s (%ld states), B = %s (%ld states)\n", p.names.size(), frames,
              p.label_a.c_str(), static_cast<long>(m.overlap.rows()), p.label_b.c_str(), static_cast<long>(m.overlap.cols()));
  std::printf("%8s %8s %14s %14s %14s\n", "state A", "state B", "shared frames", "share of A", "share of B");
  std::ostringstream csv;
  csv << "state_a,state_b,shared_frames,share_of_a,share_of_b\n";
  for (long i = 0; i < m.overlap.rows(); ++i) {
    const int j = m.b_of_a[i];
    const double shared = j >= 0 ? m.overlap(i, j) : 0.0;
    const double of_a = m.overlap.row(i).sum() > 0 ? shared / m.overlap.row(i).sum() : 0.0;
    const double of_b = j >= 0 && m.overlap.col(j).sum() > 0 ? shared / m.overlap.col(j).sum() : 0.0;
    const std::string b = j >= 0 ? std::to_string(j) : "-";
    std::printf("%8ld %8s %14.1f %14.3f %14.3f\n", i, b.c_str(), shared, of_a, of_b);
    csv << i << "," << (j >= 0 ? std::to_string(j) : "") << "," << shared << "," << of_a << "," << of_b << "\n";
  }
  std::printf("agreement of the most likely states after matching: %.3f; matched posterior mass: %.3f\n", m.agreement,
              m.matched_mass);
  if (a.has("--out")) {
    write_file_atomically(a.text("--out"), csv.str());
    std::printf("matching written to %s\n", a.text("--out").c_str());
  }
  return 0;
}

}  // namespace switchdyn
