// HDF5 keypoint files through the HDF5 C library: SLEAP analysis files and DeepLabCut's pandas
// tables. Built without HDF5 (SWITCHDYN_HAVE_HDF5 undefined), every .h5 file is an InputError
// that says so.
#include <filesystem>
#include <limits>

#include "datasets/errors.h"
#include "datasets/keypoints.h"
#include "datasets/pickle_columns.h"

#ifdef SWITCHDYN_HAVE_HDF5
#include <hdf5.h>

#include <cstring>
#include <map>
#include <mutex>
#endif

namespace switchdyn {

#ifndef SWITCHDYN_HAVE_HDF5

bool hdf5_supported() { return false; }

std::vector<Sequence> read_keypoint_hdf5(const std::string& path, const KeypointOptions&) {
  throw InputError(path + ": this switchdyn was built without HDF5 (Debian: libhdf5-dev), so it cannot read .h5 files; "
                          "export the tracker's CSV instead");
}

#else

bool hdf5_supported() { return true; }

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Values one dataset may hold: a day of 60 fps video of 4 animals with 50 points is 1e8.
constexpr hsize_t kMaxValues = hsize_t{1} << 28;

// An HDF5 identifier closed with its own function when it goes out of scope.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Handle(Handle&& other) noexcept : id_(other.id_), close_(other.close_) { other.id_ = -1; }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle& operator=(Handle&&) = delete;
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

// While a file is read, HDF5's own printing of its error stack is off (errors are reported
// here, once); the caller's setting comes back after.
class QuietErrors {
 public:
  QuietErrors() {
    H5Eget_auto2(H5E_DEFAULT, &function_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;
  ~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, function_, data_); }

 private:
  H5E_auto2_t function_ = nullptr;
  void* data_ = nullptr;
};

class File {
 public:
  explicit File(const std::string& path) : path_(path), file_(open(path), H5Fclose) {}
  hid_t id() const { return file_.get(); }
  const std::string& path() const { return path_; }

  [[noreturn]] void fail(const std::string& message) const { throw InputError(path_ + ": " + message); }

  bool has(hid_t where, const std::string& name) const {
    // H5Lexists of "a/b" needs "a" to exist: names here have no '/'.
    return name.find('/') == std::string::npos && H5Lexists(where, name.c_str(), H5P_DEFAULT) > 0;
  }

 private:
  static hid_t open(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw InputError(path + ": no such file");
    if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a folder, expected a file");
    if (H5Fis_hdf5(path.c_str()) <= 0) throw InputError(path + ": not an HDF5 file (no HDF5 signature)");
    const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (id < 0) throw InputError(path + ": the HDF5 library cannot open it (damaged or truncated?)");
    return id;
  }

