#pragma once
// CSV sequences: a header row of column names, one row per frame; an empty cell, "NaN" or
// "nan" is a missing value. Errors name the file, the line and the column.

#include <string>
#include <vector>

#include "datasets/sequence.h"

namespace switchdyn {

// Reads one CSV file; the sequence is named by the file stem.
Sequence read_csv_sequence(const std::string& path);

// Writes values with the given header (NaN written as an empty cell; an infinite value is a
// std::runtime_error, so that no non-finite number reaches a file), atomically: the file
// appears complete under its name or not at all.
void write_csv(const std::string& path, const std::vector<std::string>& header, const RowMatrix& values);

// Expands PATHs: a file is taken as it is, a folder gives its *.csv files in name order.
std::vector<std::string> expand_data_paths(const std::vector<std::string>& paths);

// Writes text to path through a temporary file in the same folder (".NAME.tmpPID") and a rename,
// so that path always holds the old complete file or the new one; temporaries that a killed
// process left beside path are removed first.
void write_file_atomically(const std::string& path, const std::string& contents);

}  // namespace switchdyn
