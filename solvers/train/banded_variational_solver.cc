#include "solvers/train/banded_variational_solver.h"

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_map>

#include "solvers/train/levenberg_marquardt.h"

namespace switchdyn {
namespace {

using namespace levenberg_marquardt;
using Clock = std::chrono::steady_clock;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// A residual block's free parameter block: which of its blocks, where its columns sit in the
// block's free columns side by side (in the problem's column order) and in the problem's.
struct FreeBlock {
  int block, local, column, size;
};

// One residual block: its cost and blocks, and where each block's columns start (-1: held).
struct Residual {
  const ceres::CostFunction* cost;
  std::vector<double*> blocks;
  std::vector<int> column;
  std::vector<FreeBlock> free;  // by column
  int width = 0;                // free columns
  bool contiguous = true;       // the free columns one run in the problem's order
};

// The free columns, frame by frame, and every residual block over them.
struct Layout {
  std::vector<double*> blocks;
  std::vector<int> offset, size;
  int columns = 0, band = 0;  // band: the widest reach of a residual block below the diagonal
  // Per column, how far below its diagonal J^T J and its Cholesky factor can be nonzero (at
  // most `band`): in frame order a frame's first column reaches the end of the frame max(lags)
  // on, its last one that frame's end, so with lags {1, 2} the factorisation's flops within the
  // envelope are about a quarter fewer than over the whole band.
  std::vector<int> reach;
  std::vector<Residual> residuals;
};

// Each column's reach: the last column of any residual block over it, made non-decreasing
// from column to column. The factor fills in nothing outside that envelope (George & Liu,
// 1981): the update by column j touches rows up to j's last, which every column it reaches
// covers.
std::vector<int> envelope_reach(const Layout& layout) {
  std::vector<int> last(layout.columns);
  for (int j = 0; j < layout.columns; ++j) last[j] = j;
  for (const Residual& r : layout.residuals) {
    if (r.free.empty()) continue;
    const FreeBlock& high = r.free.back();
    const int end = high.column + high.size - 1;
    for (const FreeBlock& f : r.free) {
      for (int j = f.column; j < f.column + f.size; ++j) last[j] = std::max(last[j], end);
    }
  }
  std::vector<int> reach(layout.columns);
  int running = 0;
  for (int j = 0; j < layout.columns; ++j) {
    running = std::max(running, last[j]);
    reach[j] = std::min(running - j, layout.band);
  }
  return reach;
}

bool build_layout(ceres::Problem* problem, const std::vector<double*>& order, int max_band, Layout* layout) {
  std::unordered_map<const double*, int> column_of;
  for (double* block : order) {
    if (!problem->HasParameterBlock(block) || problem->IsParameterBlockConstant(block)) continue;
    const int size = problem->ParameterBlockSize(block);
    column_of[block] = layout->columns;
    layout->blocks.push_back(block);
    layout->offset.push_back(layout->columns);
    layout->size.push_back(size);
    layout->columns += size;
  }
  std::vector<ceres::ResidualBlockId> ids;
  problem->GetResidualBlocks(&ids);
  for (ceres::ResidualBlockId id : ids) {
    if (problem->GetLossFunctionForResidualBlock(id) != nullptr) return false;
    Residual r;
    r.cost = problem->GetCostFunctionForResidualBlock(id);
    problem->GetParameterBlocksForResidualBlock(id, &r.blocks);
    int low = layout->columns, high = -1;
    for (double* block : r.blocks) {
      const auto found = column_of.find(block);
      if (found == column_of.end()) {
        if (!problem->IsParameterBlockConstant(block)) return false;
        r.column.push_back(-1);
        continue;
      }
      r.column.push_back(found->second);
      low = std::min(low, found->second);
      high = std::max(high, found->second + problem->ParameterBlockSize(block) - 1);
    }
    if (high >= 0) layout->band = std::max(layout->band, high - low);
    for (size_t b = 0; b < r.blocks.size(); ++b) {
      if (r.column[b] >= 0) r.free.push_back({static_cast<int>(b), 0, r.column[b], r.cost->parameter_block_sizes()[b]});
    }
    std::sort(r.free.begin(), r.free.end(), [](const FreeBlock& a, const FreeBlock& b) { return a.column < b.column; });
    for (FreeBlock& f : r.free) {
      if (r.width > 0 && f.column != r.free.front().column + r.width) r.contiguous = false;
      f.local = r.width;
      r.width += f.size;
    }
    layout->residuals.push_back(std::move(r));
  }
  if (layout->band > max_band) return false;
  layout->reach = envelope_reach(*layout);
  return true;
}

// The lower band of a symmetric matrix: band(d, j) = A(j + d, j), d = 0..width.
class Band {
 public:
  // reach[j] <= width: how far below the diagonal column j can be nonzero, the factor's too.
  Band(int width, const std::vector<int>& reach)
      : values_(Eigen::MatrixXd::Zero(width + 1, static_cast<long>(reach.size()))), width_(width), reach_(reach) {}
  int columns() const { return static_cast<int>(values_.cols()); }
  int width() const { return width_; }
  // A(j + below .. j + below + length - 1, j), below >= 0.
  auto column_segment(int j, int below, int length) {
    return values_.col(j).segment(below, length);
  }
  Eigen::VectorXd diagonal() const { return values_.row(0).transpose(); }
  void set_zero() { values_.setZero(); }
  // A -> S A S with S = diag(scale).
  void scale(const Eigen::VectorXd& s) {
    for (int j = 0; j < columns(); ++j) {
      const int reach = reach_[j];
      values_.col(j).head(reach + 1).array() *= s(j) * s.segment(j, reach + 1).array();
    }
  }
  // A x.
  Eigen::VectorXd multiply(const Eigen::VectorXd& x) const {
    Eigen::VectorXd y = values_.row(0).transpose().cwiseProduct(x);
    for (int j = 0; j < columns(); ++j) {
      const int reach = full_reach(j);  // zeros beyond the envelope, summed as before
      if (reach == 0) continue;
      const auto below = values_.col(j).segment(1, reach);
      y.segment(j + 1, reach) += below * x(j);
      y(j) += below.dot(x.segment(j + 1, reach));
    }
    return y;
  }
  // (A + diag(damping))^{-1} b by a banded Cholesky factorisation; false where it is not
  // positive definite.
  bool solve(const Eigen::VectorXd& damping, const Eigen::VectorXd& b, Eigen::VectorXd* x) {
    // The factor in a buffer kept between the tries of a solve: a band of thousands of columns
    // is an allocation large enough to be mapped afresh (and page-faulted) each time.
    factor_ = values_;
    factor_.row(0) += damping.transpose();
    const int n = columns(), stride = width_ + 1;
    double* l = factor_.data();  // column j of the factor, from its diagonal down: l + j * stride
    // Left-looking: column j less the columns before it that reach row j, four at a time (a
    // quarter of the loads and stores of column j). Column k reaches rows up to
    // end(k) = k + reach_[k], which never decreases with k, so those columns are k0..j-1 and
    // each reaches at least as far as the one before it.
    auto end = [&](int k) { return k + reach_[k]; };
    auto below = [&](int k, int j) { return l + static_cast<long>(k) * stride + (j - k); };  // L(j.., k)
    int k0 = 0;
    for (int j = 0; j < n; ++j) {
      double* __restrict column = l + static_cast<long>(j) * stride;
      while (end(k0) < j) ++k0;
      int k = k0;
      for (; k + 4 <= j; k += 4) {
        const double* __restrict s[4] = {below(k, j), below(k + 1, j), below(k + 2, j), below(k + 3, j)};
        const double a0 = s[0][0], a1 = s[1][0], a2 = s[2][0], a3 = s[3][0];
        const int common = end(k) - j;  // rows that all four reach
        for (int i = 0; i <= common; ++i) column[i] -= (a0 * s[0][i] + a1 * s[1][i]) + (a2 * s[2][i] + a3 * s[3][i]);
        for (int m = 1; m < 4; ++m) {
          const double a = s[m][0];
          for (int i = common + 1; i <= end(k + m) - j; ++i) column[i] -= a * s[m][i];
        }
      }
      for (; k < j; ++k) {
        const double* __restrict source = below(k, j);
        const double a = source[0];
        for (int i = 0; i <= end(k) - j; ++i) column[i] -= a * source[i];
      }
      if (!(column[0] > 0.0)) return false;
      const double pivot = std::sqrt(column[0]);
      column[0] = pivot;
      for (int i = 1; i <= reach_[j]; ++i) column[i] /= pivot;
    }
    const Eigen::MatrixXd& factor = factor_;
    *x = b;
    for (int j = 0; j < n; ++j) {  // L y = b
      (*x)(j) /= factor(0, j);
      const int reach = reach_[j];
      x->segment(j + 1, reach) -= factor.col(j).segment(1, reach) * (*x)(j);
    }
    for (int j = n - 1; j >= 0; --j) {  // L^T x = y
      // Over the whole band, zeros beyond the envelope included: a dot product's rounding
      // depends on its length, and the fit's path on the last bit of each step.
      const int reach = full_reach(j);
      (*x)(j) = ((*x)(j) - factor.col(j).segment(1, reach).dot(x->segment(j + 1, reach))) / factor(0, j);
    }
    return x->allFinite();
  }

