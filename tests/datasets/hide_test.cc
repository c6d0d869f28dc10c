#include <gtest/gtest.h>

#include <cmath>

#include "datasets/c3d.h"
#include "datasets/hide.h"
#include "tests/datasets/test_util.h"

namespace switchdyn {
namespace {

using testing_util::expect_input_error;
using testing_util::shared_path;

Sequence markers(int frames, int count) {
  Sequence s;
  s.name = "m";
  s.source = "m.csv";
  s.values = RowMatrix::Random(frames, 3 * count);
  for (int m = 0; m < count; ++m) {
    for (const char* axis : {"_x", "_y", "_z"}) s.columns.push_back("m" + std::to_string(m) + axis);
  }
  return s;
}

void expect_valid_hiding(const Sequence& original, const HiddenSequence& h, double fraction) {
  const long observed = (!original.values.array().isNaN()).count();
  EXPECT_EQ(h.num_observed, observed);
  EXPECT_NEAR(h.hidden_fraction(), fraction, 0.002);
  EXPECT_EQ(h.mask.count(), h.num_hidden);
  for (long f = 0; f < h.mask.rows(); ++f) {
    for (long c = 0; c < h.mask.cols(); ++c) {
      if (h.mask(f, c)) {
        ASSERT_FALSE(std::isnan(original.values(f, c))) << "hid a missing entry";
        ASSERT_TRUE(std::isnan(h.sequence.values(f, c)));
      } else if (!std::isnan(original.values(f, c))) {
        ASSERT_EQ(h.sequence.values(f, c), original.values(f, c));
      }
    }
  }
}

TEST(Hide, HidesTheFractionOfObservedEntriesOnRealGaps) {
  SKIP_WITHOUT_SHARED("c3d/03_rolling.c3d");
  const Sequence rolling = read_c3d(shared_path("c3d/03_rolling.c3d"));
  HideOptions o;
  o.fraction = 0.1;
  o.min_length = 10;
  o.max_length = 60;
  o.seed = 7;
  const HiddenSequence h = hide_entries(rolling, o);
  expect_valid_hiding(rolling, h, 0.1);
  // Whole markers: x, y and z of a marker are hidden together.
  for (long f = 0; f < h.mask.rows(); ++f) {
    for (long m = 0; m < h.mask.cols() / 3; ++m) {
      ASSERT_EQ(h.mask(f, 3 * m), h.mask(f, 3 * m + 1));
      ASSERT_EQ(h.mask(f, 3 * m), h.mask(f, 3 * m + 2));
    }
  }
}

TEST(Hide, GapLengthsStayWithinTheRange) {
  const Sequence s = markers(400, 5);
  HideOptions o;
  o.fraction = 0.05;
  o.min_length = 5;
  o.max_length = 8;
  const HiddenSequence h = hide_entries(s, o);
  expect_valid_hiding(s, h, 0.05);
  // Runs may merge or be cut at the end of the sequence or at the target, never exceed
  // what two overlapping gaps could make here.
  for (long c = 0; c < h.mask.cols(); ++c) {
    long run = 0;
    for (long f = 0; f <= h.mask.rows(); ++f) {
      if (f < h.mask.rows() && h.mask(f, c)) {
        ++run;
        continue;
      }
      EXPECT_LE(run, 16);
      run = 0;
    }
  }
}

TEST(Hide, DeterministicBySeedAndSingleChannelsWithoutTriplets) {
  Sequence s = markers(300, 2);
  s.columns = {"a", "b", "c", "d", "e", "f"};
  HideOptions o;
  o.fraction = 0.2;
  o.min_length = 3;
  o.max_length = 9;
  o.seed = 42;
  const HiddenSequence a = hide_entries(s, o);
  const HiddenSequence b = hide_entries(s, o);
  EXPECT_TRUE((a.mask == b.mask).all());
  o.seed = 43;
  EXPECT_FALSE((hide_entries(s, o).mask == a.mask).all());
  expect_valid_hiding(s, a, 0.2);
  long lone = 0;  // a channel hidden while its neighbour in the old triplet is not
  for (long f = 0; f < a.mask.rows(); ++f) lone += a.mask(f, 0) != a.mask(f, 1);
  EXPECT_GT(lone, 0);
}

TEST(Hide, HiddenEntriesRoundTripThroughCsv) {
  const Sequence s = markers(50, 3);
  HideOptions o;
  o.fraction = 0.1;
  o.max_length = 4;
  const HiddenSequence h = hide_entries(s, o);
  const std::string path = testing_util::write_temp("hidden.csv", "");
  write_hidden_entries(path, s, h.mask);
  EXPECT_EQ(testing_util::read_bytes(path).rfind("frame,channel,value\n", 0), 0u);
  const std::vector<HiddenEntry> entries = read_hidden_entries(path, s);
  ASSERT_EQ(static_cast<long>(entries.size()), h.num_hidden);
  for (const HiddenEntry& e : entries) {
    EXPECT_TRUE(h.mask(e.frame, e.channel));
    EXPECT_EQ(e.value, s.values(e.frame, e.channel));
  }
}

TEST(Hide, RejectsBadOptions) {
  const Sequence s = markers(10, 1);
  HideOptions o;
  o.fraction = 1.0;
  expect_input_error([&] { hide_entries(s, o); }, {"fraction", "[0, 1)"});
  o.fraction = 0.1;
  o.min_length = 5;
  o.max_length = 2;
  expect_input_error([&] { hide_entries(s, o); }, {"gap length"});
}

}  // namespace
}  // namespace switchdyn
