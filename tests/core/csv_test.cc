#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "datasets/csv.h"
#include "datasets/errors.h"

namespace switchdyn {
namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  std::filesystem::create_directories(SWITCHDYN_TEST_TMP);
  const std::string path = std::string(SWITCHDYN_TEST_TMP) + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(Csv, ReadsHeaderValuesAndMissingCells) {
  const auto path = write_temp("ok.csv", "a,b\r\n1,2\r\n,NaN\r\n3.5,-4e-1\r\n");
  const Sequence s = read_csv_sequence(path);
  EXPECT_EQ(s.name, "ok");
  ASSERT_EQ(s.columns, (std::vector<std::string>{"a", "b"}));
  ASSERT_EQ(s.num_frames(), 3);
  EXPECT_DOUBLE_EQ(s.values(0, 1), 2.0);
  EXPECT_TRUE(std::isnan(s.values(1, 0)));
  EXPECT_TRUE(std::isnan(s.values(1, 1)));
  EXPECT_DOUBLE_EQ(s.values(2, 1), -0.4);
  EXPECT_NEAR(missing_fraction(s), 2.0 / 6.0, 1e-15);
}

TEST(Csv, RejectsRowWidthMismatchNamingTheLine) {
  const auto path = write_temp("short.csv", "a,b\n1,2\n3\n");
  try {
    read_csv_sequence(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("short.csv:3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("expected 2 values"), std::string::npos) << e.what();
  }
}

TEST(Csv, RejectsNonNumericAndInfiniteCells) {
  EXPECT_THROW(read_csv_sequence(write_temp("word.csv", "a\n1\nabc\n")), InputError);
  EXPECT_THROW(read_csv_sequence(write_temp("inf.csv", "a\n1\ninf\n")), InputError);
  EXPECT_THROW(read_csv_sequence(write_temp("empty.csv", "")), InputError);
  EXPECT_THROW(read_csv_sequence(write_temp("noheader.csv", "1,2\n3,4\n")), InputError);
}

TEST(Csv, WriteThenReadRoundTrips) {
  RowMatrix values(2, 2);
  values << 1.25, std::nan(""), -3, 4e-3;
  const std::string path = std::string(SWITCHDYN_TEST_TMP) + "/round.csv";
  std::filesystem::create_directories(SWITCHDYN_TEST_TMP);
  write_csv(path, {"p", "q"}, values);
  const Sequence s = read_csv_sequence(path);
  EXPECT_EQ(s.values(0, 0), 1.25);
  EXPECT_TRUE(std::isnan(s.values(0, 1)));
  EXPECT_EQ(s.values(1, 1), 4e-3);
}

}  // namespace
}  // namespace switchdyn
