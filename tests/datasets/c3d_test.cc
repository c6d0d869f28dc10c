#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "datasets/c3d.h"
#include "tests/datasets/test_util.h"

namespace switchdyn {
namespace {

using testing_util::expect_input_error;
using testing_util::shared_path;

double missing(const Sequence& s) { return static_cast<double>(s.values.array().isNaN().count()) / s.values.size(); }

TEST(C3d, ReferenceFilesHaveTheDocumentedShape) {
  struct Expected {
    const char* file;
    int frames;
    int markers;
    double rate;
    double missing;
  };
  const Expected files[] = {{"03_rolling", 2305, 68, 175, 0.229},
                            {"85_02", 810, 41, 120, 0},
                            {"135_02", 5202, 41, 120, 0},
                            {"HDM_bd_05-01_01_120", 5920, 44, 120, 0}};
  for (const Expected& e : files) {
    const std::string relative = std::string("c3d/") + e.file + ".c3d";
    SKIP_WITHOUT_SHARED(relative);
    C3dInfo info;
    const Sequence s = read_c3d(shared_path(relative), &info);
    EXPECT_EQ(s.num_frames(), e.frames) << e.file;
    EXPECT_EQ(s.num_channels(), 3 * e.markers) << e.file;
    EXPECT_DOUBLE_EQ(s.frame_rate, e.rate) << e.file;
    EXPECT_NEAR(missing(s), e.missing, 0.0005) << e.file;
    EXPECT_EQ(info.units, "mm");
    EXPECT_DOUBLE_EQ(info.metres_per_unit(), 1e-3);
    EXPECT_TRUE(s.joints.empty());
  }
}

TEST(C3d, LabelsComeFromTheSidecarOrPointLabels) {
  SKIP_WITHOUT_SHARED("c3d/03_rolling.c3d");
  C3dInfo info;
  const Sequence rolling = read_c3d(shared_path("c3d/03_rolling.c3d"), &info);
  EXPECT_EQ(rolling.columns[0], "LRFHD_x");
  EXPECT_EQ(rolling.columns[5], "LLFHD_z");
  EXPECT_NE(info.label_source.find("03_rolling.labels.xml"), std::string::npos);
  const Sequence walk = read_c3d(shared_path("c3d/85_02.c3d"), &info);
  EXPECT_EQ(walk.columns[0], "LFWT_x");  // "Male:LFWT" without the subject prefix
  EXPECT_EQ(info.label_source, "POINT:LABELS");
}

// A minimal C3D writer for synthetic files: header block, one parameter block, then the data.
class C3dWriter {
 public:
  C3dWriter(int processor, bool float_data, double scale) : processor_(processor), float_data_(float_data), scale_(scale) {}

  std::string write(const std::vector<std::vector<double>>& frames_xyzr, int markers, double rate) {
    std::string file(2 * 512, '\0');
    file[0] = 2;
    file[1] = 0x50;
    put16(file, 2, markers);
    put16(file, 4, 0);
    put16(file, 6, 1);
    put16(file, 8, static_cast<int>(frames_xyzr.size()));
    putf(file, 12, float_data_ ? -std::abs(scale_) : scale_);
    put16(file, 16, 3);
    putf(file, 20, rate);
    std::string params;
    params += group(1, "POINT");
    params += parameter(1, "USED", 2, {}, i16(markers));
    params += parameter(1, "SCALE", 4, {}, f32(float_data_ ? -std::abs(scale_) : scale_));
    params += parameter(1, "RATE", 4, {}, f32(rate));
    params += parameter(1, "DATA_START", 2, {}, i16(3));
    params += parameter(1, "UNITS", -1, {2}, "mm");
    std::string labels;
    for (int m = 0; m < markers; ++m) labels += "M" + std::to_string(m) + "  ";
    params += parameter(1, "LABELS", -1, {4, markers}, labels.substr(0, 4 * markers));
    file[512 + 2] = 1;
    file[512 + 3] = static_cast<char>(processor_);
    file.replace(512 + 4, params.size(), params);
    for (const auto& frame : frames_xyzr) {
      for (double v : frame) file += float_data_ ? f32(v) : i16(static_cast<int>(std::lround(v)));
    }
    file.resize((file.size() + 511) / 512 * 512, '\0');
    return file;
  }

