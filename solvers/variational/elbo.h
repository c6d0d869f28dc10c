#pragma once
// The ELBO and its three terms, evaluated directly (not through Ceres) for reporting and for
// the convergence rule. The expectation over z_t in the reconstruction is exact; the KL terms
// use the latent samples given (eps = 0 gives their value at the posterior means).

#include <string>

#include "ceres_model/parameters.h"

namespace switchdyn {

struct ElboTerms {
  double reconstruction = 0.0;  // E_q[log p(x | z)] over observed entries, in nats
  double categorical_kl = 0.0;
  double gaussian_kl = 0.0;
  long observed = 0;            // number of observed entries

  double elbo() const { return reconstruction - categorical_kl - gaussian_kl; }
  double elbo_per_entry() const { return observed ? elbo() / observed : 0.0; }
  ElboTerms& operator+=(const ElboTerms& other);
  std::string brief() const;
};

ElboTerms evaluate_elbo(const GenerativeParams& params, const RowMatrix& data, const VariationalParams& posterior,
                        const RowMatrix& latent_samples, int first = 0, int end = -1);

}  // namespace switchdyn
