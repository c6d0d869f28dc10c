#pragma once
// One-to-one matching of the states of two fits (or two models) by how much their posteriors
// overlap, so that state labels from two runs or two subjects can be aligned. State labels are
// arbitrary: a fit with another seed may call the same motion state 1 instead of 0.
// The matching is the Hungarian algorithm (exact maximum-weight assignment, O(n^3)).

#include <Eigen/Core>
#include <vector>

#include "datasets/sequence.h"

namespace switchdyn {

// The assignment of rows to columns that maximises the summed weight: result[r] is the column
// of row r, or -1 when there are more rows than columns and row r is left over. Any shape.
std::vector<int> max_weight_assignment(const Eigen::MatrixXd& weight);

// Expected co-occurrence of states: entry (i, j) = sum over frames of p_a(s = i) p_b(s = j),
// for per-sequence T x S_a and T x S_b posteriors over the same frames (InputError otherwise).
Eigen::MatrixXd state_overlap(const std::vector<RowMatrix>& a, const std::vector<RowMatrix>& b);

struct StateMatching {
  Eigen::MatrixXd overlap;  // S_a x S_b, as state_overlap
  std::vector<int> b_of_a;  // matched state of b for each state of a (-1: none left)
  // Share of frames whose most likely state of a maps to the most likely state of b.
  double agreement = 0.0;
  // Share of the total overlap mass on the matched pairs (soft agreement).
  double matched_mass = 0.0;
};

StateMatching match_states(const std::vector<RowMatrix>& a, const std::vector<RowMatrix>& b);

}  // namespace switchdyn
