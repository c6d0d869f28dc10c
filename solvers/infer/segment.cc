#include "solvers/infer/segment.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include "solvers/evaluate/metrics.h"
#include "solvers/model/model.h"
#include "solvers/variational/state_posterior.h"

namespace switchdyn {

std::vector<int> viterbi_states(const GenerativeParams& params, const VariationalParams& q) {
  const int s = params.config.num_states, frames = q.num_frames();
  const auto& lags = params.config.lags;
  std::vector<const double*> lagged(lags.size());
  // score(t, s): best log probability of a path ending in state s at t; from(t, s): its argmax.
  Eigen::MatrixXd score(frames, s);
  Eigen::MatrixXi from(frames, s);
  const bool layered = q.state_evidence.cols() == s && q.state_evidence.rows() == frames;
  auto evidence = [&](int t, int state) {
    if (layered) return q.state_evidence(t, state);
    if (t < params.config.max_lag()) return 0.0;
    for (size_t j = 0; j < lags.size(); ++j) lagged[j] = q.mean.row(t - lags[j]).data();
    return expected_transition_log_density(params, state, q.mean.row(t).data(), q.log_sd.row(t).data(), lagged.data());
  };
  const Eigen::VectorXd logits = Eigen::Map<const Eigen::VectorXd>(params.initial_state_logits.data(), s);
  const double log_normaliser = logits.maxCoeff() + std::log((logits.array() - logits.maxCoeff()).exp().sum());
  for (int state = 0; state < s; ++state) score(0, state) = logits(state) - log_normaliser + evidence(0, state);
  for (int t = 1; t < frames; ++t) {
    const Eigen::MatrixXd log_switch = switch_probabilities(params, q.mean.row(t - 1).data()).array().max(1e-300).log();
    for (int to = 0; to < s; ++to) {
      Eigen::Index best;
      score(t, to) = (score.row(t - 1).transpose() + log_switch.col(to)).maxCoeff(&best) + evidence(t, to);
      from(t, to) = static_cast<int>(best);
    }
  }
  std::vector<int> path(frames);
  Eigen::Index last;
  score.row(frames - 1).maxCoeff(&last);
  path[frames - 1] = static_cast<int>(last);
  for (int t = frames - 1; t > 0; --t) path[t - 1] = from(t, path[t]);
  return path;
}

std::vector<Segment> segments_from_states(const std::vector<int>& states, const RowMatrix& state_prob) {
  std::vector<Segment> out;
  for (int t = 0; t < static_cast<int>(states.size()); ++t) {
    if (out.empty() || out.back().state != states[t]) out.push_back({t, t, states[t], 0.0});
    out.back().end = t;
  }
  for (Segment& seg : out) {
    seg.mean_posterior = state_prob.col(seg.state).segment(seg.start, seg.duration()).mean();
  }
  return out;
}

std::vector<int> enforce_min_duration(std::vector<int> states, const RowMatrix& state_prob, int min_duration) {
  if (min_duration <= 1) return states;
  while (true) {
    const std::vector<Segment> segs = segments_from_states(states, state_prob);
    if (segs.size() <= 1) return states;
    size_t shortest = 0;
    for (size_t i = 1; i < segs.size(); ++i) {
      if (segs[i].duration() < segs[shortest].duration()) shortest = i;
    }
    const Segment& run = segs[shortest];
    if (run.duration() >= min_duration) return states;
    // Absorb into the neighbour whose state the posterior favours more over this run.
    int target;
    if (shortest == 0) {
      target = segs[1].state;
    } else if (shortest + 1 == segs.size()) {
      target = segs[shortest - 1].state;
    } else {
      const int left = segs[shortest - 1].state, right = segs[shortest + 1].state;
      const double left_score = state_prob.col(left).segment(run.start, run.duration()).mean();
      const double right_score = state_prob.col(right).segment(run.start, run.duration()).mean();
      target = left_score >= right_score ? left : right;
    }
    for (int t = run.start; t <= run.end; ++t) states[t] = target;
  }
}

std::vector<int> segment_states(const Model& model, const VariationalParams& q, bool viterbi, int min_duration) {
  std::vector<int> states = viterbi ? viterbi_states(model.params, q) : most_likely_states(q.state_prob);
  return enforce_min_duration(std::move(states), q.state_prob, min_duration);
}

namespace {
double median(std::vector<int> values) {
  if (values.empty()) return 0.0;
  const size_t half = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + half, values.end());
  if (values.size() % 2) return values[half];
  const int upper = values[half];
  return 0.5 * (upper + *std::max_element(values.begin(), values.begin() + half));
}
}  // namespace

std::vector<StateSummary> summarize_segments(const std::vector<std::vector<Segment>>& segments, int num_states) {
  std::vector<StateSummary> out(num_states);
  std::vector<std::vector<int>> durations(num_states);
  long total = 0;
  for (int s = 0; s < num_states; ++s) out[s].state = s;
  for (const auto& sequence : segments) {
    for (const Segment& seg : sequence) {
      out[seg.state].share += seg.duration();
      out[seg.state].visits += 1;
      durations[seg.state].push_back(seg.duration());
      total += seg.duration();
    }
  }
  for (int s = 0; s < num_states; ++s) {
    StateSummary& summary = out[s];
    summary.mean_duration = summary.visits ? summary.share / summary.visits : 0.0;
    summary.median_duration = median(durations[s]);
    summary.share = total ? summary.share / total : 0.0;
  }
  return out;
}

double normalized_mutual_information(const std::vector<int>& a, const std::vector<int>& b) {
  const size_t n = std::min(a.size(), b.size());
  if (n == 0) return std::nan("");
  std::map<int, double> pa, pb;
  std::map<std::pair<int, int>, double> pab;
  for (size_t i = 0; i < n; ++i) {
    pa[a[i]] += 1.0 / n;
    pb[b[i]] += 1.0 / n;
    pab[{a[i], b[i]}] += 1.0 / n;
  }
  auto entropy = [](const std::map<int, double>& p) {
    double h = 0.0;
    for (const auto& [k, v] : p) h -= v * std::log(v);
    return h;
  };
  double mutual = 0.0;
  for (const auto& [key, v] : pab) mutual += v * std::log(v / (pa[key.first] * pb[key.second]));
  const double ha = entropy(pa), hb = entropy(pb);
  if (ha + hb <= 0) return 1.0;  // both constant: they agree
  return 2.0 * mutual / (ha + hb);
}

}  // namespace switchdyn
