#include "datasets/c3d.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <set>

#include "datasets/errors.h"
#include "datasets/text_scan.h"

namespace switchdyn {

double C3dInfo::metres_per_unit() const {
  const std::string u = lower_ascii(trim_view(units));
  if (u == "mm") return 1e-3;
  if (u == "cm") return 1e-2;
  if (u == "m") return 1.0;
  if (u == "in" || u == "inch" || u == "inches") return 0.0254;
  return 0.0;
}

namespace {

constexpr size_t kBlockSize = 512;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using Processor = C3dInfo::Processor;

// VAX F-floating, as DEC processors store floats: 16-bit words in little-endian order, the
// first holding sign, an excess-128 exponent and the top mantissa bits of a 0.1fff... fraction.
double dec_float(const unsigned char* b) {
  const uint32_t high = b[0] | (b[1] << 8);
  const uint32_t low = b[2] | (b[3] << 8);
  const int exponent = (high >> 7) & 0xff;
  if (exponent == 0) return 0.0;  // zero (or the reserved operand, read as zero)
  const uint32_t mantissa = ((high & 0x7f) << 16) | low;
  const double magnitude = std::ldexp(static_cast<double>(mantissa | 0x800000u) / 16777216.0, exponent - 128);
  return (high & 0x8000) ? -magnitude : magnitude;
}

// Bounds-checked reads of the file's bytes in its processor's byte order and float format.
class ByteReader {
 public:
  ByteReader(const std::string& bytes, const std::string& file) : bytes_(bytes), file_(file) {}

  void set_processor(Processor processor) { processor_ = processor; }
  size_t size() const { return bytes_.size(); }

  void require(size_t offset, size_t count, const std::string& what) const {
    if (offset > bytes_.size() || count > bytes_.size() - offset) {
      fail(offset, "expected " + what + " (" + std::to_string(count) + " bytes), found the end of the file (" +
                       std::to_string(bytes_.size()) + " bytes)");
    }
  }

  [[noreturn]] void fail(size_t offset, const std::string& message) const {
    throw InputError(located(file_, 0, "byte " + std::to_string(offset) + ": " + message));
  }

  const unsigned char* at(size_t offset) const { return reinterpret_cast<const unsigned char*>(bytes_.data()) + offset; }

  uint8_t u8(size_t offset, const std::string& what) const {
    require(offset, 1, what);
    return *at(offset);
  }
  int8_t i8(size_t offset, const std::string& what) const { return static_cast<int8_t>(u8(offset, what)); }

  uint16_t u16(size_t offset, const std::string& what) const {
    require(offset, 2, what);
    return u16_unchecked(at(offset));
  }
  int16_t i16(size_t offset, const std::string& what) const { return static_cast<int16_t>(u16(offset, what)); }

  double f32(size_t offset, const std::string& what) const {
    require(offset, 4, what);
    return f32_unchecked(at(offset));
  }

  uint16_t u16_unchecked(const unsigned char* b) const {
    return processor_ == Processor::kMips ? static_cast<uint16_t>((b[0] << 8) | b[1]) : static_cast<uint16_t>(b[0] | (b[1] << 8));
  }

  double f32_unchecked(const unsigned char* b) const {
    if (processor_ == Processor::kDec) return dec_float(b);
    uint32_t word = processor_ == Processor::kMips ? (uint32_t(b[0]) << 24) | (uint32_t(b[1]) << 16) | (uint32_t(b[2]) << 8) | b[3]
                                                   : b[0] | (uint32_t(b[1]) << 8) | (uint32_t(b[2]) << 16) | (uint32_t(b[3]) << 24);
    float value;
    std::memcpy(&value, &word, sizeof value);
    return value;
  }

  const std::string& file() const { return file_; }

