#include "solvers/train/transition_weight_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "solvers/train/levenberg_marquardt.h"

namespace switchdyn {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

using namespace levenberg_marquardt;

// The conjugate gradients of configure_generative_solver (round_solver.cc): at most 20
// iterations, ended early by the Nash-Sofer test on the quadratic model at Ceres' eta.
constexpr int kMaxLinearIterations = 20;
constexpr double kEta = 0.1;
constexpr int kResidualResetPeriod = 10;

// The least-squares problem 0.5 |r(w)|^2 over the weights: every frame's KL residuals, then the
// prior's. The Jacobian is used Jacobi-scaled, J' = J diag(scale), as Ceres scales it.
class WeightProblem {
 public:
  explicit WeightProblem(const TransitionWeightTerms& terms)
      : terms_(terms), rows_(terms.costs.empty() ? 0 : terms.costs.front()->num_residuals()),
        residuals_(static_cast<long>(terms.costs.size()) * rows_ + (terms.prior ? terms.size : 0)),
        jacobians_(terms.costs.size()), scale_(Eigen::VectorXd::Ones(terms.size)) {}

  int size() const { return terms_.size; }

  // The cost at the weights now; with the Jacobian, the point the next steps linearise at (its
  // residuals and every frame's factored Jacobian kept), without, a candidate's (the kept
  // point's residuals untouched). False where a residual is not finite.
  bool evaluate(bool with_jacobian, double* cost) {
    Eigen::VectorXd& out = with_jacobian ? residuals_ : candidate_;
    out.resize(residuals_.size());
    for (size_t t = 0; t < terms_.costs.size(); ++t) {
      double* r = out.data() + t * rows_;
      const bool ok = with_jacobian ? terms_.costs[t]->EvaluateWithFactoredWeights(terms_.blocks[t].data(), r, &jacobians_[t])
                                    : terms_.costs[t]->Evaluate(terms_.blocks[t].data(), r, nullptr);
      if (!ok) return false;
    }
    if (terms_.prior) {
      const double* weights = terms_.weights;
      terms_.prior->Evaluate(&weights, out.data() + terms_.costs.size() * rows_, nullptr);
    }
    if (!out.allFinite()) return false;
    *cost = 0.5 * out.squaredNorm();
    return true;
  }

  // The squared column norms of J' (the LM diagonal), after fixing the scale from J's own:
  // scale = 1 / (1 + |J_c|), Ceres' Jacobi scaling.
  Eigen::VectorXd fix_scale_and_diagonal() {
    Eigen::VectorXd norms = squared_column_norms();
    scale_ = (1.0 + norms.array().sqrt()).inverse().matrix();
    return norms.cwiseProduct(scale_.cwiseAbs2());
  }
  Eigen::VectorXd scaled_diagonal() const { return squared_column_norms().cwiseProduct(scale_.cwiseAbs2()); }

  // J'^T r at the point of the last evaluation with the Jacobian.
  Eigen::VectorXd scaled_gradient() const {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(size());
    for (size_t t = 0; t < jacobians_.size(); ++t) jacobians_[t].multiply_transpose(residuals_.data() + t * rows_, g.data());
    if (terms_.prior) g += terms_.prior->inverse_sd() * residuals_.tail(size());
    return g.cwiseProduct(scale_);
  }

  // J'^T J' v, frame by frame (each frame's J_t u then J_t^T of it, while its factors are in cache).
  Eigen::VectorXd normal_product(const Eigen::VectorXd& v) const {
    const Eigen::VectorXd u = v.cwiseProduct(scale_);
    Eigen::VectorXd out = Eigen::VectorXd::Zero(size());
    Eigen::VectorXd ju(rows_);
    for (const FactoredWeightJacobian& j : jacobians_) {
      ju.setZero();
      j.multiply(u.data(), ju.data());
      j.multiply_transpose(ju.data(), out.data());
    }
    if (terms_.prior) out += (terms_.prior->inverse_sd() * terms_.prior->inverse_sd()) * u;
    return out.cwiseProduct(scale_);
  }

  // r . (J' step) + 0.5 |J' step|^2: the change of the linear model's cost.
  double model_cost_change(const Eigen::VectorXd& step) const {
    const Eigen::VectorXd u = step.cwiseProduct(scale_);
    double linear = 0.0, quadratic = 0.0;
    Eigen::VectorXd ju(rows_);
    for (size_t t = 0; t < jacobians_.size(); ++t) {
      ju.setZero();
      jacobians_[t].multiply(u.data(), ju.data());
      linear += ju.dot(residuals_.segment(t * rows_, rows_));
      quadratic += ju.squaredNorm();
    }
    if (terms_.prior) {
      const Eigen::VectorXd ju_prior = terms_.prior->inverse_sd() * u;
      linear += ju_prior.dot(residuals_.tail(size()));
      quadratic += ju_prior.squaredNorm();
    }
    return linear + 0.5 * quadratic;
  }

  const Eigen::VectorXd& scale() const { return scale_; }

