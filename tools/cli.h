#pragma once
// The CLI's subcommands behind one call: what main runs after --help, and what the
// whole-pipeline fuzz target and property test (fuzz/pipeline_check.h) run in-process.

#include <string>
#include <vector>

namespace switchdyn {

class ProcessGroup;  // solvers/runtime/distributed.h

// Runs `switchdyn COMMAND ARGS...` and reports an error once on stderr ("switchdyn COMMAND:
// ..."). Returns the exit code: 0, 2 for bad usage or input, 1 for failures at run time.
// Under MPI (group->size() > 1) the message names the rank, and a rank that fails ends every
// rank (ProcessGroup::abort), since the others may be waiting for it.
int run_command(const std::string& command, const std::vector<std::string>& args);

// The processes `switchdyn fit` is shared over (null, the default: this process alone); set by
// main under mpirun.
void set_process_group(const ProcessGroup* group);
const ProcessGroup* process_group();

}  // namespace switchdyn