 private:
  int full_reach(int j) const { return std::min(width_, columns() - 1 - j); }

  Eigen::MatrixXd values_, factor_;
  int width_;
  const std::vector<int>& reach_;
};

// The least-squares problem 0.5 |r|^2 at the blocks' values now: its cost, and with the
// Jacobian, the gradient J^T r and the band J^T J.
class BandedProblem {
 public:
  explicit BandedProblem(const Layout& layout) : layout_(layout), normal_(layout_.band, layout_.reach) {}

  int columns() const { return layout_.columns; }
  Band& normal() { return normal_; }
  const Eigen::VectorXd& gradient() const { return gradient_; }

  bool evaluate(bool with_jacobian, double* cost) {
    *cost = 0.0;
    if (with_jacobian) {
      normal_.set_zero();
      gradient_.setZero(columns());
    }
    for (const Residual& r : layout_.residuals) {
      if (!evaluate_residual(r, with_jacobian, cost)) return false;
    }
    return std::isfinite(*cost);
  }

  Eigen::VectorXd values() const {
    Eigen::VectorXd x(columns());
    for (size_t b = 0; b < layout_.blocks.size(); ++b) {
      x.segment(layout_.offset[b], layout_.size[b]) = Eigen::Map<const Eigen::VectorXd>(layout_.blocks[b], layout_.size[b]);
    }
    return x;
  }
  void set_values(const Eigen::VectorXd& x) {
    for (size_t b = 0; b < layout_.blocks.size(); ++b) {
      Eigen::Map<Eigen::VectorXd>(layout_.blocks[b], layout_.size[b]) = x.segment(layout_.offset[b], layout_.size[b]);
    }
  }

