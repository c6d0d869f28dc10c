// The whole pipeline under arbitrary numbers (fuzz/pipeline_case.h), seeded: every command either
// succeeds with finite outputs or exits 1 or 2 having written nothing. The cases that once broke
// it are kept in fuzz/corpus/pipeline/ and run first.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "fuzz/pipeline_case.h"

namespace switchdyn {
namespace {

namespace fs = std::filesystem;

std::string scratch(const std::string& name) { return std::string(SWITCHDYN_TEST_TMP) + "/pipeline_" + name; }

void expect_property(const std::vector<uint8_t>& bytes, const std::string& name, PipelineOutcome* outcome = nullptr) {
  const PipelineCase c = decode_pipeline_case(bytes.data(), bytes.size());
  // Printed first, so that a crash's log names its case.
  std::fprintf(stderr, "pipeline case %s: %s\n", name.c_str(), c.describe().c_str());
  const auto start = std::chrono::steady_clock::now();
  try {
    PipelineOutcome result = run_pipeline_case(c, scratch(name));
    if (outcome) *outcome = result;
    std::fprintf(stderr, "pipeline case %s: %.2f s\n", name.c_str(),
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  } catch (const PipelineViolation& e) {
    ADD_FAILURE() << name << ": " << e.what();
  }
}

TEST(PipelineProperty, KeptRegressionInputs) {
  const fs::path corpus = fs::path(SWITCHDYN_SOURCE_DIR) / "fuzz" / "corpus" / "pipeline";
  ASSERT_TRUE(fs::is_directory(corpus)) << corpus;
  int cases = 0;
  for (const auto& entry : fs::directory_iterator(corpus)) {
    if (entry.path().extension() != ".bin") continue;
    std::ifstream in(entry.path(), std::ios::binary);
    const std::vector<uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    expect_property(bytes, "kept");
    ++cases;
  }
  EXPECT_GT(cases, 0);
}

// Random bytes: mostly extreme data, so most fits end in a clear error; the property is that
// none crashes, hangs or writes a non-finite number.
TEST(PipelineProperty, SeededRandomInputs) {
  constexpr int kCases = 300;
  int fitted = 0, rejected = 0;
  for (int i = 0; i < kCases; ++i) {
    std::mt19937_64 random(1000 + i);
    std::vector<uint8_t> bytes(8 + random() % 40);
    for (uint8_t& b : bytes) b = static_cast<uint8_t>(random());
    PipelineOutcome outcome;
    expect_property(bytes, "random", &outcome);
    if (outcome.exit_codes.empty()) continue;
    (outcome.exit_codes[0] == 0 ? fitted : rejected) += 1;
  }
  // Both outcomes are exercised: the test is not passing by rejecting everything.
  EXPECT_GE(fitted, kCases / 20);
  EXPECT_GE(rejected, kCases / 2);
}

// Ordinary data (unit scale, no spikes, whole-frame or scattered gaps) of any small shape:
// every command succeeds.
TEST(PipelineProperty, OrdinaryDataRunsEveryCommand) {
  for (uint64_t seed = 0; seed < 8; ++seed) {
    const std::vector<uint8_t> bytes = ordinary_case_bytes(seed);
    const PipelineCase c = decode_pipeline_case(bytes.data(), bytes.size());
    ASSERT_TRUE(c.ordinary()) << c.describe();
    PipelineOutcome outcome;
    expect_property(bytes, "ordinary", &outcome);
    ASSERT_EQ(outcome.commands.size(), 6u) << c.describe();
    for (size_t k = 0; k < outcome.commands.size(); ++k) {
      EXPECT_EQ(outcome.exit_codes[k], 0) << outcome.commands[k] << " on " << c.describe();
    }
  }
}

}  // namespace
}  // namespace switchdyn
