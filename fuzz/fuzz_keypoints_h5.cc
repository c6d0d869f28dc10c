// libFuzzer target: the HDF5 keypoint readers (SLEAP analysis files, DeepLabCut's pandas tables).
// Structure-aware: the input chooses the datasets a file has, their shapes, element types,
// values, names and the pickled column names, the file is written with the HDF5 C library and
// read back. What is fuzzed is this project's reading and checking; libhdf5's own parsing of
// damaged files is not (it is the library's, with its own known issues). Only InputError may
// come out.
#include <hdf5.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "datasets/errors.h"
#include "datasets/keypoints.h"
#include "tests/datasets/keypoint_fixtures.h"

namespace {

class Bytes {
 public:
  Bytes(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  uint8_t byte() { return at_ < size_ ? data_[at_++] : 0; }
  double number() {
    const uint8_t b = byte();
    if (b == 255) return std::numeric_limits<double>::quiet_NaN();
    if (b == 254) return std::numeric_limits<double>::infinity();
    return (static_cast<int>(b) - 100) * 0.5;
  }
  std::string text(size_t max) {
    const size_t n = byte() % (max + 1);
    std::string s;
    for (size_t k = 0; k < n; ++k) s.push_back(static_cast<char>(byte()));
    return s;
  }
  std::string rest() {
    std::string s(reinterpret_cast<const char*>(data_) + at_, size_ - at_);
    at_ = size_;
    return s;
  }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t at_ = 0;
};

hid_t element_type(uint8_t choice) {
  switch (choice % 5) {
    case 0: return H5T_IEEE_F64LE;
    case 1: return H5T_IEEE_F32LE;
    case 2: return H5T_STD_I32LE;
    case 3: return H5T_STD_U8LE;
    default: return H5T_IEEE_F64BE;
  }
}

void numbers(hid_t where, const char* name, Bytes& in, size_t max_rank) {
  const int rank = 1 + in.byte() % static_cast<int>(max_rank);
  std::vector<hsize_t> dims(static_cast<size_t>(rank));
  hsize_t total = 1;
  for (hsize_t& d : dims) total *= (d = in.byte() % 5);
  std::vector<double> values(total);
  for (double& v : values) v = in.number();
  const hid_t space = H5Screate_simple(rank, dims.data(), nullptr);
  const hid_t dataset = H5Dcreate2(where, name, element_type(in.byte()), space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (total) H5Dwrite(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
  H5Dclose(dataset);
  H5Sclose(space);
}

void strings(hid_t where, const char* name, Bytes& in) {
  const hsize_t n = in.byte() % 5;
  const bool variable = in.byte() & 1;
  std::vector<std::string> names(n);
  for (std::string& s : names) s = in.text(6);
  const hid_t type = H5Tcopy(H5T_C_S1);
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  if (variable) {
    H5Tset_size(type, H5T_VARIABLE);
    std::vector<const char*> pointers;
    for (std::string& s : names) pointers.push_back(s.c_str());
    const hid_t dataset = H5Dcreate2(where, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (n) H5Dwrite(dataset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, pointers.data());
    H5Dclose(dataset);
  } else {
    const size_t size = 1 + in.byte() % 8;
    H5Tset_size(type, size);
    std::vector<char> raw(n * size, '\0');
    for (size_t i = 0; i < n; ++i) std::memcpy(raw.data() + i * size, names[i].data(), std::min(size, names[i].size()));
    const hid_t dataset = H5Dcreate2(where, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (n) H5Dwrite(dataset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data());
    H5Dclose(dataset);
  }
  H5Sclose(space);
  H5Tclose(type);
}

void sleap(hid_t file, Bytes& in) {
  const uint8_t present = in.byte();
  if (present & 1) numbers(file, "tracks", in, 5);
  if (present & 2) strings(file, "node_names", in);
  if (present & 4) numbers(file, "point_scores", in, 4);
  if (present & 8) numbers(file, "track_occupancy", in, 3);
  if (present & 16) strings(file, "track_names", in);
}

void deeplabcut(hid_t file, Bytes& in) {
  const hid_t group = H5Gcreate2(file, (in.byte() & 1) ? "df_with_missing" : "other", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  static const char* const kTypes[] = {"frame_table", "frame", "series"};
  switchdyn::fixtures::write_string_attribute(group, "pandas_type", kTypes[in.byte() % 3]);
  const hsize_t width = in.byte() % 7, rows = in.byte() % 5;
  const hid_t row = width ? H5Tarray_create2(element_type(in.byte()), 1, &width) : H5Tcopy(H5T_IEEE_F64LE);
  const size_t row_size = H5Tget_size(row);
  const hid_t type = H5Tcreate(H5T_COMPOUND, 8 + row_size);
  H5Tinsert(type, "index", 0, H5T_STD_I64LE);
  H5Tinsert(type, (in.byte() & 3) ? "values_block_0" : "values_block_1", 8, row);
  std::vector<unsigned char> raw(rows * (8 + row_size));
  for (unsigned char& b : raw) b = in.byte();
  const hid_t space = H5Screate_simple(1, &rows, nullptr);
  const hid_t dataset = H5Dcreate2(group, "table", type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (rows) H5Dwrite(dataset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data());
  if (in.byte() & 7) switchdyn::fixtures::write_string_attribute(dataset, "values_block_0_kind", in.rest());
  H5Dclose(dataset);
  H5Sclose(space);
  H5Tclose(type);
  H5Tclose(row);
  H5Gclose(group);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // In memory (tmpfs) where there is one: each input is a file written and read back.
  static const std::string path =
      std::string(::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp") + "/switchdyn_fuzz_h5_" + std::to_string(::getpid()) + ".h5";
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  Bytes in(data, size);
  const uint8_t mode = in.byte();
  switchdyn::KeypointOptions options;
  options.min_confidence = (mode >> 2) % 4 == 0 ? -1.0 : 0.5 * ((mode >> 2) % 4);
  if (mode & 0x40) options.individual = in.text(4);
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0) return 0;
  if (mode & 1) sleap(file, in);
  else deeplabcut(file, in);
  H5Fclose(file);
  try {
    switchdyn::read_keypoint_hdf5(path, options);
  } catch (const switchdyn::InputError&) {
  }
  return 0;
}
