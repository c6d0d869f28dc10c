#include "tools/label_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "datasets/csv.h"
#include "datasets/errors.h"
#include "datasets/json_output.h"

namespace switchdyn {
namespace fs = std::filesystem;

namespace {

std::string labels_path_for(const std::string& option, const Sequence& sequence, size_t num_sequences) {
  std::error_code ec;
  if (fs::is_directory(option, ec)) {
    const std::string path = (fs::path(option) / (sequence.name + ".csv")).string();
    if (!fs::exists(path, ec)) {
      throw InputError("--labels: " + option + " has no " + sequence.name + ".csv for sequence " + sequence.name);
    }
    return path;
  }
  if (num_sequences != 1) {
    throw UsageError("--labels " + option + " is one file, but --data gives " + std::to_string(num_sequences) +
                     " sequences; give a folder of NAME.csv, one per sequence");
  }
  return option;
}

// One segmentation's scores; a score that is undefined (NaN) is written as null.
Json scores_json(const LabelScores& s, const std::vector<std::string>& label_names) {
  Json label_of_state = Json::array();
  for (const int label : s.label_of_state) label_of_state.push_back(label >= 0 ? Json(label_names[label]) : Json(nullptr));
  return {{"scored_frames", s.scored_frames},
          {"matched_accuracy", s.matched_accuracy},
          {"nmi", s.nmi},
          {"boundary_precision", s.boundaries.precision},
          {"boundary_recall", s.boundaries.recall},
          {"boundary_f1", s.boundaries.f1},
          {"predicted_boundaries", s.boundaries.predicted},
          {"true_boundaries", s.boundaries.actual},
          {"boundary_hits", s.boundaries.hits},
          {"label_of_state", label_of_state}};
}

std::string matched_name(const LabelReport& r, int state) {
  const int label = r.overall.label_of_state[state];
  return label >= 0 ? r.label_names[label] : "-";
}

}  // namespace

SequenceLabels read_labels_option(const Arguments& args, const std::vector<Sequence>& sequences) {
  const std::string option = args.text("--labels");
  SequenceLabels labels;
  for (const Sequence& sequence : sequences) {
    const std::string path = labels_path_for(option, sequence, sequences.size());
    labels.per_sequence.push_back(read_label_column(path, &labels.names));
    check_label_count(path, labels.per_sequence.back(), sequence.name, sequence.num_frames());
  }
  long labelled = 0;
  for (const auto& ids : labels.per_sequence) labelled += static_cast<long>(ids.size()) - std::count(ids.begin(), ids.end(), kUnlabelled);
  if (labelled == 0) throw InputError("--labels: " + option + ": no frame is labelled, so there is nothing to score");
  return labels;
}

int boundary_tolerance_frames(const Arguments& args, double frame_rate) {
  if (args.has("--boundary-tolerance-frames")) {
    if (args.has("--boundary-tolerance")) throw UsageError("give --boundary-tolerance S or --boundary-tolerance-frames N, not both");
    return static_cast<int>(args.integer_or("--boundary-tolerance-frames", 0, 0, 1000000000));
  }
  if (!(frame_rate > 0)) {
    if (args.has("--boundary-tolerance")) {
      throw UsageError("the model has no frame rate, so --boundary-tolerance (seconds) cannot be used; give "
                       "--boundary-tolerance-frames N");
    }
    return 0;  // a state change must fall on the label change itself
  }
  const double seconds = args.number_or("--boundary-tolerance", 0.2, 0.0, 1e6);
  return static_cast<int>(std::lround(seconds * frame_rate));
}

LabelReport score_label_report(const std::vector<std::vector<int>>& states, const SequenceLabels& labels,
                               const std::vector<std::string>& sequence_names, int num_states, int tolerance_frames,
                               double frame_rate) {
  LabelReport r;
  const int num_labels = labels.names.size();
  r.overall = score_against_labels(states, labels.per_sequence, num_states, num_labels, tolerance_frames);
  for (size_t n = 0; n < states.size(); ++n) {
    r.per_sequence.push_back(score_against_labels({states[n]}, {labels.per_sequence[n]}, num_states, num_labels, tolerance_frames));
  }
  r.sequence_names = sequence_names;
  r.label_names = labels.names.names;
  r.tolerance_frames = tolerance_frames;
  r.frame_rate = frame_rate;
  return r;
}

void write_label_report(const std::string& folder, const LabelReport& r) {
  Json sequences = Json::array();
  for (size_t n = 0; n < r.per_sequence.size(); ++n) {
    sequences.push_back({{"name", r.sequence_names[n]}, {"scores", scores_json(r.per_sequence[n], r.label_names)}});
  }
  const Json json = {{"labels", r.label_names},
                     {"boundary_tolerance_frames", r.tolerance_frames},
                     {"boundary_tolerance_seconds", r.frame_rate > 0 ? r.tolerance_frames / r.frame_rate : std::nan("")},
                     {"overall", scores_json(r.overall, r.label_names)},
                     {"sequences", sequences}};
  write_file_atomically((fs::path(folder) / "label_scores.json").string(), json_text(json));

  std::vector<std::string> header{"state"};
  header.insert(header.end(), r.label_names.begin(), r.label_names.end());
  const Eigen::MatrixXi& confusion = r.overall.confusion;
  RowMatrix table(confusion.rows(), confusion.cols() + 1);
  for (long k = 0; k < confusion.rows(); ++k) {
    table(k, 0) = static_cast<double>(k);
    table.row(k).tail(confusion.cols()) = confusion.row(k).cast<double>();
  }
  write_csv((fs::path(folder) / "confusion.csv").string(), header, table);
}

void print_label_report(const LabelReport& r) {
  const LabelScores& s = r.overall;
  const BoundaryScore& b = s.boundaries;
  std::printf("labels (%zu) on %ld frames: matched accuracy %.3f, NMI %.3f, boundary F1 %.3f (precision %.3f, recall "
              "%.3f; %ld state changes, %ld label changes, tolerance %d frames",
              r.label_names.size(), s.scored_frames, s.matched_accuracy, s.nmi, b.f1, b.precision, b.recall, b.predicted,
              b.actual, r.tolerance_frames);
  if (r.frame_rate > 0) std::printf(" = %.3g s", r.tolerance_frames / r.frame_rate);
  std::printf(")\nconfusion (frames; rows: states and their matched label, columns: labels)\n%-14s", "state");
  for (const std::string& name : r.label_names) std::printf(" %10s", name.c_str());
  std::printf("\n");
  for (long k = 0; k < s.confusion.rows(); ++k) {
    std::printf("%-4ld -> %-7s", k, matched_name(r, static_cast<int>(k)).c_str());
    for (long l = 0; l < s.confusion.cols(); ++l) std::printf(" %10d", s.confusion(k, l));
    std::printf("\n");
  }
}

}  // namespace switchdyn
