#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "datasets/npy.h"
#include "tests/datasets/test_util.h"

namespace switchdyn {
namespace {

using testing_util::expect_input_error;

// A version-1 .npy file: header padded to a multiple of 64 bytes, then the raw values.
std::string npy(const std::string& descr, bool fortran, const std::string& shape, const std::vector<double>& values) {
  std::string dict = "{'descr': '" + descr + "', 'fortran_order': " + (fortran ? "True" : "False") + ", 'shape': " + shape + ", }";
  while ((10 + dict.size() + 1) % 64) dict += ' ';
  dict += '\n';
  std::string out = std::string("\x93NUMPY\x01\x00", 8);
  out += static_cast<char>(dict.size() & 0xff);
  out += static_cast<char>(dict.size() >> 8);
  out += dict;
  const bool big = descr[0] == '>';
  const size_t size = descr[2] == '4' ? 4 : 8;
  for (double v : values) {
    unsigned char b[8];
    if (size == 4) {
      const float f = static_cast<float>(v);
      std::memcpy(b, &f, 4);
    } else {
      std::memcpy(b, &v, 8);
    }
    for (size_t k = 0; k < size; ++k) out += static_cast<char>(b[big ? size - 1 - k : k]);
  }
  return out;
}

TEST(Npy, ReadsFloat64COrder) {
  const Sequence s = parse_npy(npy("<f8", false, "(3, 2)", {1, 2, 3, 4, NAN, 6}), "a.npy");
  EXPECT_EQ(s.columns, (std::vector<std::string>{"c0", "c1"}));
  ASSERT_EQ(s.num_frames(), 3);
  EXPECT_DOUBLE_EQ(s.values(1, 0), 3);
  EXPECT_DOUBLE_EQ(s.values(2, 1), 6);
  EXPECT_TRUE(std::isnan(s.values(2, 0)));
  EXPECT_EQ(s.name, "a");
}

TEST(Npy, ReadsBigEndianFloat32FortranOrder) {
  const Sequence s = parse_npy(npy(">f4", true, "(2, 3)", {1, 2, 3, 4, 5, 6}), "b.npy");
  ASSERT_EQ(s.num_frames(), 2);
  ASSERT_EQ(s.num_channels(), 3);
  EXPECT_DOUBLE_EQ(s.values(0, 1), 3);  // column-major: column 1 holds 3, 4
  EXPECT_DOUBLE_EQ(s.values(1, 2), 6);
}

TEST(Npy, OneDimensionalIsOneColumn) {
  const Sequence s = parse_npy(npy("<f4", false, "(4,)", {1, 2, 3, 4}), "c.npy");
  EXPECT_EQ(s.num_frames(), 4);
  EXPECT_EQ(s.num_channels(), 1);
}

TEST(Npy, TruncatedOrUnsupportedIsAnError) {
  const std::string full = npy("<f8", false, "(3, 2)", {1, 2, 3, 4, 5, 6});
  const std::string path = testing_util::write_temp("cut.npy", full.substr(0, full.size() - 5));
  expect_input_error([&] { read_npy(path); }, {"cut.npy: byte ", "truncated", "3 x 2"});
  expect_input_error([&] { parse_npy(npy("<i8", false, "(1, 1)", {1}), "i.npy"); }, {"i.npy: byte 10:", "descr", "<i8"});
  expect_input_error([&] { parse_npy(npy("<f8", false, "(1, 1, 1)", {1}), "d.npy"); }, {"d.npy", "2-D"});
  expect_input_error([&] { parse_npy("NUMPY", "m.npy"); }, {"m.npy: byte 0:", "magic"});
}

}  // namespace
}  // namespace switchdyn
