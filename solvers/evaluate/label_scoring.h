#pragma once
// Scores a segmentation (one state per frame) against known per-frame behaviour labels.
// State ids are arbitrary, so states are first matched one-to-one to labels.
//
// Definitions, over the scored frames (those whose label is not kUnlabelled):
//  - confusion(s, l): the number of scored frames in state s with label l (states x labels).
//  - Matching: the one-to-one assignment of states to labels that maximises the frames the
//    matched pairs share (Hungarian, max_weight_assignment). A state left over (more states
//    than labels) or matched only to a label it shares no frame with has no label.
//  - matched accuracy: the share of scored frames whose state is matched to their label.
//  - NMI: normalized_mutual_information (solvers/infer/segment.h) of states and labels.
//  - Boundaries: a boundary is a frame t >= 1 of a sequence whose state (predicted) or label
//    (true) differs from frame t-1's; only frames t with t-1 and t both labelled count. A
//    predicted boundary is a hit when a true boundary not yet taken lies within
//    +-tolerance frames; pairs are taken closest first (ties: earlier frames first).
//    precision = hits / predicted (1 when none is predicted), recall = hits / true (1 when
//    there is none), F1 their harmonic mean (0 when both are 0).

#include <Eigen/Core>
#include <vector>

namespace switchdyn {

struct BoundaryScore {
  long predicted = 0, actual = 0, hits = 0;
  double precision = 1.0, recall = 1.0, f1 = 1.0;
};

struct LabelScores {
  long scored_frames = 0;
  double matched_accuracy = 0.0;  // NaN when no frame is scored
  double nmi = 0.0;               // NaN when no frame is scored
  Eigen::MatrixXi confusion;      // num_states x num_labels
  std::vector<int> label_of_state;  // matched label of each state, -1 for none
  BoundaryScore boundaries;
};

// states[n] and labels[n]: sequence n's per-frame states (0..num_states-1) and label ids
// (0..num_labels-1, or kUnlabelled), of equal length. std::invalid_argument otherwise.
LabelScores score_against_labels(const std::vector<std::vector<int>>& states, const std::vector<std::vector<int>>& labels,
                                 int num_states, int num_labels, int boundary_tolerance_frames);

// The boundary score of one sequence (as score_against_labels defines it).
BoundaryScore score_boundaries(const std::vector<int>& states, const std::vector<int>& labels, int tolerance_frames);

}  // namespace switchdyn
