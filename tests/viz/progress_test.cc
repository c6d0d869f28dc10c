// Progress lines: in place on a terminal, throttled plain lines elsewhere, nothing when quiet.

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "tools/progress.h"

namespace switchdyn {
namespace {

std::string run(ProgressOptions options, int rounds, double seconds_per_round) {
  std::FILE* stream = std::tmpfile();
  options.stream = stream;
  {
    ProgressPrinter printer(options);
    ElboTerms terms;
    terms.reconstruction = -50;
    terms.observed = 100;
    for (int r = 1; r <= rounds; ++r) printer.update(r, terms, r * seconds_per_round);
  }
  std::rewind(stream);
  std::string text;
  for (int c; (c = std::fgetc(stream)) != EOF;) text += static_cast<char>(c);
  std::fclose(stream);
  return text;
}

TEST(Progress, LineNamesRoundElboElapsedAndTimeLeft) {
  const std::string line = ProgressPrinter::format_line("fit", 10, 40, -1.25, 5.0, estimate_seconds_left(10, 40, 5.0));
  EXPECT_NE(line.find("round 10/40"), std::string::npos) << line;
  EXPECT_NE(line.find("ELBO/entry -1.25000"), std::string::npos) << line;
  EXPECT_NE(line.find("elapsed 5.0 s"), std::string::npos) << line;
  EXPECT_NE(line.find("~15.0 s left"), std::string::npos) << line;
}

TEST(Progress, TerminalRewritesOneLine) {
  ProgressOptions options;
  options.terminal = 1;
  options.max_rounds = 5;
  const std::string text = run(options, 5, 0.01);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\r'), 5);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1);  // ended once
  EXPECT_NE(text.find("round 5/5"), std::string::npos);
}

TEST(Progress, LogModeThrottlesButKeepsTheLastRound) {
  ProgressOptions options;
  options.terminal = 0;
  options.max_rounds = 100;
  const std::string text = run(options, 50, 0.1);  // 5 s of rounds at one line a second
  EXPECT_EQ(text.find('\r'), std::string::npos);
  const long lines = std::count(text.begin(), text.end(), '\n');
  EXPECT_GE(lines, 5);
  EXPECT_LE(lines, 7);
  EXPECT_NE(text.find("round 50/100"), std::string::npos) << text;
}

TEST(Progress, QuietPrintsNothing) {
  ProgressOptions options;
  options.quiet = true;
  options.terminal = 1;
  EXPECT_EQ(run(options, 10, 0.5), "");
}

}  // namespace
}  // namespace switchdyn
