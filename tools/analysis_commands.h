#pragma once
// Commands that use a fitted model on data: segment, generate, forecast, impute.

#include <string>
#include <vector>

namespace switchdyn {

int run_segment(const std::vector<std::string>& args);
int run_generate(const std::vector<std::string>& args);
int run_forecast(const std::vector<std::string>& args);
int run_impute(const std::vector<std::string>& args);

}  // namespace switchdyn
