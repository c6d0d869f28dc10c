#pragma once
// The subcommands of the switchdyn CLI. Each parses its own options and returns an exit code;
// errors propagate as exceptions to main, which reports them once.

#include <string>
#include <vector>

namespace switchdyn {

int run_fit(const std::vector<std::string>& args);
int run_infer(const std::vector<std::string>& args);
int run_convert(const std::vector<std::string>& args);
int run_demo(const std::vector<std::string>& args);

}  // namespace switchdyn