  std::string path_;
  Handle file_;
};

std::string shape_text(const std::vector<hsize_t>& dims) {
  std::string s = "(";
  for (size_t k = 0; k < dims.size(); ++k) s += (k ? ", " : "") + std::to_string(dims[k]);
  return s + (dims.size() == 1 ? ",)" : ")");
}

std::vector<hsize_t> shape_of(const File& f, hid_t dataset, const std::string& name) {
  Handle space(H5Dget_space(dataset), H5Sclose);
  const int rank = space.valid() ? H5Sget_simple_extent_ndims(space.get()) : -1;
  if (rank < 0 || rank > 8) f.fail("dataset '" + name + "': cannot read its shape");
  std::vector<hsize_t> dims(static_cast<size_t>(rank));
  if (rank > 0) H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  hsize_t total = 1;
  for (hsize_t d : dims) {
    if (d != 0 && total > kMaxValues / d) f.fail("dataset '" + name + "' of shape " + shape_text(dims) + " is larger than this reader takes");
    total *= d;
  }
  return dims;
}

hsize_t count_of(const std::vector<hsize_t>& dims) {
  hsize_t n = 1;
  for (hsize_t d : dims) n *= d;
  return n;
}

Handle open_dataset(const File& f, hid_t where, const std::string& name) {
  if (!f.has(where, name)) f.fail("no dataset '" + name + "'");
  H5O_info_t info;
  if (H5Oget_info_by_name(where, name.c_str(), &info, H5P_DEFAULT) < 0 || info.type != H5O_TYPE_DATASET) {
    f.fail("'" + name + "' is not a dataset");
  }
  Handle dataset(H5Dopen2(where, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!dataset.valid()) f.fail("dataset '" + name + "' cannot be opened");
  return dataset;
}

// A numeric dataset's values as doubles, in the file's (row-major) order.
std::vector<double> read_numbers(const File& f, hid_t dataset, const std::string& name, hsize_t count) {
  Handle type(H5Dget_type(dataset), H5Tclose);
  const H5T_class_t kind = type.valid() ? H5Tget_class(type.get()) : H5T_NO_CLASS;
  std::vector<double> values(count);
  if (count == 0) return values;
  if (kind == H5T_FLOAT || kind == H5T_INTEGER) {
    if (H5Dread(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0) {
      f.fail("dataset '" + name + "': its values cannot be read (damaged?)");
    }
    return values;
  }
  if (kind == H5T_ENUM) {  // h5py's booleans: an enum over a signed or unsigned 8-bit integer
    Handle base(H5Tget_super(type.get()), H5Tclose);
    const size_t size = base.valid() ? H5Tget_size(base.get()) : 0;
    if (size == 0 || size > 8) f.fail("dataset '" + name + "': an enum of an unexpected size");
    Handle native(H5Tget_native_type(type.get(), H5T_DIR_ASCEND), H5Tclose);
    std::vector<unsigned char> raw(count * size);
    if (!native.valid() || H5Tget_size(native.get()) != size ||
        H5Dread(dataset, native.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()) < 0) {
      f.fail("dataset '" + name + "': its values cannot be read (damaged?)");
    }
    for (hsize_t i = 0; i < count; ++i) {
      long long v = 0;
      std::memcpy(&v, raw.data() + i * size, size);  // little-endian host; the value is 0 or 1
      values[i] = v != 0 ? 1.0 : 0.0;
    }
    return values;
  }
  f.fail("dataset '" + name + "': expected numbers, found another type");
}

// A string dataset (fixed or variable length) of shape (n,), or a string attribute.
std::vector<std::string> read_strings(const File& f, hid_t object, bool attribute, const std::string& name, hsize_t count) {
  Handle type(attribute ? H5Aget_type(object) : H5Dget_type(object), H5Tclose);
  if (!type.valid() || H5Tget_class(type.get()) != H5T_STRING) f.fail(name + ": expected strings, found another type");
  std::vector<std::string> out;
  if (count == 0) return out;
  const auto read = [&](hid_t memory, void* buffer) {
    return attribute ? H5Aread(object, memory, buffer) : H5Dread(object, memory, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer);
  };
  if (H5Tis_variable_str(type.get()) > 0) {
    Handle memory(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(memory.get(), H5T_VARIABLE);
    H5Tset_cset(memory.get(), H5Tget_cset(type.get()));
    std::vector<char*> pointers(count, nullptr);
    if (read(memory.get(), pointers.data()) < 0) f.fail(name + ": its strings cannot be read (damaged?)");
    for (char* p : pointers) out.emplace_back(p ? p : "");
    Handle space(attribute ? H5Aget_space(object) : H5Dget_space(object), H5Sclose);
    H5Dvlen_reclaim(memory.get(), space.get(), H5P_DEFAULT, pointers.data());
    return out;
  }
  const size_t size = H5Tget_size(type.get());
  if (size == 0 || size > (size_t{1} << 20)) f.fail(name + ": strings of an unexpected size");
  Handle memory(H5Tcopy(type.get()), H5Tclose);
  std::vector<char> raw(count * size);
  if (read(memory.get(), raw.data()) < 0) f.fail(name + ": its strings cannot be read (damaged?)");
  for (hsize_t i = 0; i < count; ++i) {
    std::string s(raw.data() + i * size, size);
    const size_t end = s.find('\0');
    if (end != std::string::npos) s.resize(end);
    while (!s.empty() && s.back() == ' ') s.pop_back();  // space-padded strings
    out.push_back(s);
  }
  return out;
}

std::vector<std::string> read_string_dataset(const File& f, hid_t where, const std::string& name) {
  Handle dataset = open_dataset(f, where, name);
  const std::vector<hsize_t> dims = shape_of(f, dataset.get(), name);
  if (dims.size() > 1) f.fail("dataset '" + name + "' has shape " + shape_text(dims) + ", expected a list of names");
  return read_strings(f, dataset.get(), false, "dataset '" + name + "'", count_of(dims));
}

// A scalar (or one-element) string attribute; "" when absent.
std::string string_attribute(const File& f, hid_t object, const std::string& name) {
  if (H5Aexists(object, name.c_str()) <= 0) return "";
  Handle attribute(H5Aopen(object, name.c_str(), H5P_DEFAULT), H5Aclose);
  if (!attribute.valid()) f.fail("attribute '" + name + "' cannot be opened");
  Handle space(H5Aget_space(attribute.get()), H5Sclose);
  const hssize_t count = space.valid() ? H5Sget_simple_extent_npoints(space.get()) : -1;
  if (count != 1) f.fail("attribute '" + name + "': expected one string");
  return read_strings(f, attribute.get(), true, "attribute '" + name + "'", 1).front();
}

// --- SLEAP analysis files. ------------------------------------------------------------------
// SLEAP writes its arrays column-major (for MATLAB): in the file "tracks" is
// (tracks, 2, nodes, frames), "point_scores" (tracks, nodes, frames), "track_occupancy"
// (frames, tracks).

std::vector<Sequence> read_sleap(const File& f, const KeypointOptions& options) {
  const hid_t root = f.id();
  Handle tracks = open_dataset(f, root, "tracks");
  const std::vector<hsize_t> dims = shape_of(f, tracks.get(), "tracks");
  if (dims.size() != 4 || dims[1] != 2 || dims[0] == 0 || dims[2] == 0 || dims[3] == 0) {
    f.fail("dataset 'tracks' has shape " + shape_text(dims) +
           ", expected (tracks, 2, nodes, frames) as SLEAP's analysis export writes it (at least one of each)");
  }
  const hsize_t num_tracks = dims[0], nodes = dims[2], frames = dims[3];
  const std::vector<double> xy = read_numbers(f, tracks.get(), "tracks", count_of(dims));
  const std::vector<std::string> node_names = read_string_dataset(f, root, "node_names");
  if (node_names.size() != nodes) {
    f.fail("dataset 'node_names' has " + std::to_string(node_names.size()) + " names, but 'tracks' has " + std::to_string(nodes) + " nodes");
  }
  std::vector<std::string> track_names;
  if (f.has(root, "track_names")) track_names = read_string_dataset(f, root, "track_names");
  if (!track_names.empty() && track_names.size() != num_tracks) {
    f.fail("dataset 'track_names' has " + std::to_string(track_names.size()) + " names, but 'tracks' has " + std::to_string(num_tracks) +
           " tracks");
  }
  std::vector<double> scores;
  if (f.has(root, "point_scores")) {
    Handle dataset = open_dataset(f, root, "point_scores");
    const std::vector<hsize_t> score_dims = shape_of(f, dataset.get(), "point_scores");
    if (score_dims != std::vector<hsize_t>{num_tracks, nodes, frames}) {
      f.fail("dataset 'point_scores' has shape " + shape_text(score_dims) + ", expected " + shape_text({num_tracks, nodes, frames}) +
             " to match 'tracks'");
    }
    scores = read_numbers(f, dataset.get(), "point_scores", count_of(score_dims));
  }
  std::vector<double> occupancy;
  bool occupancy_by_track = false;  // (tracks, frames) rather than SLEAP's (frames, tracks)
  if (f.has(root, "track_occupancy")) {
    Handle dataset = open_dataset(f, root, "track_occupancy");
    const std::vector<hsize_t> occupancy_dims = shape_of(f, dataset.get(), "track_occupancy");
    occupancy_by_track = occupancy_dims == std::vector<hsize_t>{num_tracks, frames} && num_tracks != frames;
    if (occupancy_dims != std::vector<hsize_t>{frames, num_tracks} && !occupancy_by_track) {
      f.fail("dataset 'track_occupancy' has shape " + shape_text(occupancy_dims) + ", expected " + shape_text({frames, num_tracks}) +
             " to match 'tracks'");
    }
    occupancy = read_numbers(f, dataset.get(), "track_occupancy", count_of(occupancy_dims));
  }
  KeypointTable table;
  table.format = KeypointFormat::kSleap;
  table.file = f.path();
  table.dims = 2;
  for (hsize_t tr = 0; tr < num_tracks; ++tr) {
    KeypointTrack track;
    if (!track_names.empty()) track.individual = track_names[tr];
    else if (num_tracks > 1) track.individual = "track_" + std::to_string(tr);
    track.parts = node_names;
    track.scored.assign(nodes, !scores.empty());
    track.coordinates.resize(static_cast<long>(frames), static_cast<long>(2 * nodes));
    track.confidence = RowMatrix::Constant(static_cast<long>(frames), static_cast<long>(nodes), kNaN);
    for (hsize_t t = 0; t < frames; ++t) {
      const double occupied = occupancy.empty() ? 1.0 : occupancy[occupancy_by_track ? tr * frames + t : t * num_tracks + tr];
      for (hsize_t n = 0; n < nodes; ++n) {
        for (hsize_t c = 0; c < 2; ++c) {
          const double v = xy[((tr * 2 + c) * nodes + n) * frames + t];
          track.coordinates(static_cast<long>(t), static_cast<long>(2 * n + c)) = occupied != 0 ? v : kNaN;
        }
        if (!scores.empty()) track.confidence(static_cast<long>(t), static_cast<long>(n)) = scores[(tr * nodes + n) * frames + t];
      }
    }
    table.tracks.push_back(std::move(track));
  }
  std::map<std::string, int> seen;
  for (const KeypointTrack& track : table.tracks) {
    if (seen[track.individual]++) f.fail("dataset 'track_names' names the track '" + track.individual + "' twice");
  }
  return keypoint_sequences(table, options);
}

// --- DeepLabCut's pandas tables. ------------------------------------------------------------

// The group pandas wrote the frame into: DeepLabCut's key "df_with_missing", else the one
// top-level group with a pandas_type attribute.
std::string pandas_group(const File& f) {
  if (f.has(f.id(), "df_with_missing")) return "df_with_missing";
  std::vector<std::string> groups;
  H5Literate(
      f.id(), H5_INDEX_NAME, H5_ITER_INC, nullptr,
      [](hid_t where, const char* name, const H5L_info_t*, void* data) -> herr_t {
        H5O_info_t info;
        if (H5Oget_info_by_name(where, name, &info, H5P_DEFAULT) >= 0 && info.type == H5O_TYPE_GROUP &&
            H5Aexists_by_name(where, name, "pandas_type", H5P_DEFAULT) > 0) {
          static_cast<std::vector<std::string>*>(data)->push_back(name);
        }
        return 0;
      },
      &groups);
  if (groups.size() == 1) return groups.front();
  if (groups.empty()) {
    f.fail("neither a SLEAP analysis file (no dataset 'tracks') nor a DeepLabCut table (no group written by pandas)");
  }
  f.fail("holds " + std::to_string(groups.size()) + " pandas tables; expected one (DeepLabCut writes 'df_with_missing')");
}

// pandas' "table" format (PyTables, what DeepLabCut writes): a compound dataset "table" whose
// member values_block_0 holds each row's values, the column names pickled in its attribute
// values_block_0_kind.
std::vector<Sequence> read_pandas_table(const File& f, hid_t group, const std::string& key, const KeypointOptions& options) {
  Handle table = open_dataset(f, group, "table");
  const std::string where = key + "/table";
  const std::vector<hsize_t> dims = shape_of(f, table.get(), where);
  if (dims.size() != 1) f.fail("dataset '" + where + "' has shape " + shape_text(dims) + ", expected one row per frame");
  Handle type(H5Dget_type(table.get()), H5Tclose);
  if (!type.valid() || H5Tget_class(type.get()) != H5T_COMPOUND) f.fail("dataset '" + where + "' is not a pandas table (not a compound type)");
  if (H5Tget_member_index(type.get(), "values_block_1") >= 0) {
    f.fail("dataset '" + where + "' has several value blocks (columns of mixed types); DeepLabCut's tables have one of numbers");
  }
  const int member = H5Tget_member_index(type.get(), "values_block_0");
  if (member < 0) f.fail("dataset '" + where + "' has no member 'values_block_0'");
  Handle block(H5Tget_member_type(type.get(), static_cast<unsigned>(member)), H5Tclose);
  hsize_t width = 1;
  if (H5Tget_class(block.get()) == H5T_ARRAY) {
    if (H5Tget_array_ndims(block.get()) != 1) f.fail("'" + where + "': values_block_0 is not a row of values");
    H5Tget_array_dims2(block.get(), &width);
    Handle base(H5Tget_super(block.get()), H5Tclose);
    if (H5Tget_class(base.get()) != H5T_FLOAT && H5Tget_class(base.get()) != H5T_INTEGER) {
      f.fail("'" + where + "': values_block_0 holds no numbers");
    }
  } else if (H5Tget_class(block.get()) != H5T_FLOAT && H5Tget_class(block.get()) != H5T_INTEGER) {
    f.fail("'" + where + "': values_block_0 holds no numbers");
  }
  if (width == 0 || (dims[0] != 0 && width > kMaxValues / dims[0])) f.fail("'" + where + "' is larger than this reader takes");
  const std::string kind = string_attribute(f, table.get(), "values_block_0_kind");
  if (kind.empty()) f.fail("dataset '" + where + "' has no attribute values_block_0_kind (the column names)");
  const std::vector<std::vector<std::string>> names =
      parse_pickled_column_tuples(kind, f.path() + ": attribute " + where + ".values_block_0_kind");
  if (names.size() != width) {
    f.fail("'" + where + "' names " + std::to_string(names.size()) + " columns, but its rows hold " + std::to_string(width) + " values");
  }
  std::vector<DeepLabCutColumn> columns;
  for (size_t c = 0; c < names.size(); ++c) {
    const std::vector<std::string>& n = names[c];
    if (n.size() != names.front().size() || (n.size() != 3 && n.size() != 4)) {
      f.fail("column " + std::to_string(c + 1) + " has " + std::to_string(n.size()) +
             " names; expected scorer, [individuals,] bodyparts, coords in every column");
    }
    columns.push_back(n.size() == 4 ? DeepLabCutColumn{n[1], n[2], n[3]} : DeepLabCutColumn{"", n[1], n[2]});
  }
  // Read the one member into rows of doubles: HDF5 converts the element type.
  RowMatrix values(static_cast<long>(dims[0]), static_cast<long>(width));
  Handle row(H5Tarray_create2(H5T_NATIVE_DOUBLE, 1, &width), H5Tclose);
  Handle memory(H5Tcreate(H5T_COMPOUND, width * sizeof(double)), H5Tclose);
  if (!row.valid() || !memory.valid() || H5Tinsert(memory.get(), "values_block_0", 0, row.get()) < 0 ||
      (dims[0] > 0 && H5Dread(table.get(), memory.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)) {
    f.fail("dataset '" + where + "': its values cannot be read (damaged, or compressed with a filter this HDF5 library lacks, "
           "such as PyTables' blosc: write it with complib zlib or export the CSV)");
  }
  const ColumnPlace place = [&](size_t c, int) { return f.path() + ": table column " + std::to_string(c + 1); };
  return deeplabcut_sequences(columns, values, f.path(), place, options);
}

// pandas' "fixed" format: block0_values (rows x columns) with the column MultiIndex as
// axis0_level<k> (the names) and axis0_label<k> (each column's index into them).
std::vector<Sequence> read_pandas_fixed(const File& f, hid_t group, const std::string& key, const KeypointOptions& options) {
  if (f.has(group, "block1_values")) f.fail("'" + key + "' has several value blocks (columns of mixed types)");
  Handle block = open_dataset(f, group, "block0_values");
  const std::vector<hsize_t> dims = shape_of(f, block.get(), key + "/block0_values");
  if (dims.size() != 2) f.fail("dataset '" + key + "/block0_values' has shape " + shape_text(dims) + ", expected (frames, columns)");
  std::vector<std::vector<std::string>> levels;
  for (int k = 0; f.has(group, "axis0_level" + std::to_string(k)); ++k) {
    const std::string level = "axis0_level" + std::to_string(k), label = "axis0_label" + std::to_string(k);
    const std::vector<std::string> names = read_string_dataset(f, group, level);
    Handle codes = open_dataset(f, group, label);
    const std::vector<hsize_t> code_dims = shape_of(f, codes.get(), label);
    if (code_dims != std::vector<hsize_t>{dims[1]}) {
      f.fail("dataset '" + key + "/" + label + "' has shape " + shape_text(code_dims) + ", expected (" + std::to_string(dims[1]) + ",)");
    }
    std::vector<std::string> column_names;
    for (double code : read_numbers(f, codes.get(), label, dims[1])) {
      if (!(code >= 0 && code < static_cast<double>(names.size()))) {
        f.fail("dataset '" + key + "/" + label + "': code " + std::to_string(code) + " is not an index into " + level);
      }
      column_names.push_back(names[static_cast<size_t>(code)]);
    }
    levels.push_back(std::move(column_names));
  }
  if (levels.size() != 3 && levels.size() != 4) {
    f.fail("'" + key + "' has " + std::to_string(levels.size()) + " column levels; expected scorer, [individuals,] bodyparts, coords");
  }
  std::vector<DeepLabCutColumn> columns;
  for (size_t c = 0; c < dims[1]; ++c) {
    columns.push_back(levels.size() == 4 ? DeepLabCutColumn{levels[1][c], levels[2][c], levels[3][c]}
                                         : DeepLabCutColumn{"", levels[1][c], levels[2][c]});
  }
  const std::vector<double> flat = read_numbers(f, block.get(), key + "/block0_values", count_of(dims));
  const RowMatrix values = Eigen::Map<const RowMatrix>(flat.data(), static_cast<long>(dims[0]), static_cast<long>(dims[1]));
  const ColumnPlace place = [&](size_t c, int) { return f.path() + ": column " + std::to_string(c + 1); };
  return deeplabcut_sequences(columns, values, f.path(), place, options);
}

std::vector<Sequence> read_deeplabcut_hdf5(const File& f, const KeypointOptions& options) {
  const std::string key = pandas_group(f);
  Handle group(H5Gopen2(f.id(), key.c_str(), H5P_DEFAULT), H5Gclose);
  if (!group.valid()) f.fail("'" + key + "' is not a group");
  const std::string type = string_attribute(f, group.get(), "pandas_type");
  if (type == "frame_table") return read_pandas_table(f, group.get(), key, options);
  if (type == "frame") return read_pandas_fixed(f, group.get(), key, options);
  f.fail("group '" + key + "' has pandas_type '" + type + "'; expected a DataFrame ('frame_table' or 'frame')");
}

}  // namespace

std::vector<Sequence> read_keypoint_hdf5(const std::string& path, const KeypointOptions& options) {
  // Debian's libhdf5 is the serial build, not thread-safe: one file at a time in this process.
  static std::mutex one_at_a_time;
  const std::lock_guard<std::mutex> lock(one_at_a_time);
  const QuietErrors quiet;
  const File f(path);
  if (f.has(f.id(), "tracks")) return read_sleap(f, options);
  return read_deeplabcut_hdf5(f, options);
}

#endif

}  // namespace switchdyn
