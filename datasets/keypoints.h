#pragma once
// Keypoint-tracker outputs read directly: DeepLabCut (CSV with its three or four header rows,
// and its pandas HDF5 table), SLEAP analysis HDF5 and anipose 3-D CSV (docs/formats.md says what
// each reader takes from a file and what it leaves).
//
// Every body part becomes the columns "<part>_x", "<part>_y" (and "<part>_z" for 3-D data), the
// tracker's confidence never a channel: a point whose confidence is below min_confidence, or
// whose coordinates are not all finite, is NaN (missing) in every one of its coordinates. A file
// of several individuals (animals, tracks) gives one sequence per individual, named
// "<stem>_<individual>", or only the one that `individual` names. None of these formats stores the
// video's frame rate: frame_rate is 0 and the caller asks for --fps.

#include <functional>
#include <string>
#include <vector>

#include "datasets/sequence.h"

namespace switchdyn {

enum class KeypointFormat { kDeepLabCut, kAnipose, kSleap };

struct KeypointOptions {
  // Points below it are missing; negative: the format's default (default_min_confidence).
  double min_confidence = -1.0;
  // Individual (DeepLabCut "individuals", SLEAP track) to read; empty: every one.
  std::string individual;
};

// DeepLabCut 0.6 (its pcutoff: likelihood, 0..1); SLEAP 0 and anipose 0 (the tracker already
// left the points it did not find NaN; SLEAP's scores are not probabilities, anipose's
// triangulation already dropped 2-D points under its own score threshold).
double default_min_confidence(KeypointFormat format);
const char* keypoint_format_name(KeypointFormat format);

// Sniffing of a CSV's first lines: DeepLabCut when its first cell is "scorer" and the second
// row's is "bodyparts" or "individuals"; anipose when its header names a column "fnum" and some
// "<part>_x,_y,_z" with "<part>_score" or "<part>_error". Plain CSVs are neither.
bool looks_like_deeplabcut_csv(const std::string& text);
bool looks_like_anipose_csv(const std::string& text);

// Parsers of a CSV's text; `file` names it in errors ("FILE:LINE: ...") and names the sequences.
std::vector<Sequence> parse_deeplabcut_csv(const std::string& text, const std::string& file, const KeypointOptions& options);
std::vector<Sequence> parse_anipose_csv(const std::string& text, const std::string& file, const KeypointOptions& options);

// A .h5 file: a SLEAP analysis file (dataset "tracks") or a DeepLabCut pandas table. InputError
// for anything else, and for every .h5 file when this build has no HDF5 (hdf5_supported()).
// Calls are serialised (the serial libhdf5 is not thread-safe); HDF5's own error printing is
// off while a file is read.
std::vector<Sequence> read_keypoint_hdf5(const std::string& path, const KeypointOptions& options);
bool hdf5_supported();

// --- Shared by the readers. ------------------------------------------------------------------

// What a reader found, before masking: per individual its body parts, T x (P * dims)
// coordinates (part p's at columns dims*p .. dims*p + dims - 1) and T x P confidences, and
// per part whether the file scores it at all (DeepLabCut 3-D and labelled data do not).
struct KeypointTrack {
  std::string individual;  // "" when the file has no individuals
  std::vector<std::string> parts;
  std::vector<bool> scored;
  RowMatrix coordinates;
  RowMatrix confidence;
};

struct KeypointTable {
  KeypointFormat format = KeypointFormat::kDeepLabCut;
  std::string file;
  int dims = 2;
  std::vector<KeypointTrack> tracks;
};

// One value column of a DeepLabCut table: its individual ("" when none), body part and
// coordinate (x, y, z or likelihood).
struct DeepLabCutColumn {
  std::string individual, part, coord;
};
// Where column c's header (level 1 individuals, 2 bodyparts, 3 coords) is, for messages.
using ColumnPlace = std::function<std::string(size_t column, int level)>;

// DeepLabCut's columns and their values (rows x columns) as sequences, for either file form.
std::vector<Sequence> deeplabcut_sequences(const std::vector<DeepLabCutColumn>& columns, const RowMatrix& values, const std::string& file,
                                           const ColumnPlace& place, const KeypointOptions& options);

// The sequences of a table: masked by confidence, one per individual (or the one asked for).
std::vector<Sequence> keypoint_sequences(const KeypointTable& table, const KeypointOptions& options);

// A body part's name as a column stem: ',' and whitespace become '_'.
std::string column_stem(const std::string& name);

}  // namespace switchdyn
