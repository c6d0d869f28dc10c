#pragma once
// segment --labels: which labels file goes with which sequence, the boundary tolerance in frames,
// and the scores printed and written (label_scores.json, confusion.csv). The scores themselves are
// solvers/evaluate/label_scoring.h.

#include <string>
#include <vector>

#include "datasets/frame_labels.h"
#include "datasets/sequence.h"
#include "solvers/evaluate/label_scoring.h"
#include "tools/arguments.h"

namespace switchdyn {

// Every sequence's labels, ids shared across files.
struct SequenceLabels {
  LabelSet names;
  std::vector<std::vector<int>> per_sequence;  // as the sequences
};

// --labels FILE (one sequence) or DIR (DIR/NAME.csv for each sequence NAME), each checked to have
// one label per frame of its sequence as loaded (after resampling to the model's frame rate).
// UsageError or InputError naming the option, file or sequence otherwise.
SequenceLabels read_labels_option(const Arguments& args, const std::vector<Sequence>& sequences);

// --boundary-tolerance-frames N, or --boundary-tolerance SECONDS (default 0.2) at frame_rate.
// Without a frame rate (0) the default is 0 frames and seconds are a UsageError.
int boundary_tolerance_frames(const Arguments& args, double frame_rate);

// The scores of all sequences together and of each one on its own (its own state matching).
struct LabelReport {
  LabelScores overall;
  std::vector<LabelScores> per_sequence;
  std::vector<std::string> sequence_names;
  std::vector<std::string> label_names;
  int tolerance_frames = 0;
  double frame_rate = 0.0;  // 0 when unknown
};

LabelReport score_label_report(const std::vector<std::vector<int>>& states, const SequenceLabels& labels,
                               const std::vector<std::string>& sequence_names, int num_states, int tolerance_frames,
                               double frame_rate);

// Writes folder/label_scores.json and folder/confusion.csv.
void write_label_report(const std::string& folder, const LabelReport& report);

// Accuracy, NMI and boundary F1 in one line, then the confusion table.
void print_label_report(const LabelReport& report);

}  // namespace switchdyn
