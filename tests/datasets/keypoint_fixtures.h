#pragma once
// Keypoint-tracker files written from known arrays, for the readers' tests and the fuzz target:
// DeepLabCut and anipose CSV text, and (with HDF5) SLEAP analysis files and DeepLabCut's pandas
// tables written through the HDF5 C API in the layout each tool documents.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#ifdef SWITCHDYN_HAVE_HDF5
#include <hdf5.h>
#endif

namespace switchdyn {
namespace fixtures {

// A number as the CSV writers of pandas write it; NaN as an empty cell.
inline std::string cell(double v) {
  if (std::isnan(v)) return "";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

// One DeepLabCut column: individual ("" for single-animal files), body part, coordinate.
struct Column {
  std::string individual, part, coord;
};

// DeepLabCut CSV: scorer, [individuals,] bodyparts, coords rows, then one row per frame led by
// its index; values[t][c] is column c of frame t.
inline std::string deeplabcut_csv(const std::vector<Column>& columns, const std::vector<std::vector<double>>& values) {
  const bool multi = !columns.empty() && !columns.front().individual.empty();
  std::string text = "scorer";
  for (size_t c = 0; c < columns.size(); ++c) text += ",DLC_resnet50_fixtureJan1shuffle1_1000";
  if (multi) {
    text += "\nindividuals";
    for (const Column& c : columns) text += "," + c.individual;
  }
  text += "\nbodyparts";
  for (const Column& c : columns) text += "," + c.part;
  text += "\ncoords";
  for (const Column& c : columns) text += "," + c.coord;
  text += "\n";
  for (size_t t = 0; t < values.size(); ++t) {
    text += std::to_string(t);
    for (double v : values[t]) text += "," + cell(v);
    text += "\n";
  }
  return text;
}

// The protocol-0 pickle PyTables stores a list of column tuples in (as pandas 1.5 writes
// values_block_0_kind): strings memoised on first use and fetched with GET after.
inline std::string pickled_columns(const std::vector<std::vector<std::string>>& tuples) {
  std::string out = "(lp0\n";
  std::map<std::string, int> memo;
  int next = 1;
  for (const std::vector<std::string>& tuple : tuples) {
    out += "(";
    for (const std::string& name : tuple) {
      const auto it = memo.find(name);
      if (it != memo.end()) {
        out += "g" + std::to_string(it->second) + "\n";
      } else {
        memo[name] = next;
        out += "V" + name + "\np" + std::to_string(next++) + "\n";
      }
    }
    out += "tp" + std::to_string(next++) + "\na";
  }
  return out + ".";
}

#ifdef SWITCHDYN_HAVE_HDF5

inline void write_numbers(hid_t where, const std::string& name, const std::vector<hsize_t>& dims, const std::vector<double>& values,
                          hid_t file_type = H5T_IEEE_F64LE) {
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t dataset = H5Dcreate2(where, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (!values.empty()) H5Dwrite(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
  H5Dclose(dataset);
  H5Sclose(space);
}

// Fixed-length byte strings, as h5py writes a numpy 'S' array (SLEAP's node_names).
inline void write_strings(hid_t where, const std::string& name, const std::vector<std::string>& strings) {
  size_t size = 1;
  for (const std::string& s : strings) size = std::max(size, s.size());
  std::vector<char> raw(strings.size() * size, '\0');
  for (size_t i = 0; i < strings.size(); ++i) std::copy(strings[i].begin(), strings[i].end(), raw.begin() + static_cast<long>(i * size));
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, size);
  H5Tset_strpad(type, H5T_STR_NULLPAD);
  const hsize_t n = strings.size();
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  const hid_t dataset = H5Dcreate2(where, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (n) H5Dwrite(dataset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data());
  H5Dclose(dataset);
  H5Sclose(space);
  H5Tclose(type);
}

// A scalar fixed-length string attribute, as PyTables writes its attributes.
inline void write_string_attribute(hid_t object, const std::string& name, const std::string& value) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, std::max<size_t>(value.size(), 1));
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t attribute = H5Acreate2(object, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
  std::string padded = value;
  padded.resize(std::max<size_t>(value.size(), 1), '\0');
  H5Awrite(attribute, type, padded.data());
  H5Aclose(attribute);
  H5Sclose(space);
  H5Tclose(type);
}

// A SLEAP analysis file from tracks[tr][t][n] = {x, y} and scores[tr][t][n], stored as SLEAP
// stores them (column-major: tracks (tracks, 2, nodes, frames), ...). Datasets named in `skip`
// are left out; `occupancy` (frames x tracks, 0/1) is written when not empty.
struct SleapArrays {
  std::vector<std::string> nodes, track_names;
  std::vector<std::vector<std::vector<std::array<double, 2>>>> xy;  // [track][frame][node]
  std::vector<std::vector<std::vector<double>>> scores;             // [track][frame][node]
  std::vector<std::vector<int>> occupancy;                          // [frame][track]
};

inline void write_sleap(const std::string& path, const SleapArrays& a, const std::vector<std::string>& skip = {}) {
  const auto skipped = [&](const std::string& name) { return std::find(skip.begin(), skip.end(), name) != skip.end(); };
  const hsize_t tracks = a.xy.size(), frames = a.xy[0].size(), nodes = a.xy[0][0].size();
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  std::vector<double> xy(tracks * 2 * nodes * frames), scores(tracks * nodes * frames), occupancy;
  for (hsize_t tr = 0; tr < tracks; ++tr) {
    for (hsize_t t = 0; t < frames; ++t) {
      for (hsize_t n = 0; n < nodes; ++n) {
        for (hsize_t c = 0; c < 2; ++c) xy[((tr * 2 + c) * nodes + n) * frames + t] = a.xy[tr][t][n][c];
        scores[(tr * nodes + n) * frames + t] = a.scores[tr][t][n];
      }
    }
  }
  if (!skipped("tracks")) write_numbers(file, "tracks", {tracks, 2, nodes, frames}, xy, H5T_IEEE_F32LE);
  if (!skipped("point_scores")) write_numbers(file, "point_scores", {tracks, nodes, frames}, scores);
  if (!skipped("node_names")) write_strings(file, "node_names", a.nodes);
  if (!skipped("track_names")) write_strings(file, "track_names", a.track_names);
  if (!a.occupancy.empty() && !skipped("track_occupancy")) {
    for (const auto& row : a.occupancy) occupancy.insert(occupancy.end(), row.begin(), row.end());
    write_numbers(file, "track_occupancy", {frames, tracks}, occupancy, H5T_STD_U8LE);
  }
  H5Fclose(file);
}

// DeepLabCut's .h5: pandas' "table" format under the key df_with_missing, as PyTables writes it
// (a compound dataset of index and values_block_0, the column names pickled in an attribute).
inline void write_deeplabcut_table(const std::string& path, const std::vector<Column>& columns,
                                   const std::vector<std::vector<double>>& values, const std::string& kind_override = "") {
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  const hid_t group = H5Gcreate2(file, "df_with_missing", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  write_string_attribute(group, "pandas_type", "frame_table");
  const hsize_t width = columns.size();
  const hid_t row = H5Tarray_create2(H5T_IEEE_F64LE, 1, &width);
  const size_t record = 8 + 8 * width;
  const hid_t type = H5Tcreate(H5T_COMPOUND, record);
  H5Tinsert(type, "index", 0, H5T_STD_I64LE);
  H5Tinsert(type, "values_block_0", 8, row);
  std::vector<unsigned char> raw(values.size() * record);
  for (size_t t = 0; t < values.size(); ++t) {
    const long long index = static_cast<long long>(t);
    std::memcpy(raw.data() + t * record, &index, 8);
    std::memcpy(raw.data() + t * record + 8, values[t].data(), 8 * width);
  }
  const hsize_t n = values.size();
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  const hid_t dataset = H5Dcreate2(group, "table", type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (n) H5Dwrite(dataset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data());
  std::vector<std::vector<std::string>> tuples;
  for (const Column& c : columns) {
    tuples.push_back(c.individual.empty() ? std::vector<std::string>{"DLC_resnet50", c.part, c.coord}
                                          : std::vector<std::string>{"DLC_dlcrnetms5", c.individual, c.part, c.coord});
  }
  write_string_attribute(dataset, "values_block_0_kind", kind_override.empty() ? pickled_columns(tuples) : kind_override);
  H5Dclose(dataset);
  H5Sclose(space);
  H5Tclose(type);
  H5Tclose(row);
  H5Gclose(group);
  H5Fclose(file);
}

#endif

}  // namespace fixtures
}  // namespace switchdyn
