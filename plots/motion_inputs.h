#pragma once
// Reading what the other commands write, for the figures and the viewer: the state path of an
// `infer` output folder and the sample paths of a `generate` CSV.

#include <string>
#include <vector>

#include "datasets/sequence.h"

namespace switchdyn {

// DIR/NAME/states.csv of `switchdyn infer` (frame,state,p_state0..).
struct StatePath {
  std::string name;          // the sequence: the folder the file sits in
  std::vector<int> states;   // most likely state per frame
  RowMatrix probabilities;   // T x S
};
StatePath read_states_csv(const std::string& path);

// An infer output folder: DIR/NAME (holds states.csv) gives itself, DIR gives each NAME
// folder below it that holds states.csv, in name order. InputError when there is none.
std::vector<std::string> infer_folders(const std::string& path);

// A `generate` CSV: the data's columns, one row per step; an optional "sample" column tells
// sample paths apart (rows of one sample in step order) and an optional "state" column gives
// the state of each step; without one, the states come from X.states.csv beside X.csv (or
// X.sampleK.csv) when `generate` wrote one. "step" and "frame" columns are ignored.
struct GeneratedMotion {
  std::string name;                    // file stem
  std::vector<std::string> channels;   // the data columns
  std::vector<RowMatrix> samples;      // steps x channels, one per sample path
  std::vector<std::vector<int>> states;  // per sample; empty when the file has no state column
};
GeneratedMotion read_generated_csv(const std::string& path);

// Index of each name in columns; InputError naming `what` and the missing column otherwise.
std::vector<int> column_indices(const std::vector<std::string>& columns, const std::vector<std::string>& names,
                                const std::string& what);

}  // namespace switchdyn
