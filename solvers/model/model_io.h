#pragma once
// Model files: versioned, self-describing text (shapes, options, normalisation, provenance,
// every parameter block at full precision) ending in a checksum line. Loading checks the
// format version, the checksum and that every shape agrees with the declared configuration.

#include <string>

#include "solvers/model/model.h"

namespace switchdyn {

constexpr int kModelFormatVersion = 4;  // 2: carry_sd; 3: error_autocorrelation; 4: the state layer

std::string serialize_model(const Model& model);
Model deserialize_model(const std::string& text, const std::string& source_name);

void save_model(const Model& model, const std::string& path);  // atomic: temp file + rename
Model load_model(const std::string& path);

}  // namespace switchdyn
