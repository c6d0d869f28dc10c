#include "solvers/evaluate/state_matching.h"

#include <algorithm>
#include <limits>
#include <string>

#include "datasets/errors.h"
#include "solvers/evaluate/metrics.h"

namespace switchdyn {

std::vector<int> max_weight_assignment(const Eigen::MatrixXd& weight) {
  const int rows = static_cast<int>(weight.rows()), cols = static_cast<int>(weight.cols());
  std::vector<int> result(rows, -1);
  if (rows == 0 || cols == 0) return result;
  // Square cost matrix (padding with zero weight), minimised: cost = max weight - weight.
  const int n = std::max(rows, cols);
  const double top = weight.maxCoeff();
  auto cost = [&](int r, int c) { return r < rows && c < cols ? top - weight(r, c) : top; };
  // Shortest augmenting paths with row and column potentials u, v (1-based; column 0 is the
  // virtual start). owner[c] is the row assigned to column c.
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(n + 1, 0.0);
  std::vector<int> owner(n + 1, 0), way(n + 1, 0);
  for (int r = 1; r <= n; ++r) {
    owner[0] = r;
    int c0 = 0;
    std::vector<double> min_slack(n + 1, inf);
    std::vector<bool> used(n + 1, false);
    do {
      used[c0] = true;
      const int r0 = owner[c0];
      double delta = inf;
      int c1 = 0;
      for (int c = 1; c <= n; ++c) {
        if (used[c]) continue;
        const double slack = cost(r0 - 1, c - 1) - u[r0] - v[c];
        if (slack < min_slack[c]) {
          min_slack[c] = slack;
          way[c] = c0;
        }
        if (min_slack[c] < delta) {
          delta = min_slack[c];
          c1 = c;
        }
      }
      for (int c = 0; c <= n; ++c) {
        if (used[c]) {
          u[owner[c]] += delta;
          v[c] -= delta;
        } else {
          min_slack[c] -= delta;
        }
      }
      c0 = c1;
    } while (owner[c0] != 0);
    do {  // flip the augmenting path
      const int c1 = way[c0];
      owner[c0] = owner[c1];
      c0 = c1;
    } while (c0 != 0);
  }
  for (int c = 1; c <= n; ++c) {
    const int r = owner[c] - 1;
    if (r < rows && c - 1 < cols) result[r] = c - 1;
  }
  return result;
}

Eigen::MatrixXd state_overlap(const std::vector<RowMatrix>& a, const std::vector<RowMatrix>& b) {
  if (a.size() != b.size()) {
    throw InputError("state matching: " + std::to_string(a.size()) + " sequences against " + std::to_string(b.size()));
  }
  if (a.empty()) throw InputError("state matching: no sequences");
  Eigen::MatrixXd overlap = Eigen::MatrixXd::Zero(a.front().cols(), b.front().cols());
  for (size_t n = 0; n < a.size(); ++n) {
    if (a[n].rows() != b[n].rows()) {
      throw InputError("state matching: sequence " + std::to_string(n + 1) + " has " + std::to_string(a[n].rows()) +
                       " frames in one fit and " + std::to_string(b[n].rows()) + " in the other");
    }
    if (a[n].cols() != overlap.rows() || b[n].cols() != overlap.cols()) {
      throw InputError("state matching: sequence " + std::to_string(n + 1) + " has another number of states");
    }
    overlap += a[n].transpose() * b[n];
  }
  return overlap;
}

StateMatching match_states(const std::vector<RowMatrix>& a, const std::vector<RowMatrix>& b) {
  StateMatching m;
  m.overlap = state_overlap(a, b);
  m.b_of_a = max_weight_assignment(m.overlap);
  double matched = 0.0;
  for (size_t i = 0; i < m.b_of_a.size(); ++i) {
    if (m.b_of_a[i] >= 0) matched += m.overlap(i, m.b_of_a[i]);
  }
  m.matched_mass = m.overlap.sum() > 0 ? matched / m.overlap.sum() : 0.0;
  long frames = 0, agreeing = 0;
  for (size_t n = 0; n < a.size(); ++n) {
    const std::vector<int> sa = most_likely_states(a[n]), sb = most_likely_states(b[n]);
    for (size_t t = 0; t < sa.size(); ++t) {
      agreeing += m.b_of_a[sa[t]] == sb[t];
      ++frames;
    }
  }
  m.agreement = frames ? static_cast<double>(agreeing) / frames : 0.0;
  return m;
}

}  // namespace switchdyn
