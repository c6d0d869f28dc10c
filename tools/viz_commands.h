#pragma once
// The visualisation subcommands: `plot` (PNG/SVG figures), `view` (a self-contained HTML
// skeleton viewer) and `export-bvh` (joint positions to a BVH file on the input skeleton).
// Like the other commands, each parses its own options and returns an exit code; errors
// propagate as exceptions to main.

#include <string>
#include <vector>

namespace switchdyn {

int run_plot(const std::vector<std::string>& args);
int run_view(const std::vector<std::string>& args);
int run_export_bvh(const std::vector<std::string>& args);

// Usage lines, for the tool's --help.
extern const char* const kPlotUsage;
extern const char* const kViewUsage;
extern const char* const kExportBvhUsage;

}  // namespace switchdyn
