#pragma once
// The ELBO's three terms, as fits report them per round (FitReport, FitOptions::on_round);
// evaluate_elbo (elbo.h) computes them.

#include <string>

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

}  // namespace switchdyn
