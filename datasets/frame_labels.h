#pragma once
// Per-frame behaviour labels, read from a one-column CSV: a header row (any name) and one row per
// frame holding an integer or a name ("walk"). An empty row is an unlabelled frame. Labels are
// mapped to ids 0, 1, ... in the order they are first seen, across every file read with the same
// LabelSet, so "walk" is one id in every sequence; an integer label is named by its value
// ("07" and "7" are the same label, named "7").
// (plot --labels reads other layouts, frame/segment tables, with plots/labels.h.)

#include <string>
#include <vector>

namespace switchdyn {

// The id of a frame that carries no label; such frames are left out of every score.
constexpr int kUnlabelled = -1;

// Label names shared by several files: names[id] is the name of label id.
struct LabelSet {
  std::vector<std::string> names;

  // The id of `name`, added at the end when it is new.
  int id_of(const std::string& name);
  int size() const { return static_cast<int>(names.size()); }
};

// One file's labels, one id per frame (kUnlabelled for an empty row), adding new names to
// `labels`. InputError naming the file (and line) when it cannot be read, has no header row or
// has a row of more than one column.
std::vector<int> read_label_column(const std::string& path, LabelSet* labels);

// InputError "PATH: N labels, but sequence NAME has M frames" when the counts differ.
void check_label_count(const std::string& path, const std::vector<int>& frame_labels,
                       const std::string& sequence_name, int num_frames);

}  // namespace switchdyn
