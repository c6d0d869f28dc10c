#include "ceres_model/held_blocks_cost.h"

#include <algorithm>

namespace switchdyn {

HeldBlocksCost::HeldBlocksCost(const CostTerm& term, const std::vector<const double*>& held,
                               std::vector<double*>* free_blocks)
    : cost_(term.cost) {
  free_blocks->clear();
  std::vector<int32_t>& sizes = *mutable_parameter_block_sizes();
  for (size_t j = 0; j < term.blocks.size(); ++j) {
    const bool is_held = std::find(held.begin(), held.end(), term.blocks[j]) != held.end();
    blocks_.push_back(is_held ? term.blocks[j] : nullptr);
    free_index_.push_back(is_held ? -1 : static_cast<int>(free_blocks->size()));
    if (!is_held) {
      free_blocks->push_back(term.blocks[j]);
      sizes.push_back(term.cost->parameter_block_sizes()[j]);
    }
  }
  set_num_residuals(term.cost->num_residuals());
}

bool HeldBlocksCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  // Per-thread scratch (Ceres evaluates from several threads): overwritten before it is read.
  thread_local std::vector<const double*> all_parameters;
  thread_local std::vector<double*> all_jacobians;
  all_parameters.resize(blocks_.size());
  all_jacobians.assign(blocks_.size(), nullptr);
  for (size_t j = 0; j < blocks_.size(); ++j) {
    const int free = free_index_[j];
    all_parameters[j] = free < 0 ? blocks_[j] : parameters[free];
    if (jacobians && free >= 0) all_jacobians[j] = jacobians[free];
  }
  return cost_->Evaluate(all_parameters.data(), residuals, jacobians ? all_jacobians.data() : nullptr);
}

CostTerm hold_blocks(const CostTerm& term, const std::vector<const double*>& held) {
  const bool any = std::any_of(term.blocks.begin(), term.blocks.end(), [&](double* block) {
    return std::find(held.begin(), held.end(), block) != held.end();
  });
  if (!any) return term;
  CostTerm out;
  out.cost = new HeldBlocksCost(term, held, &out.blocks);
  return out;
}

}  // namespace switchdyn