 private:
  std::string i16(int v) const {
    const uint16_t u = static_cast<uint16_t>(v);
    std::string b(2, '\0');
    b[processor_ == 86 ? 1 : 0] = static_cast<char>(u & 0xff);
    b[processor_ == 86 ? 0 : 1] = static_cast<char>(u >> 8);
    return b;
  }
  // IEEE little/big endian, or DEC: VAX F-float with its 16-bit words in little-endian order.
  std::string f32(double v) const {
    std::string b(4, '\0');
    uint32_t word;
    if (processor_ == 85) {
      word = vax(v);
      b[0] = static_cast<char>((word >> 16) & 0xff);
      b[1] = static_cast<char>(word >> 24);
      b[2] = static_cast<char>(word & 0xff);
      b[3] = static_cast<char>((word >> 8) & 0xff);
      return b;
    }
    const float f = static_cast<float>(v);
    std::memcpy(&word, &f, 4);
    for (int k = 0; k < 4; ++k) b[processor_ == 86 ? 3 - k : k] = static_cast<char>((word >> (8 * k)) & 0xff);
    return b;
  }
  // Bits of the VAX float: sign, excess-128 exponent, 23 mantissa bits of a 0.1fff fraction;
  // returned as (high word << 16) | low word.
  static uint32_t vax(double v) {
    if (v == 0) return 0;
    int exponent;
    const double fraction = std::frexp(std::abs(v), &exponent);  // in [0.5, 1)
    uint32_t mantissa = static_cast<uint32_t>(std::lround(fraction * 16777216.0)) - 0x800000u;
    const uint32_t high = (v < 0 ? 0x8000u : 0u) | (static_cast<uint32_t>(exponent + 128) << 7) | (mantissa >> 16);
    return (high << 16) | (mantissa & 0xffff);
  }
  void put16(std::string& f, size_t at, int v) const { f.replace(at, 2, i16(v)); }
  void putf(std::string& f, size_t at, double v) const { f.replace(at, 4, f32(v)); }
  std::string group(int id, const std::string& name) const {
    std::string g;
    g += static_cast<char>(name.size());
    g += static_cast<char>(-id);
    g += name;
    g += i16(3);
    g += '\0';
    return g;
  }
  std::string parameter(int group, const std::string& name, int type, const std::vector<int>& dims, const std::string& data) const {
    std::string body;
    body += static_cast<char>(type);
    body += static_cast<char>(dims.size());
    for (int d : dims) body += static_cast<char>(d);
    body += data;
    body += '\0';  // empty description
    std::string p;
    p += static_cast<char>(name.size());
    p += static_cast<char>(group);
    p += name;
    p += i16(static_cast<int>(body.size()) + 2);
    return p + body;
  }

