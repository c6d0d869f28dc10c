#pragma once
// Options shared by every command that reads motion data: which files, how to read them
// (--skeleton for AMC), how to preprocess them, and --hide for imputation experiments.

#include <set>
#include <string>
#include <vector>

#include "datasets/hide.h"
#include "datasets/motion_file.h"
#include "tools/arguments.h"

namespace switchdyn {

// The option names, to merge into a command's accepted options.
const std::set<std::string>& data_valued_options();
const std::set<std::string>& data_flag_options();
// A command's own options with the data options added.
std::set<std::string> with_data_options(std::set<std::string> own);
std::set<std::string> with_data_flags(std::set<std::string> own);
extern const char* const kDataOptionsUsage;

struct LoadedData {
  std::vector<Sequence> sequences;     // as the model sees them (hidden entries already NaN)
  std::vector<Sequence> originals;     // before hiding (same as sequences without --hide)
  std::vector<HiddenMask> hidden;      // per sequence; empty without --hide
};

// Reads --data PATH... with the shared options; prints what preprocessing did to stderr.
// default_fps: the frame rate to resample to when --fps is not given (0 = the reader default).
LoadedData load_data(const Arguments& args, double default_fps = 0.0);

// Commands that write DIR/NAME/ per sequence: InputError when two sequences share a name.
void require_distinct_names(const LoadedData& data);

// --hide applied to one sequence (index offsets the seed, so sequences get different gaps).
HiddenSequence hide_with_options(const Arguments& args, const Sequence& sequence, uint64_t index);

// The preprocessing options alone (for convert).
LoadOptions load_options_from(const Arguments& args, double default_fps = 0.0);

}  // namespace switchdyn