 private:
  bool evaluate_residual(const Residual& r, bool with_jacobian, double* cost) {
    const int rows = r.cost->num_residuals();
    residual_.resize(rows);
    pointers_.assign(r.blocks.size(), nullptr);
    if (with_jacobian) {
      if (jacobians_.size() < r.blocks.size()) jacobians_.resize(r.blocks.size());
      for (const FreeBlock& f : r.free) {
        jacobians_[f.block].resize(rows, f.size);
        pointers_[f.block] = jacobians_[f.block].data();
      }
    }
    if (!r.cost->Evaluate(r.blocks.data(), residual_.data(), with_jacobian ? pointers_.data() : nullptr)) return false;
    *cost += 0.5 * residual_.squaredNorm();
    if (!with_jacobian || r.width == 0) return true;
    // The block's free columns side by side, in the problem's column order. Rows that are zero
    // in the residual and in every free column (a term that evaluated to zero: a state of
    // negligible q_t(s), kNegligibleStateWeight) add nothing to J^T J or J^T r and are left out.
    kept_rows_.clear();
    for (int i = 0; i < rows; ++i) {
      bool zero = residual_(i) == 0.0;
      for (size_t f = 0; zero && f < r.free.size(); ++f) zero = (jacobians_[r.free[f].block].row(i).array() == 0.0).all();
      if (!zero) kept_rows_.push_back(i);
    }
    const int kept = static_cast<int>(kept_rows_.size());
    if (kept == 0) return true;
    local_.resize(kept, r.width);
    if (kept == rows) {
      for (const FreeBlock& f : r.free) local_.middleCols(f.local, f.size) = jacobians_[f.block];
      local_residual_ = residual_;
    } else {
      local_residual_.resize(kept);
      for (int j = 0; j < kept; ++j) {
        const int i = kept_rows_[j];
        local_residual_(j) = residual_(i);
        for (const FreeBlock& f : r.free) local_.row(j).segment(f.local, f.size) = jacobians_[f.block].row(i);
      }
    }
    local_gradient_.noalias() = local_.transpose() * local_residual_;
    for (const FreeBlock& f : r.free) gradient_.segment(f.column, f.size) += local_gradient_.segment(f.local, f.size);
    if (r.contiguous) {
      // Then column a of J_b^T J_b from its diagonal down is one segment of a band column, and
      // each row of J_b adds to it its entry a times the row from a on: no product matrix is
      // formed, and a zero entry (a log sd's column in another coordinate's row) adds nothing.
      // (At these 10-30 columns and few rows, Eigen's products spend more on setting up and
      // packing their operands than on the flops.)
      const int first = r.free.front().column, width = r.width;
      int i = 0;
      for (; i + 4 <= kept; i += 4) {  // four rows at a time: a quarter of the band's loads and stores
        const double* __restrict r0 = local_.row(i).data();
        const double* __restrict r1 = r0 + width;
        const double* __restrict r2 = r1 + width;
        const double* __restrict r3 = r2 + width;
        for (int a = 0; a < width; ++a) {
          const double v0 = r0[a], v1 = r1[a], v2 = r2[a], v3 = r3[a];
          if (v0 == 0.0 && v1 == 0.0 && v2 == 0.0 && v3 == 0.0) continue;
          double* __restrict target = normal_.column_segment(first + a, 0, width - a).data() - a;
          for (int b = a; b < width; ++b) target[b] += (v0 * r0[b] + v1 * r1[b]) + (v2 * r2[b] + v3 * r3[b]);
        }
      }
      for (; i < kept; ++i) {
        const double* __restrict row = local_.row(i).data();
        for (int a = 0; a < width; ++a) {
          const double v = row[a];
          if (v == 0.0) continue;
          double* __restrict target = normal_.column_segment(first + a, 0, width - a).data() - a;
          for (int b = a; b < width; ++b) target[b] += v * row[b];
        }
      }
      return true;
    }
    // Otherwise its lower half by a rank update, added block pair by block pair, each column of
    // a pair a segment of one column of the band.
    product_.setZero(r.width, r.width);
    product_.selfadjointView<Eigen::Lower>().rankUpdate(local_.transpose());
    for (const FreeBlock& low : r.free) {     // the columns
      for (const FreeBlock& high : r.free) {  // the rows, at or below them
        if (high.column < low.column) continue;
        add_block_pair(high, low);
      }
    }
    return true;
  }

