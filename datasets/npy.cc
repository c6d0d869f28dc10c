#include "datasets/npy.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <vector>

#include "datasets/errors.h"
#include "datasets/text_scan.h"

namespace switchdyn {
namespace {

const char kMagic[] = "\x93NUMPY";
constexpr size_t kMagicSize = 6;

[[noreturn]] void fail(const std::string& file, size_t offset, const std::string& message) {
  throw InputError(located(file, 0, "byte " + std::to_string(offset) + ": " + message));
}

struct NpyHeader {
  size_t item_size = 8;      // 4 or 8
  bool big_endian = false;
  bool fortran_order = false;
  std::vector<size_t> shape;
  size_t data_offset = 0;
};

// Value of `key` in the header dict text ("{'descr': '<f8', 'fortran_order': False, ...}"),
// as the raw text up to the next top-level comma; empty when the key is absent.
std::string dict_value(const std::string& dict, const std::string& key) {
  size_t pos = dict.find("'" + key + "'");
  if (pos == std::string::npos) pos = dict.find("\"" + key + "\"");
  if (pos == std::string::npos) return "";
  pos = dict.find(':', pos + key.size() + 2);
  if (pos == std::string::npos) return "";
  ++pos;
  int depth = 0;
  size_t end = pos;
  for (; end < dict.size(); ++end) {
    const char c = dict[end];
    if (c == '(' || c == '[') ++depth;
    if (c == ')' || c == ']') --depth;
    if ((c == ',' && depth == 0) || (c == '}' && depth <= 0)) break;
  }
  return std::string(trim_view(dict.substr(pos, end - pos)));
}

void parse_descr(const std::string& value, const std::string& file, size_t offset, NpyHeader* header) {
  std::string descr = value;
  if (descr.size() >= 2 && (descr.front() == '\'' || descr.front() == '"')) descr = descr.substr(1, descr.size() - 2);
  const bool valid = descr.size() == 3 && (descr[0] == '<' || descr[0] == '>' || descr[0] == '=' || descr[0] == '|') &&
                     descr[1] == 'f' && (descr[2] == '4' || descr[2] == '8');
  if (!valid) fail(file, offset, "expected descr '<f4', '<f8', '>f4' or '>f8', found " + value);
  header->big_endian = descr[0] == '>';
  header->item_size = descr[2] == '4' ? 4 : 8;
}

std::vector<size_t> parse_shape(const std::string& value, const std::string& file, size_t offset) {
  if (value.size() < 2 || value.front() != '(' || value.back() != ')') fail(file, offset, "expected a shape tuple, found " + value);
  std::vector<size_t> shape;
  const std::string inner = value.substr(1, value.size() - 2);
  size_t pos = 0;
  while (pos < inner.size()) {
    size_t comma = inner.find(',', pos);
    if (comma == std::string::npos) comma = inner.size();
    const std::string_view item = trim_view(std::string_view(inner).substr(pos, comma - pos));
    pos = comma + 1;
    if (item.empty()) continue;
    size_t n = 0;
    for (char c : item) {
      if (c < '0' || c > '9' || n > (static_cast<size_t>(1) << 40)) fail(file, offset, "expected whole numbers in the shape, found " + value);
      n = 10 * n + static_cast<size_t>(c - '0');
    }
    shape.push_back(n);
  }
  if (shape.empty() || shape.size() > 2) {
    fail(file, offset, "expected a 1-D or 2-D array, found shape " + value);
  }
  return shape;
}

NpyHeader parse_header(const std::string& bytes, const std::string& file) {
  if (bytes.size() < kMagicSize + 4 || bytes.compare(0, kMagicSize, kMagic, kMagicSize) != 0) {
    fail(file, 0, "expected the .npy magic \\x93NUMPY and a version, found " + std::to_string(bytes.size()) + " bytes without it");
  }
  const auto byte = [&](size_t i) { return static_cast<size_t>(static_cast<unsigned char>(bytes[i])); };
  const size_t major = byte(6);
  size_t length_size = major == 1 ? 2 : 4;
  if (major < 1 || major > 3) fail(file, 6, "expected .npy version 1, 2 or 3, found " + std::to_string(major));
  if (bytes.size() < 8 + length_size) fail(file, 8, "expected the header length, found the end of the file");
  size_t header_length = byte(8) | (byte(9) << 8);
  if (length_size == 4) header_length |= (byte(10) << 16) | (byte(11) << 24);
  const size_t header_start = 8 + length_size;
  if (header_length > bytes.size() - header_start) {
    fail(file, header_start, "expected a header of " + std::to_string(header_length) + " bytes, found the end of the file");
  }
  const std::string dict = bytes.substr(header_start, header_length);
  NpyHeader header;
  parse_descr(dict_value(dict, "descr"), file, header_start, &header);
  const std::string order = dict_value(dict, "fortran_order");
  if (order != "True" && order != "False") fail(file, header_start, "expected fortran_order True or False, found '" + order + "'");
  header.fortran_order = order == "True";
  header.shape = parse_shape(dict_value(dict, "shape"), file, header_start);
  header.data_offset = header_start + header_length;
  return header;
}

double read_item(const unsigned char* p, const NpyHeader& header) {
  unsigned char b[8];
  for (size_t k = 0; k < header.item_size; ++k) b[k] = header.big_endian ? p[header.item_size - 1 - k] : p[k];
  if (header.item_size == 4) {
    float f;
    std::memcpy(&f, b, 4);
    return f;
  }
  double d;
  std::memcpy(&d, b, 8);
  return d;
}

}  // namespace

Sequence parse_npy(const std::string& bytes, const std::string& file) {
  const NpyHeader header = parse_header(bytes, file);
  const size_t rows = header.shape[0];
  const size_t cols = header.shape.size() == 2 ? header.shape[1] : 1;
  const size_t available = (bytes.size() - header.data_offset) / header.item_size;
  if (cols != 0 && rows > available / cols) {
    fail(file, header.data_offset + available * header.item_size,
         "truncated: shape needs " + std::to_string(rows) + " x " + std::to_string(cols) + " values from byte " +
             std::to_string(header.data_offset) + ", the file holds " + std::to_string(available));
  }
  if (rows == 0 || cols == 0) fail(file, header.data_offset, "expected a non-empty array, found no values");
  Sequence sequence;
  sequence.name = std::filesystem::path(file).stem().string();
  sequence.source = file;
  for (size_t c = 0; c < cols; ++c) sequence.columns.push_back("c" + std::to_string(c));
  sequence.values.resize(static_cast<long>(rows), static_cast<long>(cols));
  const unsigned char* data = reinterpret_cast<const unsigned char*>(bytes.data()) + header.data_offset;
  for (size_t r = 0; r < rows; ++r) {
    for (size_t c = 0; c < cols; ++c) {
      const size_t index = header.fortran_order ? c * rows + r : r * cols + c;
      const double value = read_item(data + index * header.item_size, header);
      if (std::isinf(value)) fail(file, header.data_offset + index * header.item_size, "expected a finite value or NaN, found infinity");
      sequence.values(static_cast<long>(r), static_cast<long>(c)) = value;
    }
  }
  return sequence;
}

Sequence read_npy(const std::string& path) { return parse_npy(read_file_bytes(path), path); }

}  // namespace switchdyn