 private:
  Eigen::VectorXd squared_column_norms() const {
    Eigen::VectorXd norms = Eigen::VectorXd::Zero(size());
    for (const FactoredWeightJacobian& j : jacobians_) j.add_squared_column_norms(norms.data());
    if (terms_.prior) norms.array() += terms_.prior->inverse_sd() * terms_.prior->inverse_sd();
    return norms;
  }

  const TransitionWeightTerms& terms_;
  int rows_;
  Eigen::VectorXd residuals_, candidate_;
  std::vector<FactoredWeightJacobian> jacobians_;
  Eigen::VectorXd scale_;
};

// (J'^T J' + diag(damping)) x = b by conjugate gradients from x = 0, ended by the Nash-Sofer
// test on the quadratic model (what Ceres' CGNR does with the identity preconditioner).
Eigen::VectorXd solve_damped_normal_equations(const WeightProblem& problem, const Eigen::VectorXd& damping,
                                              const Eigen::VectorXd& b) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.size());
  if (b.squaredNorm() == 0.0) return x;
  auto apply = [&](const Eigen::VectorXd& v) -> Eigen::VectorXd { return problem.normal_product(v) + damping.cwiseProduct(v); };
  Eigen::VectorXd r = b, p;
  double last_rho = 0.0, q0 = 0.0;
  for (int i = 1; i <= kMaxLinearIterations; ++i) {
    const double rho = r.squaredNorm();
    if (i == 1) {
      p = r;
    } else {
      if (last_rho == 0.0 || !std::isfinite(last_rho)) break;
      p = r + (rho / last_rho) * p;
    }
    const Eigen::VectorXd q = apply(p);
    const double pq = p.dot(q);
    if (!(pq > 0.0) || !std::isfinite(pq)) break;
    const double alpha = rho / pq;
    x += alpha * p;
    if (i % kResidualResetPeriod == 0) {
      r = b - apply(x);
    } else {
      r -= alpha * q;
    }
    last_rho = rho;
    const double q1 = -x.dot(b + r);
    if (i * (q1 - q0) / q1 < kEta) break;
    q0 = q1;
  }
  return x;
}

}  // namespace

void solve_transition_weights(const TransitionWeightTerms& terms, int accepted_steps, int extra_tries, double* radius,
                              SolveTimes* times) {
  const auto start = Clock::now();
  ++times->solves;
  WeightProblem problem(terms);
  Eigen::Map<Eigen::VectorXd> weights(terms.weights, terms.size);
  double cost = 0.0;
  auto timed = [](double* total, auto&& work) {
    const auto t0 = Clock::now();
    auto result = work();
    *total += seconds_since(t0);
    return result;
  };
  if (!timed(&times->jacobian_evaluation, [&] { return problem.evaluate(true, &cost); })) {
    times->total += seconds_since(start);
    return;
  }
  Eigen::VectorXd diagonal = problem.fix_scale_and_diagonal();
  Eigen::VectorXd gradient = problem.scaled_gradient();
  TrustRegion region(*radius);
  int accepted = 0;
  for (int iteration = 1; iteration <= 2 * accepted_steps + extra_tries; ++iteration) {
    // Ceres' gradient test, on the unscaled gradient (no bounds: the projection is the step).
    if ((gradient.array() / problem.scale().array()).abs().maxCoeff() <= kGradientTolerance) break;
    const Eigen::VectorXd damping =
        (diagonal.array().max(kMinDiagonal).min(kMaxDiagonal) / region.radius()).matrix();
    const Eigen::VectorXd step = timed(&times->linear_solver, [&] {
      return Eigen::VectorXd(-solve_damped_normal_equations(problem, damping, gradient));
    });
    ++times->iterations;
    const double model_change = -problem.model_cost_change(step);
    const Eigen::VectorXd delta = step.cwiseProduct(problem.scale());
    if (delta.norm() <= kParameterTolerance * (weights.norm() + kParameterTolerance)) break;
    const Eigen::VectorXd before = weights;
    weights += delta;
    double candidate = 0.0;
    const bool finite = step.allFinite() && model_change > 0.0 &&
                        timed(&times->residual_evaluation, [&] { return problem.evaluate(false, &candidate); });
    if (finite && std::abs(cost - candidate) <= kFunctionTolerance * cost) {
      weights = before;  // Ceres' function tolerance: converged, the candidate not taken
      break;
    }
    const double quality = finite ? (cost - candidate) / model_change : 0.0;
    if (!(finite && quality > kMinRelativeDecrease)) {
      weights = before;
      region.rejected();
      if (region.radius() < kMinRadius) break;
      continue;
    }
    region.accepted(quality);
    if (++accepted >= accepted_steps) break;
    // The next step starts from the accepted weights: their Jacobian, scale kept (Ceres fixes
    // it at the solve's first evaluation).
    if (!timed(&times->jacobian_evaluation, [&] { return problem.evaluate(true, &cost); })) break;
    diagonal = problem.scaled_diagonal();
    gradient = problem.scaled_gradient();
  }
  *radius = region.radius();
  times->total += seconds_since(start);
}

}  // namespace switchdyn
