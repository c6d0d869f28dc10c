#include "ceres_model/stacked_cost.h"

#include <algorithm>

namespace switchdyn {

StackedCost::StackedCost(const std::vector<CostTerm>& parts, std::vector<double*>* union_blocks) {
  union_blocks->clear();
  std::vector<int32_t>& sizes = *mutable_parameter_block_sizes();
  int rows = 0;
  for (const CostTerm& part : parts) {
    parts_.emplace_back(part.cost);
    row_of_.push_back(rows);
    rows += part.cost->num_residuals();
    std::vector<int>& index = block_of_.emplace_back();
    for (size_t j = 0; j < part.blocks.size(); ++j) {
      const auto found = std::find(union_blocks->begin(), union_blocks->end(), part.blocks[j]);
      index.push_back(static_cast<int>(found - union_blocks->begin()));
      if (found == union_blocks->end()) {
        union_blocks->push_back(part.blocks[j]);
        sizes.push_back(part.cost->parameter_block_sizes()[j]);
      }
    }
  }
  set_num_residuals(rows);
}

bool StackedCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const int rows = num_residuals();
  const std::vector<int32_t>& sizes = parameter_block_sizes();
  if (jacobians) {
    for (size_t b = 0; b < sizes.size(); ++b) {
      if (jacobians[b]) std::fill(jacobians[b], jacobians[b] + rows * sizes[b], 0.0);
    }
  }
  // Each part writes its Jacobian straight into its rows of the union's blocks: row-major, its
  // rows [row_of_, row_of_ + part_rows) of a block are one contiguous run, which a cost function
  // fills whole (the rest of the block was zeroed above).
  thread_local std::vector<const double*> part_parameters;
  thread_local std::vector<double*> part_jacobians;
  for (size_t i = 0; i < parts_.size(); ++i) {
    const ceres::CostFunction& part = *parts_[i];
    const std::vector<int>& index = block_of_[i];
    part_parameters.resize(index.size());
    part_jacobians.assign(index.size(), nullptr);
    for (size_t j = 0; j < index.size(); ++j) {
      part_parameters[j] = parameters[index[j]];
      if (jacobians && jacobians[index[j]]) part_jacobians[j] = jacobians[index[j]] + static_cast<size_t>(row_of_[i]) * sizes[index[j]];
    }
    if (!part.Evaluate(part_parameters.data(), residuals + row_of_[i], jacobians ? part_jacobians.data() : nullptr)) {
      return false;
    }
  }
  return true;
}

CostTerm stack_terms(const std::vector<CostTerm>& terms) {
  if (terms.size() == 1) return terms.front();
  CostTerm out;
  out.cost = new StackedCost(terms, &out.blocks);
  return out;
}

}  // namespace switchdyn
