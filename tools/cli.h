#pragma once
// The CLI's subcommands behind one call: what main runs after --help, and what the
// whole-pipeline fuzz target and property test (fuzz/pipeline_check.h) run in-process.

#include <string>
#include <vector>

namespace switchdyn {

// Runs `switchdyn COMMAND ARGS...` and reports an error once on stderr ("switchdyn COMMAND:
// ..."). Returns the exit code: 0, 2 for bad usage or input, 1 for failures at run time.
int run_command(const std::string& command, const std::vector<std::string>& args);

}  // namespace switchdyn