  // Rows `high` by columns `low` of J_b^T J_b's lower half into the band (high's columns start
  // at or after low's, and two blocks never overlap); within one block, its lower half.
  void add_block_pair(const FreeBlock& high, const FreeBlock& low) {
    const bool same = high.column == low.column;
    for (int j = 0; j < low.size; ++j) {
      const int column = low.column + j;
      const int first = same ? j : 0;  // the block's own rows from its diagonal down
      const int length = high.size - first;
      normal_.column_segment(column, high.column + first - column, length) +=
          product_.col(low.local + j).segment(high.local + first, length);
    }
  }

  const Layout& layout_;
  Band normal_;
  Eigen::VectorXd gradient_;
  // Scratch of evaluate_residual, kept between calls.
  Eigen::VectorXd residual_, local_residual_, local_gradient_;
  std::vector<int> kept_rows_;
  std::vector<RowMatrix> jacobians_;
  std::vector<double*> pointers_;
  RowMatrix local_;  // rows contiguous, as the band's updates read them
  Eigen::MatrixXd product_;
};

// The steps of one solve on the problem at its blocks' values now.
void solve_steps(BandedProblem& banded, int accepted_steps, int extra_tries, double* radius, SolveTimes* times) {
  const auto start = Clock::now();
  ++times->solves;
  auto timed = [](double* total, auto&& work) {
    const auto t0 = Clock::now();
    auto result = work();
    *total += std::chrono::duration<double>(Clock::now() - t0).count();
    return result;
  };
  double cost = 0.0;
  if (banded.columns() == 0 || !timed(&times->jacobian_evaluation, [&] { return banded.evaluate(true, &cost); })) {
    times->total += seconds_since(start);
    return;
  }
  // Ceres' Jacobi scaling, fixed at the solve's first evaluation: J' = J S, S = 1 / (1 + |J_c|).
  const Eigen::VectorXd scale = (1.0 + banded.normal().diagonal().array().sqrt()).inverse().matrix();
  auto rescale = [&]() { banded.normal().scale(scale); };
  rescale();
  Eigen::VectorXd x = banded.values();
  TrustRegion region(*radius);
  int accepted = 0;
  for (int iteration = 1; iteration <= 2 * accepted_steps + extra_tries; ++iteration) {
    if (banded.gradient().lpNorm<Eigen::Infinity>() <= kGradientTolerance) break;
    const Eigen::VectorXd scaled_gradient = banded.gradient().cwiseProduct(scale);
    const Eigen::VectorXd damping =
        (banded.normal().diagonal().array().max(kMinDiagonal).min(kMaxDiagonal) / region.radius()).matrix();
    Eigen::VectorXd solution;
    const bool solved = timed(&times->linear_solver, [&] { return banded.normal().solve(damping, scaled_gradient, &solution); });
    ++times->iterations;
    // Step (scaled) = -solution; the model's cost change -(g'.step + step' N' step / 2).
    const Eigen::VectorXd step = -solution;
    const double model_change = solved ? -(scaled_gradient.dot(step) + 0.5 * step.dot(banded.normal().multiply(step))) : 0.0;
    const Eigen::VectorXd delta = solved ? Eigen::VectorXd(step.cwiseProduct(scale)) : Eigen::VectorXd::Zero(x.size());
    if (solved && delta.norm() <= kParameterTolerance * (x.norm() + kParameterTolerance)) break;
    double candidate = 0.0;
    bool finite = solved && model_change > 0.0;
    if (finite) {
      banded.set_values(x + delta);
      finite = timed(&times->residual_evaluation, [&] { return banded.evaluate(false, &candidate); });
    }
    if (finite && std::abs(cost - candidate) <= kFunctionTolerance * cost) {
      banded.set_values(x);  // Ceres' function tolerance: converged, the candidate not taken
      break;
    }
    const double quality = finite ? (cost - candidate) / model_change : 0.0;
    if (!(finite && quality > kMinRelativeDecrease)) {
      banded.set_values(x);
      region.rejected();
      if (region.radius() < kMinRadius) break;
      continue;
    }
    x += delta;
    region.accepted(quality);
    if (++accepted >= accepted_steps) break;
    if (!timed(&times->jacobian_evaluation, [&] { return banded.evaluate(true, &cost); })) break;
    rescale();
  }
  *radius = region.radius();
  times->total += seconds_since(start);
}

}  // namespace

struct BandedVariationalSolver::Problem {
  Layout layout;
};

std::unique_ptr<BandedVariationalSolver> BandedVariationalSolver::create(ceres::Problem* problem,
                                                                         const std::vector<double*>& order,
                                                                         int max_band) {
  Layout layout;
  if (!build_layout(problem, order, max_band, &layout)) return nullptr;
  std::unique_ptr<BandedVariationalSolver> solver(new BandedVariationalSolver);
  solver->problem_ = std::make_unique<Problem>(Problem{std::move(layout)});
  return solver;
}

BandedVariationalSolver::BandedVariationalSolver() = default;
BandedVariationalSolver::~BandedVariationalSolver() = default;

void BandedVariationalSolver::solve(int accepted_steps, int extra_tries, double* radius, SolveTimes* times) {
  // The band and its factor only for the solve: kept, they would hold a problem's J^T J twice
  // over between rounds for every sequence.
  BandedProblem banded(problem_->layout);
  solve_steps(banded, accepted_steps, extra_tries, radius, times);
}

bool solve_banded(ceres::Problem* problem, const std::vector<double*>& order, int max_band, int accepted_steps,
                  int extra_tries, double* radius, SolveTimes* times) {
  const auto start = Clock::now();
  const std::unique_ptr<BandedVariationalSolver> solver = BandedVariationalSolver::create(problem, order, max_band);
  if (!solver) return false;
  times->total += seconds_since(start);  // the layout's time, counted as Ceres counts its preprocessing
  solver->solve(accepted_steps, extra_tries, radius, times);
  return true;
}

}  // namespace switchdyn
