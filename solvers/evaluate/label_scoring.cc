#include "solvers/evaluate/label_scoring.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <tuple>

#include "datasets/frame_labels.h"
#include "solvers/infer/segment.h"
#include "solvers/evaluate/state_matching.h"

namespace switchdyn {
namespace {

void check_inputs(const std::vector<std::vector<int>>& states, const std::vector<std::vector<int>>& labels, int num_states,
                  int num_labels) {
  if (states.size() != labels.size()) throw std::invalid_argument("score_against_labels: states and labels of different sequence counts");
  for (size_t n = 0; n < states.size(); ++n) {
    if (states[n].size() != labels[n].size()) {
      throw std::invalid_argument("score_against_labels: sequence " + std::to_string(n) + " has " +
                                  std::to_string(states[n].size()) + " states but " + std::to_string(labels[n].size()) + " labels");
    }
    for (size_t t = 0; t < states[n].size(); ++t) {
      if (states[n][t] < 0 || states[n][t] >= num_states || labels[n][t] < kUnlabelled || labels[n][t] >= num_labels) {
        throw std::invalid_argument("score_against_labels: state or label out of range in sequence " + std::to_string(n));
      }
    }
  }
}

// Frames t >= 1 where `ids` changes, among those with frames t-1 and t both labelled.
std::vector<int> changes(const std::vector<int>& ids, const std::vector<int>& labels) {
  std::vector<int> frames;
  for (size_t t = 1; t < ids.size(); ++t) {
    if (labels[t - 1] != kUnlabelled && labels[t] != kUnlabelled && ids[t] != ids[t - 1]) frames.push_back(static_cast<int>(t));
  }
  return frames;
}

void set_rates(BoundaryScore* b) {
  b->precision = b->predicted ? static_cast<double>(b->hits) / b->predicted : 1.0;
  b->recall = b->actual ? static_cast<double>(b->hits) / b->actual : 1.0;
  const double sum = b->precision + b->recall;
  b->f1 = sum > 0 ? 2.0 * b->precision * b->recall / sum : 0.0;
}

}  // namespace

BoundaryScore score_boundaries(const std::vector<int>& states, const std::vector<int>& labels, int tolerance_frames) {
  const std::vector<int> predicted = changes(states, labels), actual = changes(labels, labels);
  // Candidate pairs within the tolerance, closest first: a greedy one-to-one matching.
  std::vector<std::tuple<int, int, int>> pairs;  // distance, predicted index, true index
  for (size_t p = 0; p < predicted.size(); ++p) {
    for (size_t a = 0; a < actual.size(); ++a) {
      const int distance = std::abs(predicted[p] - actual[a]);
      if (distance <= tolerance_frames) pairs.emplace_back(distance, static_cast<int>(p), static_cast<int>(a));
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<bool> predicted_taken(predicted.size()), actual_taken(actual.size());
  BoundaryScore b;
  b.predicted = static_cast<long>(predicted.size());
  b.actual = static_cast<long>(actual.size());
  for (const auto& [distance, p, a] : pairs) {
    if (predicted_taken[p] || actual_taken[a]) continue;
    predicted_taken[p] = actual_taken[a] = true;
    ++b.hits;
  }
  set_rates(&b);
  return b;
}

LabelScores score_against_labels(const std::vector<std::vector<int>>& states, const std::vector<std::vector<int>>& labels,
                                 int num_states, int num_labels, int boundary_tolerance_frames) {
  check_inputs(states, labels, num_states, num_labels);
  LabelScores s;
  s.confusion = Eigen::MatrixXi::Zero(num_states, num_labels);
  std::vector<int> scored_states, scored_labels;
  for (size_t n = 0; n < states.size(); ++n) {
    for (size_t t = 0; t < states[n].size(); ++t) {
      if (labels[n][t] == kUnlabelled) continue;
      s.confusion(states[n][t], labels[n][t]) += 1;
      scored_states.push_back(states[n][t]);
      scored_labels.push_back(labels[n][t]);
    }
    const BoundaryScore b = score_boundaries(states[n], labels[n], boundary_tolerance_frames);
    s.boundaries.predicted += b.predicted;
    s.boundaries.actual += b.actual;
    s.boundaries.hits += b.hits;
  }
  set_rates(&s.boundaries);
  s.scored_frames = static_cast<long>(scored_states.size());
  s.label_of_state = max_weight_assignment(s.confusion.cast<double>());
  long matched = 0;
  for (int state = 0; state < num_states; ++state) {
    int& label = s.label_of_state[state];
    if (label >= 0 && s.confusion(state, label) == 0) label = -1;  // paired with nothing in common
    if (label >= 0) matched += s.confusion(state, label);
  }
  s.matched_accuracy = s.scored_frames ? static_cast<double>(matched) / s.scored_frames : std::nan("");
  s.nmi = normalized_mutual_information(scored_states, scored_labels);
  return s;
}

}  // namespace switchdyn
