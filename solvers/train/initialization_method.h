#pragma once
// How a fit starts (FitOptions::initialization, fit --init); initialize.h describes and
// implements both methods.

#include <string>

namespace switchdyn {

enum class InitializationMethod {
  kPca,     // PCA emission, clustered latent increments, hard EM over per-state regressions
  kRandom,  // random emission and per-frame random states
};
std::string to_string(InitializationMethod method);
InitializationMethod parse_initialization_method(const std::string& text);  // "pca" or "random"

}  // namespace switchdyn
