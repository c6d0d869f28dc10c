#pragma once
// The ELBO and its three terms, evaluated directly (not through Ceres) for reporting and for
// the convergence rule. The expectation over z_t in the reconstruction is exact; the KL terms
// use the latent samples given (eps = 0 gives their value at the posterior means).

#include "ceres_model/parameters.h"
#include "solvers/variational/elbo_terms.h"

namespace switchdyn {

ElboTerms evaluate_elbo(const GenerativeParams& params, const RowMatrix& data, const VariationalParams& posterior,
                        const RowMatrix& latent_samples, int first = 0, int end = -1);

}  // namespace switchdyn
