#include "tools/cli.h"

#include <cstdio>
#include <exception>
#include <string>

#include "datasets/errors.h"
#include "solvers/runtime/distributed.h"
#include "tools/analysis_commands.h"
#include "tools/arguments.h"
#include "tools/commands.h"
#include "tools/experiment_command.h"
#include "tools/selection_commands.h"
#include "tools/viz_commands.h"

namespace switchdyn {
namespace {

int dispatch(const std::string& command, const std::vector<std::string>& args) {
  if (command == "fit") return run_fit(args);
  if (command == "infer") return run_infer(args);
  if (command == "demo") return run_demo(args);
  if (command == "convert") return run_convert(args);
  if (command == "segment") return run_segment(args);
  if (command == "generate") return run_generate(args);
  if (command == "forecast") return run_forecast(args);
  if (command == "impute") return run_impute(args);
  if (command == "experiment") return run_experiment(args);
  if (command == "select") return run_select(args);
  if (command == "compare-states") return run_compare_states(args);
  if (command == "plot") return run_plot(args);
  if (command == "view") return run_view(args);
  if (command == "export-bvh") return run_export_bvh(args);
  std::fprintf(stderr,
               "switchdyn: unknown command '%s' (commands: fit, infer, segment, generate, forecast, impute, select, "
               "compare-states, experiment, convert, demo, plot, view, export-bvh; see --help)\n",
               command.c_str());
  return 2;
}

}  // namespace

namespace {
const ProcessGroup* g_processes = nullptr;
}  // namespace

void set_process_group(const ProcessGroup* group) { g_processes = group; }
const ProcessGroup* process_group() { return g_processes; }

int run_command(const std::string& command, const std::vector<std::string>& args) {
  const bool shared = g_processes && g_processes->size() > 1;
  const std::string who =
      shared ? command + " (rank " + std::to_string(g_processes->rank()) + " of " + std::to_string(g_processes->size()) + ")"
             : command;
  auto fail = [&](const char* what, const char* message, int code) {
    std::fprintf(stderr, "switchdyn %s: %s%s\n", who.c_str(), what, message);
    if (shared) g_processes->abort(code);
    return code;
  };
  try {
    return dispatch(command, args);
  } catch (const UsageError& e) {
    return fail("", e.what(), 2);
  } catch (const InputError& e) {
    return fail("", e.what(), 2);
  } catch (const std::exception& e) {
    return fail("error: ", e.what(), 1);
  }
}

}  // namespace switchdyn