  int processor_;
  bool float_data_;
  double scale_;
};

const std::vector<std::vector<double>> kFrames = {{1.5, -2.25, 300.0, 0.0, 10.0, 20.0, 30.0, 0.0},
                                                  {0.0, 0.0, 0.0, 0.0, -1e4, 0.125, 7.0, -1.0},
                                                  {2.0, 4.0, 8.0, 1.0, 11.0, 21.0, 31.0, 0.0}};

void expect_frames(const Sequence& s, double scale) {
  ASSERT_EQ(s.num_frames(), 3);
  ASSERT_EQ(s.num_channels(), 6);
  EXPECT_EQ(s.columns[3], "M1_x");
  for (int f = 0; f < 3; ++f) {
    for (int m = 0; m < 2; ++m) {
      const bool gone = (f == 1);  // marker 0: all zero; marker 1: negative residual
      for (int k = 0; k < 3; ++k) {
        const double v = s.values(f, 3 * m + k);
        if (gone) {
          EXPECT_TRUE(std::isnan(v));
        } else {
          EXPECT_NEAR(v, kFrames[f][4 * m + k] * scale, 1e-9);
        }
      }
    }
  }
}

TEST(C3d, ReadsDecFloats) {
  const std::string bytes = C3dWriter(85, true, 1.0).write(kFrames, 2, 60.0);
  C3dInfo info;
  const Sequence s = parse_c3d(bytes, "dec.c3d", {}, &info);
  EXPECT_EQ(info.processor, C3dInfo::Processor::kDec);
  EXPECT_TRUE(info.float_data);
  EXPECT_DOUBLE_EQ(s.frame_rate, 60.0);
  expect_frames(s, 1.0);
}

TEST(C3d, ReadsScaledIntegersIntelAndMips) {
  for (int processor : {84, 86}) {
    std::vector<std::vector<double>> raw = kFrames;
    for (auto& frame : raw) {
      for (double& v : frame) v = std::round(v);
    }
    raw[0][0] = 3;
    raw[0][1] = -5;
    const std::string bytes = C3dWriter(processor, false, 0.25).write(raw, 2, 100.0);
    C3dInfo info;
    const Sequence s = parse_c3d(bytes, "int.c3d", {}, &info);
    EXPECT_FALSE(info.float_data);
    EXPECT_EQ(static_cast<int>(info.processor), processor);
    EXPECT_NEAR(s.values(0, 0), 0.75, 1e-12);
    EXPECT_NEAR(s.values(0, 1), -1.25, 1e-12);
    EXPECT_NEAR(s.values(2, 4), 21 * 0.25, 1e-12);
    EXPECT_TRUE(std::isnan(s.values(1, 3)));
  }
}

TEST(C3d, LabelOverrideMustMatchTheMarkerCount) {
  const std::string bytes = C3dWriter(84, true, 1.0).write(kFrames, 2, 60.0);
  EXPECT_EQ(parse_c3d(bytes, "l.c3d", {"head", "toe"}).columns[3], "toe_x");
  expect_input_error([&] { parse_c3d(bytes, "l.c3d", {"one"}); }, {"l.c3d", "names 1 markers", "has 2"});
}

TEST(C3d, TruncatedDataNamesTheByteOffset) {
  SKIP_WITHOUT_SHARED("c3d/85_02.c3d");
  const std::string bytes = testing_util::read_bytes(shared_path("c3d/85_02.c3d"));
  const std::string path = testing_util::write_temp("truncated.c3d", bytes.substr(0, bytes.size() / 2));
  expect_input_error([&] { read_c3d(path); }, {"truncated.c3d: byte ", "truncated", "expected 810 frames"});
  const std::string header_only = testing_util::write_temp("header.c3d", bytes.substr(0, 300));
  expect_input_error([&] { read_c3d(header_only); }, {"header.c3d: byte 0:", "past the end"});
}

TEST(C3d, ParameterBlockPastTheEndOrCorrupt) {
  std::string bytes = C3dWriter(84, true, 1.0).write(kFrames, 2, 60.0);
  std::string past = bytes;
  past[0] = 100;
  expect_input_error([&] { parse_c3d(past, "p.c3d"); }, {"p.c3d: byte 0:", "points to byte 50688", "past the end"});
  std::string processor = bytes;
  processor[512 + 3] = 99;
  expect_input_error([&] { parse_c3d(processor, "q.c3d"); }, {"q.c3d: byte 515:", "processor type", "99"});
  std::string loop = bytes;
  loop[512 + 4 + 2 + 5] = static_cast<char>(0xfe);  // the POINT group's offset to the next: -2
  loop[512 + 4 + 2 + 6] = static_cast<char>(0xff);
  expect_input_error([&] { parse_c3d(loop, "r.c3d"); }, {"r.c3d: byte 523:", "positive offset"});
  std::string points = bytes;
  points[2] = 5;  // header says 5 points, POINT:USED 2
  expect_input_error([&] { parse_c3d(points, "s.c3d"); }, {"s.c3d: byte 2:", "POINT:USED says 2"});
}

TEST(C3d, LabelXmlNames) {
  const auto names = parse_label_xml("<A><Trajectory><Name>LFHD</Name></Trajectory><Trajectory><Name> R&amp;B </Name></Trajectory></A>", "x.xml");
  EXPECT_EQ(names, (std::vector<std::string>{"LFHD", "R&B"}));
  expect_input_error([&] { parse_label_xml("<Name>a</Name>\n<Name>b", "y.xml"); }, {"y.xml:2:", "</Name>"});
}

}  // namespace
}  // namespace switchdyn