 private:
  const std::string& bytes_;
  const std::string& file_;
  Processor processor_ = Processor::kIntel;
};

// One parameter of the parameter section: its type (-1 char, 1 byte, 2 int16, 4 float), its
// dimensions and where its data lie.
struct Parameter {
  int type = 0;
  std::vector<int> dims;
  size_t data = 0;
  size_t count() const {
    size_t n = 1;
    for (int d : dims) n *= static_cast<size_t>(d);  // bounded: see parse_parameters
    return n;
  }
};

using ParameterTable = std::map<std::string, Parameter>;  // "GROUP:NAME" → parameter

std::string upper_ascii(std::string s) {
  for (char& c : s) {
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  }
  return s;
}

// Parses the group/parameter records of the parameter section starting at `begin`.
ParameterTable parse_parameters(const ByteReader& in, size_t begin) {
  std::map<int, std::string> groups;
  std::vector<std::pair<int, std::pair<std::string, Parameter>>> pending;
  size_t pos = begin;
  while (true) {
    const int name_length = std::abs(in.i8(pos, "a parameter name length"));
    if (name_length == 0) break;
    const int id = in.i8(pos + 1, "a parameter group id");
    in.require(pos + 2, name_length, "a parameter name");
    const std::string name = upper_ascii(std::string(reinterpret_cast<const char*>(in.at(pos + 2)), name_length));
    const size_t offset_field = pos + 2 + name_length;
    const int step = in.i16(offset_field, "the offset to the next parameter");
    const size_t content = offset_field + 2;
    if (id < 0) {
      groups[-id] = name;
    } else if (id > 0) {
      Parameter p;
      p.type = in.i8(content, "the type of parameter " + name);
      if (p.type != -1 && p.type != 1 && p.type != 2 && p.type != 4) {
        in.fail(content, "parameter " + name + ": expected a type of -1, 1, 2 or 4, found " + std::to_string(p.type));
      }
      const int num_dims = in.u8(content + 1, "the dimension count of parameter " + name);
      size_t elements = 1;
      for (int d = 0; d < num_dims; ++d) {
        p.dims.push_back(in.u8(content + 2 + d, "a dimension of parameter " + name));
        // Stop before the product can overflow: data larger than the file cannot be read anyway.
        elements = std::min(elements * static_cast<size_t>(p.dims.back()), in.size() + 1);
        if (elements > in.size()) in.fail(content + 2 + d, "parameter " + name + ": its dimensions describe more data than the file holds");
      }
      p.data = content + 2 + num_dims;
      in.require(p.data, p.count() * static_cast<size_t>(std::abs(p.type)), "the data of parameter " + name);
      pending.push_back({id, {name, p}});
    }
    if (step == 0) break;
    // A non-positive step would revisit records; the format only ever points forward.
    if (step < 0) in.fail(offset_field, "expected a positive offset to the next parameter, found " + std::to_string(step));
    pos = offset_field + static_cast<size_t>(step);
  }
  ParameterTable table;
  for (const auto& [group, entry] : pending) {
    const auto found = groups.find(group);
    if (found != groups.end()) table[found->second + ":" + entry.first] = entry.second;
  }
  return table;
}

const Parameter* find_parameter(const ParameterTable& table, const std::string& key) {
  const auto found = table.find(key);
  return found == table.end() ? nullptr : &found->second;
}

// Element `index` of a numeric parameter; integers are read unsigned where counts may exceed
// 32767 (POINT:USED, DATA_START, FRAMES).
double number_element(const ByteReader& in, const Parameter& p, size_t index, bool unsigned_int) {
  switch (p.type) {
    case 1: return in.u8(p.data + index, "a parameter value");
    case 2: {
      const uint16_t raw = in.u16(p.data + 2 * index, "a parameter value");
      return unsigned_int ? raw : static_cast<int16_t>(raw);
    }
    case 4: return in.f32(p.data + 4 * index, "a parameter value");
    default: in.fail(p.data, "expected a numeric parameter, found text");
  }
}

bool number_parameter(const ByteReader& in, const ParameterTable& table, const std::string& key, bool unsigned_int,
                      double* value) {
  const Parameter* p = find_parameter(table, key);
  if (!p || p->type == -1 || p->count() == 0) return false;
  *value = number_element(in, *p, 0, unsigned_int);
  return true;
}

std::string trim_label(std::string s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  size_t begin = 0;
  while (begin < s.size() && s[begin] == ' ') ++begin;
  return s.substr(begin);
}

// The strings of a character parameter: dims[0] is the length of each, dims[1] their count.
std::vector<std::string> string_elements(const ByteReader& in, const Parameter& p) {
  std::vector<std::string> out;
  if (p.type != -1) return out;
  const size_t length = p.dims.empty() ? 1 : static_cast<size_t>(p.dims[0]);
  size_t count = 1;
  for (size_t d = 1; d < p.dims.size(); ++d) count *= static_cast<size_t>(p.dims[d]);
  for (size_t k = 0; k < count; ++k) {
    out.push_back(trim_label(std::string(reinterpret_cast<const char*>(in.at(p.data + k * length)), length)));
  }
  return out;
}

std::vector<std::string> point_labels(const ByteReader& in, const ParameterTable& table) {
  std::vector<std::string> labels;
  for (int k = 1;; ++k) {
    const Parameter* p = find_parameter(table, k == 1 ? "POINT:LABELS" : "POINT:LABELS" + std::to_string(k));
    if (!p) break;
    const std::vector<std::string> more = string_elements(in, *p);
    labels.insert(labels.end(), more.begin(), more.end());
  }
  return labels;
}

// "Male:LFWT" → "LFWT": Vicon prefixes labels with the subject's name, which differs between
// trials of the same marker set. Kept whole where stripping would make two labels equal.
std::vector<std::string> strip_subject_prefixes(const std::vector<std::string>& labels) {
  std::vector<std::string> stripped;
  std::set<std::string> seen;
  for (const std::string& label : labels) {
    const size_t colon = label.rfind(':');
    stripped.push_back(colon == std::string::npos || colon + 1 == label.size() ? label : label.substr(colon + 1));
    if (!seen.insert(stripped.back()).second) return labels;
  }
  return stripped;
}

// Column-safe, unique marker names: CSV needs no commas or spaces, and each label must name
// one triplet.
std::vector<std::string> unique_marker_names(const std::vector<std::string>& raw_labels, size_t count) {
  const std::vector<std::string> labels = strip_subject_prefixes(raw_labels);
  std::vector<std::string> names;
  std::set<std::string> used;
  for (size_t k = 0; k < count; ++k) {
    std::string name = k < labels.size() ? labels[k] : "";
    for (char& c : name) {
      if (c == ',' || c == ' ' || c == '\t' || c == '"' || static_cast<unsigned char>(c) < 32) c = '_';
    }
    if (name.empty()) name = "m" + std::to_string(k + 1);
    const std::string base = name;
    for (int suffix = 2; used.count(name); ++suffix) name = base + "_" + std::to_string(suffix);
    used.insert(name);
    names.push_back(name);
  }
  return names;
}

// The layout of the 3-D data, from the header and the parameters that override it.
struct PointLayout {
  size_t points = 0;
  size_t frames = 0;
  size_t analog_per_frame = 0;
  size_t data_offset = 0;
  bool float_data = true;
  double scale = 1.0;
  double rate = 0.0;
  size_t frame_bytes() const { return (4 * points + analog_per_frame) * (float_data ? 4 : 2); }
};

constexpr size_t kHeaderFrameLimit = 65535;  // the header's frame words are 16-bit

PointLayout point_layout(const ByteReader& in, const ParameterTable& table, C3dInfo* info) {
  PointLayout layout;
  double value = 0.0;
  layout.points = in.u16(2, "the header's point count");
  if (layout.points == 0) in.fail(2, "expected 3-D points, found a point count of 0");
  if (number_parameter(in, table, "POINT:USED", true, &value)) {
    if (value != static_cast<double>(layout.points)) {
      in.fail(2, "the header says " + std::to_string(layout.points) + " points, POINT:USED says " + std::to_string(static_cast<long>(value)));
    }
  }
  layout.analog_per_frame = in.u16(4, "the header's analog sample count");
  const size_t first = in.u16(6, "the header's first frame");
  const size_t last = in.u16(8, "the header's last frame");
  if (last < first) in.fail(8, "expected a last frame >= the first (" + std::to_string(first) + "), found " + std::to_string(last));
  layout.frames = last - first + 1;
  if (number_parameter(in, table, "POINT:FRAMES", true, &value) && last == kHeaderFrameLimit && value > layout.frames) {
    // Longer trials than the header can count; the data must still fit in the file.
    if (!(value <= static_cast<double>(in.size()))) in.fail(8, "POINT:FRAMES says more frames than the file can hold");
    layout.frames = static_cast<size_t>(value);
  }
  layout.scale = in.f32(12, "the header's scale");
  number_parameter(in, table, "POINT:SCALE", false, &layout.scale);
  layout.float_data = layout.scale < 0;
  size_t data_block = in.u16(16, "the header's data start block");
  if (number_parameter(in, table, "POINT:DATA_START", true, &value)) data_block = static_cast<size_t>(value);
  if (data_block < 2) in.fail(16, "expected a data start block >= 2, found " + std::to_string(data_block));
  layout.data_offset = (data_block - 1) * kBlockSize;
  layout.rate = in.f32(20, "the header's frame rate");
  number_parameter(in, table, "POINT:RATE", false, &layout.rate);
  if (!std::isfinite(layout.rate) || layout.rate < 0) in.fail(20, "expected a frame rate >= 0");
  if (!std::isfinite(layout.scale)) in.fail(12, "expected a finite POINT:SCALE");
  if (info) {
    info->float_data = layout.float_data;
    info->scale = layout.scale;
    info->first_frame = static_cast<int>(first);
    info->analog_per_frame = static_cast<int>(layout.analog_per_frame);
  }
  return layout;
}

void check_data_fits(const ByteReader& in, const PointLayout& layout) {
  const size_t frame_bytes = layout.frame_bytes();
  const size_t available = in.size() > layout.data_offset ? in.size() - layout.data_offset : 0;
  const size_t complete = frame_bytes ? available / frame_bytes : layout.frames;
  if (complete < layout.frames) {
    in.fail(layout.data_offset + complete * frame_bytes,
            "truncated: expected " + std::to_string(layout.frames) + " frames of " + std::to_string(frame_bytes) +
                " bytes from byte " + std::to_string(layout.data_offset) + ", found " + std::to_string(complete) +
                " complete frames before the end of the file (" + std::to_string(in.size()) + " bytes)");
  }
}

// One frame's points into `row` (x, y, z per point), NaN where the sample is missing.
void read_frame(const ByteReader& in, const PointLayout& layout, size_t offset, double* row) {
  const unsigned char* p = in.at(offset);
  const size_t word = layout.float_data ? 4 : 2;
  const double scale = std::abs(layout.scale);
  for (size_t m = 0; m < layout.points; ++m, p += 4 * word) {
    double xyz[3];
    double residual;
    if (layout.float_data) {
      for (int k = 0; k < 3; ++k) xyz[k] = in.f32_unchecked(p + 4 * k);
      residual = in.f32_unchecked(p + 12);
    } else {
      for (int k = 0; k < 3; ++k) xyz[k] = static_cast<int16_t>(in.u16_unchecked(p + 2 * k)) * scale;
      residual = static_cast<int16_t>(in.u16_unchecked(p + 6));
    }
    const bool all_zero = xyz[0] == 0 && xyz[1] == 0 && xyz[2] == 0;
    const bool finite = std::isfinite(xyz[0]) && std::isfinite(xyz[1]) && std::isfinite(xyz[2]);
    const bool missing = residual < 0 || all_zero || !finite;
    for (int k = 0; k < 3; ++k) row[3 * m + k] = missing ? kNaN : xyz[k];
  }
}

Processor read_processor(const ByteReader& in, size_t parameter_offset) {
  const int code = in.u8(parameter_offset + 3, "the processor type of the parameter section");
  if (code < 84 || code > 86) {
    in.fail(parameter_offset + 3, "expected a processor type of 84 (Intel), 85 (DEC) or 86 (MIPS), found " + std::to_string(code));
  }
  return static_cast<Processor>(code);
}

std::string decode_xml_text(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    static const std::pair<const char*, char> kEntities[] = {{"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
    bool replaced = false;
    for (const auto& [entity, c] : kEntities) {
      const size_t n = std::strlen(entity);
      if (s.compare(i, n, entity) == 0) {
        out += c;
        i += n - 1;
        replaced = true;
        break;
      }
    }
    if (!replaced) out += s[i];
  }
  return std::string(trim_view(out));
}

}  // namespace

std::vector<std::string> parse_label_xml(const std::string& text, const std::string& file) {
  std::vector<std::string> names;
  const std::string open = "<Name>";
  const std::string close = "</Name>";
  for (size_t pos = text.find(open); pos != std::string::npos; pos = text.find(open, pos)) {
    const size_t begin = pos + open.size();
    const size_t end = text.find(close, begin);
    if (end == std::string::npos) {
      const long line = 1 + static_cast<long>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
      throw InputError(located(file, line, "expected </Name> after <Name>, found the end of the file"));
    }
    names.push_back(decode_xml_text(text.substr(begin, end - begin)));
    pos = end + close.size();
  }
  if (names.empty()) throw InputError(located(file, 0, "expected <Name> elements (marker names), found none"));
  return names;
}

Sequence parse_c3d(const std::string& bytes, const std::string& file, const std::vector<std::string>& labels, C3dInfo* info) {
  ByteReader in(bytes, file);
  const int parameter_block = in.u8(0, "the header's parameter block number");
  if (parameter_block < 2) in.fail(0, "expected a parameter block number >= 2, found " + std::to_string(parameter_block));
  const size_t parameter_offset = (parameter_block - 1) * kBlockSize;
  if (parameter_offset + 4 > bytes.size()) {
    in.fail(0, "the parameter block number " + std::to_string(parameter_block) + " points to byte " +
                   std::to_string(parameter_offset) + ", past the end of the file (" + std::to_string(bytes.size()) + " bytes)");
  }
  in.set_processor(read_processor(in, parameter_offset));
  const ParameterTable table = parse_parameters(in, parameter_offset + 4);
  C3dInfo local_info;
  C3dInfo& out_info = info ? *info : local_info;
  out_info.processor = read_processor(in, parameter_offset);
  const PointLayout layout = point_layout(in, table, &out_info);
  check_data_fits(in, layout);

  if (!labels.empty() && labels.size() != layout.points) {
    throw InputError(located(file, 0, "the label list names " + std::to_string(labels.size()) + " markers, the file has " +
                                          std::to_string(layout.points)));
  }
  const std::vector<std::string> names = unique_marker_names(labels.empty() ? point_labels(in, table) : labels, layout.points);
  if (labels.empty()) out_info.label_source = "POINT:LABELS";
  if (const Parameter* units = find_parameter(table, "POINT:UNITS")) {
    const std::vector<std::string> u = string_elements(in, *units);
    if (!u.empty()) out_info.units = u[0];
  }

  Sequence sequence;
  sequence.name = std::filesystem::path(file).stem().string();
  sequence.source = file;
  sequence.frame_rate = layout.rate;
  for (const std::string& name : names) {
    for (const char* axis : {"_x", "_y", "_z"}) sequence.columns.push_back(name + axis);
  }
  sequence.values.resize(static_cast<long>(layout.frames), static_cast<long>(3 * layout.points));
  for (size_t f = 0; f < layout.frames; ++f) {
    read_frame(in, layout, layout.data_offset + f * layout.frame_bytes(), sequence.values.row(static_cast<long>(f)).data());
  }
  return sequence;
}

Sequence read_c3d(const std::string& path, C3dInfo* info) {
  const std::filesystem::path p(path);
  const std::filesystem::path sidecar = p.parent_path() / (p.stem().string() + ".labels.xml");
  std::vector<std::string> labels;
  std::error_code ec;
  if (std::filesystem::is_regular_file(sidecar, ec)) labels = parse_label_xml(read_file_bytes(sidecar.string()), sidecar.string());
  Sequence sequence = parse_c3d(read_file_bytes(path), path, labels, info);
  if (info && !labels.empty()) info->label_source = sidecar.string();
  return sequence;
}

}  // namespace switchdyn
