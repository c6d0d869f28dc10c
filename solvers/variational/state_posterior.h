#pragma once
// Closed-form discrete posterior (eq. 7) and the switching probabilities it is built from.

#include <Eigen/Core>

#include "ceres_model/parameters.h"
#include "solvers/variational/state_posterior_family.h"

namespace switchdyn {

// Row s' holds p(s_t = . | s_{t-1} = s', z_{t-1} = z_prev) (eq. 2, or softmax(c_{s'}) when
// non-recurrent).
Eigen::MatrixXd switch_probabilities(const GenerativeParams& params, const double* z_prev);

// log N(z; mean_s, sd_s^2) of the transition of state s, given the lagged latents.
double transition_log_density(const GenerativeParams& params, int state, const double* z, const double* const* lagged);

// E_{z ~ N(mean_z, e^{2 log_sd_z})} log N(z; mean_s, sd_s^2): the density of the mean less
// 0.5 sum_i e^{2 log_sd_z,i} / sd_s,i^2 (log_sd_z null: the density at mean_z).
double expected_transition_log_density(const GenerativeParams& params, int state, const double* mean_z,
                                       const double* log_sd_z, const double* const* lagged);

// Latent samples z~_t = m_t + e^{ls_t} eps_t for every frame (eps = 0 gives the means).
RowMatrix sample_latents(const VariationalParams& posterior, const RowMatrix& noise);

// eq. 7, a forward sweep over frames [first, end):
//   q(s_t) ∝ [sum_{s'} q(s_{t-1} = s') p(s_t | s', z~_{t-1})] * exp E_{q(z_t)} log N(z_t; mu_{s_t}(z~_{t-lags}), sd_{s_t}^2)
// The paper evaluates the density at the sample z~_t; its expectation under q(z_t), in closed
// form, is the term of the ELBO that q(s_t) weighs (the Gaussian KL), and has no noise of its
// own. At a single sample, a state whose transition sd is below the posterior's own sd could
// win a frame by the density of the mean and then cost the ELBO e^{2 ls} / sd^2 there.
// with q(s_0) ∝ softmax(pi) and the latent factor left out for t < max(lags), where the latent
// prior does not depend on the state. Everything in log space, normalised by log-sum-exp.
void update_state_posteriors(const GenerativeParams& params, const RowMatrix& latents, VariationalParams* posterior,
                             int first = 0, int end = -1);

// kChain over frames [first, end): with the factors of eq. 7, phi_t(s) = exp E_{q(z_t)} log
// N(z_t; mu_s, sd_s^2) (1 for t < max(lags)) and P_t(s', s) = p(s_t = s | s', z~_{t-1}),
// a backward pass b_{t-1}(s') = sum_s P_t(s', s) phi_t(s) b_t(s) (b_{end-1} = 1) gives
//   q(s_t = s | s_{t-1} = s') ∝ P_t(s', s) phi_t(s) b_t(s)     (posterior->state_transition)
// and the marginals roll forward from q(s_0) ∝ softmax(pi) phi_0 b_0, or from the held
// q(s_{first-1}) when first > 0. Frames at or after `end` are not read. Calls
// prepare_state_transition.
void update_state_chain(const GenerativeParams& params, const RowMatrix& latents, VariationalParams* posterior,
                        int first = 0, int end = -1);

// Allocates state_transition (T x S^2) with q(s_t | s_{t-1}) = q(s_t) unless it has that
// shape: before the cost terms that read it take pointers into it.
void prepare_state_transition(VariationalParams* posterior);

// One of the two above.
void update_state_posteriors(StatePosterior family, const GenerativeParams& params, const RowMatrix& latents,
                             VariationalParams* posterior, int first = 0, int end = -1);

}  // namespace switchdyn
