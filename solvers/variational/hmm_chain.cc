#include "solvers/variational/hmm_chain.h"

#include <cmath>

namespace switchdyn {
namespace {

// exp(log_evidence) per frame relative to the frame's largest entry, and those maxima.
RowMatrix relative_evidence(const RowMatrix& log_evidence, Eigen::VectorXd* frame_max) {
  *frame_max = log_evidence.rowwise().maxCoeff();
  return (log_evidence.colwise() - *frame_max).array().exp().matrix();
}

}  // namespace

ChainExpectations forward_backward(const MarkovChain& chain, const RowMatrix& log_evidence) {
  const long frames = log_evidence.rows();
  const int s = chain.num_states();
  const Eigen::MatrixXd transition = chain.log_transition.array().exp().matrix();
  Eigen::VectorXd frame_max;
  const RowMatrix evidence = relative_evidence(log_evidence, &frame_max);
  // Each frame's products go into buffers allocated once (a temporary per frame and message
  // was most of this function's time on long sequences); the arithmetic is the same.
  // alpha_t(j) ∝ p(s_t = j, x_{0:t}), rows normalised; scale(t) is the normaliser c_t.
  RowMatrix alpha(frames, s);
  Eigen::VectorXd scale(frames);
  Eigen::RowVectorXd a = chain.log_initial.array().exp().transpose() * evidence.row(0).array();
  for (long t = 0; t < frames; ++t) {
    if (t > 0) {
      a.noalias() = alpha.row(t - 1) * transition;
      a.array() *= evidence.row(t).array();
    }
    scale(t) = a.sum();
    alpha.row(t) = a / scale(t);
  }
  // beta_t(i) ∝ p(x_{t+1:T-1} | s_t = i), scaled by the same c_{t+1} so alpha_t beta_t is the marginal.
  ChainExpectations out;
  out.transition_counts = Eigen::MatrixXd::Zero(s, s);
  out.state_prob.resize(frames, s);
  Eigen::RowVectorXd beta = Eigen::RowVectorXd::Ones(s), weighted(s);
  Eigen::VectorXd next(s);
  out.state_prob.row(frames - 1) = alpha.row(frames - 1);
  for (long t = frames - 1; t > 0; --t) {
    weighted = evidence.row(t).cwiseProduct(beta) / scale(t);
    // xi_t(i, j) = alpha_{t-1}(i) P(i, j) e_t(j) beta_t(j) / c_t  (Rabiner eq. 37, scaled)
    for (int j = 0; j < s; ++j) {
      for (int i = 0; i < s; ++i) out.transition_counts(i, j) += (alpha(t - 1, i) * weighted(j)) * transition(i, j);
    }
    next.noalias() = transition * weighted.transpose();
    beta = next.transpose();
    out.state_prob.row(t - 1) = alpha.row(t - 1).cwiseProduct(beta);
  }
  out.log_likelihood = scale.array().log().sum() + frame_max.sum();
  return out;
}

std::vector<int> viterbi_path(const MarkovChain& chain, const RowMatrix& log_evidence) {
  const long frames = log_evidence.rows();
  const int s = chain.num_states();
  // score(t, j): best log probability of a path ending in j at t; from(t, j): its state at t-1.
  RowMatrix score(frames, s);
  Eigen::MatrixXi from(frames, s);
  score.row(0) = chain.log_initial.transpose() + log_evidence.row(0);
  for (long t = 1; t < frames; ++t) {
    for (int j = 0; j < s; ++j) {
      Eigen::Index best;
      score(t, j) = (score.row(t - 1).transpose() + chain.log_transition.col(j)).maxCoeff(&best) + log_evidence(t, j);
      from(t, j) = static_cast<int>(best);
    }
  }
  std::vector<int> path(frames);
  Eigen::Index last;
  score.row(frames - 1).maxCoeff(&last);
  path[frames - 1] = static_cast<int>(last);
  for (long t = frames - 1; t > 0; --t) path[t - 1] = from(t, path[t]);
  return path;
}

}  // namespace switchdyn
