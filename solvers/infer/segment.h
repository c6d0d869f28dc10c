#pragma once
// Segmentation of sequences into motion states: per-frame most likely states, the most likely
// state *sequence* under the learned switching model (Viterbi), a minimum segment duration, the
// segments table and per-state summaries, and scores against known labels.

#include <vector>

#include "ceres_model/parameters.h"

namespace switchdyn {

struct Model;  // solvers/model/model.h

enum class SegmentMethod {
  kMarginal,  // argmax_s q(s_t) per frame (eq. 7)
  kViterbi,   // argmax over state sequences of p(s_0) prod p(s_t | s_{t-1}, m_{t-1}) N(m_t; mu_s, sd_s^2)
};

struct Segment {
  int start = 0, end = 0;  // frames, inclusive
  int state = 0;
  double mean_posterior = 0.0;  // mean q(s_t = state) over the segment
  int duration() const { return end - start + 1; }
};

struct StateSummary {
  int state = 0;
  double share = 0.0;          // fraction of frames
  double mean_duration = 0.0;    // frames per segment
  double median_duration = 0.0;  // frames; robust to the one long segment that skews the mean
  int visits = 0;                // number of segments; 0 for a state that no frame is in
};

// Most likely state sequence under the model, given q(z): each frame's evidence is the expected
// transition log density under q(z_t) at the lagged means, as in q(s) (eq. 7).
std::vector<int> viterbi_states(const GenerativeParams& params, const VariationalParams& posterior);

// Runs shorter than min_duration frames are absorbed by a neighbouring segment (the one whose
// state has the higher mean posterior over the run), shortest first, until none is left.
std::vector<int> enforce_min_duration(std::vector<int> states, const RowMatrix& state_prob, int min_duration);

// Each frame's state: the most likely under q(s) or the Viterbi path, then segments shorter than
// min_duration frames merged into their neighbours (enforce_min_duration).
std::vector<int> segment_states(const Model& model, const VariationalParams& posterior, bool viterbi, int min_duration);

std::vector<Segment> segments_from_states(const std::vector<int>& states, const RowMatrix& state_prob);
std::vector<StateSummary> summarize_segments(const std::vector<std::vector<Segment>>& segments, int num_states);

// Normalised mutual information between two labelings (arithmetic-mean normalisation); 1 when
// they agree up to renaming, 0 when independent.
double normalized_mutual_information(const std::vector<int>& a, const std::vector<int>& b);

}  // namespace switchdyn
