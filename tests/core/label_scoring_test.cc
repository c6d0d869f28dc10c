// Scores of a segmentation against per-frame labels, and reading the labels files.

#include "solvers/evaluate/label_scoring.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "datasets/errors.h"
#include "datasets/frame_labels.h"
#include "solvers/evaluate/metrics.h"

namespace switchdyn {
namespace {

constexpr int U = kUnlabelled;

TEST(LabelScoring, PerfectSegmentationUnderRenamedStatesScoresOne) {
  const std::vector<std::vector<int>> labels = {{0, 0, 1, 1, 1, 2, 2}, {2, 2, 0, 0}};
  const std::vector<std::vector<int>> states = {{1, 1, 2, 2, 2, 0, 0}, {0, 0, 1, 1}};  // 0->1, 1->2, 2->0
  const LabelScores s = score_against_labels(states, labels, 3, 3, 0);
  EXPECT_EQ(s.scored_frames, 11);
  EXPECT_DOUBLE_EQ(s.matched_accuracy, 1.0);
  EXPECT_NEAR(s.nmi, 1.0, 1e-12);
  EXPECT_EQ(s.boundaries.predicted, 3);
  EXPECT_EQ(s.boundaries.actual, 3);
  EXPECT_DOUBLE_EQ(s.boundaries.f1, 1.0);
  EXPECT_EQ(s.label_of_state, (std::vector<int>{2, 0, 1}));
}

// By hand: confusion [[2,1,1],[0,3,1],[0,0,2]]; the best one-to-one matching is the diagonal,
// 7 of 10 frames. State changes at 3, 7, 9; label changes at 2, 6.
TEST(LabelScoring, HandComputedConfusionAccuracyAndBoundaries) {
  const std::vector<int> states = {0, 0, 0, 1, 1, 1, 1, 2, 2, 0};
  const std::vector<int> labels = {0, 0, 1, 1, 1, 1, 2, 2, 2, 2};
  const LabelScores s = score_against_labels({states}, {labels}, 3, 3, 1);
  Eigen::MatrixXi expected(3, 3);
  expected << 2, 1, 1, 0, 3, 1, 0, 0, 2;
  EXPECT_EQ(s.confusion, expected);
  EXPECT_DOUBLE_EQ(s.matched_accuracy, 0.7);
  EXPECT_DOUBLE_EQ(s.matched_accuracy, matched_accuracy(states, labels, 3, 3));
  EXPECT_EQ(s.label_of_state, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(s.boundaries.hits, 2);
  EXPECT_DOUBLE_EQ(s.boundaries.precision, 2.0 / 3);
  EXPECT_DOUBLE_EQ(s.boundaries.recall, 1.0);
  EXPECT_DOUBLE_EQ(s.boundaries.f1, 0.8);
  const LabelScores exact = score_against_labels({states}, {labels}, 3, 3, 0);
  EXPECT_EQ(exact.boundaries.hits, 0);
  EXPECT_DOUBLE_EQ(exact.boundaries.f1, 0.0);
}

TEST(LabelScoring, BoundaryToleranceIsInclusiveAndOneToOne) {
  // State change at 5, label change at 8: 3 frames apart.
  const std::vector<int> states = {0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1};
  const std::vector<int> labels = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1};
  EXPECT_EQ(score_boundaries(states, labels, 3).hits, 1) << "just inside";
  EXPECT_EQ(score_boundaries(states, labels, 2).hits, 0) << "just outside";
  // Two state changes (4, 6) around one label change (5): one hit, one false alarm.
  const BoundaryScore doubled = score_boundaries({0, 0, 0, 0, 1, 1, 0, 0}, {0, 0, 0, 0, 0, 1, 1, 1}, 1);
  EXPECT_EQ(doubled.hits, 1);
  EXPECT_DOUBLE_EQ(doubled.precision, 0.5);
  EXPECT_DOUBLE_EQ(doubled.recall, 1.0);
  // State changes 3, 5 and label changes 4, 7 (tolerance 2): closest first pairs 3-4 and 5-7,
  // where taking 5-4 first would leave 3 unmatched.
  const BoundaryScore closest = score_boundaries({0, 0, 0, 1, 1, 0, 0, 0, 0}, {0, 0, 0, 0, 1, 1, 1, 0, 0}, 2);
  EXPECT_EQ(closest.hits, 2);
  // State changes 3, 6 and label changes 5, 8 (tolerance 2): 6-5 (1 frame) is taken first,
  // leaving 3 and 8 unmatched; greedy by distance, not the largest matching.
  const BoundaryScore by_distance = score_boundaries({0, 0, 0, 1, 1, 1, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 1, 1, 1, 0, 0}, 2);
  EXPECT_EQ(by_distance.hits, 1);
  // No change on either side is a perfect score; changes on one side only score F1 0.
  EXPECT_DOUBLE_EQ(score_boundaries({1, 1, 1}, {0, 0, 0}, 0).f1, 1.0);
  EXPECT_DOUBLE_EQ(score_boundaries({1, 1, 1}, {0, 1, 1}, 5).f1, 0.0);
  EXPECT_DOUBLE_EQ(score_boundaries({0, 1, 1}, {0, 0, 0}, 5).f1, 0.0);
}

TEST(LabelScoring, MoreStatesThanLabelsLeavesAStateUnmatched) {
  const LabelScores s = score_against_labels({{0, 0, 1, 1, 2, 2}}, {{0, 0, 1, 1, 1, 1}}, 3, 2, 0);
  EXPECT_DOUBLE_EQ(s.matched_accuracy, 4.0 / 6);
  EXPECT_EQ(s.label_of_state[0], 0);
  EXPECT_EQ(std::count(s.label_of_state.begin(), s.label_of_state.end(), -1), 1);
  EXPECT_EQ(std::count(s.label_of_state.begin(), s.label_of_state.end(), 1), 1);
}

TEST(LabelScoring, MoreLabelsThanStatesLeavesALabelUnmatched) {
  const LabelScores s = score_against_labels({{0, 0, 0, 1, 1, 1}}, {{0, 0, 1, 2, 2, 2}}, 2, 3, 0);
  EXPECT_DOUBLE_EQ(s.matched_accuracy, 5.0 / 6);
  EXPECT_EQ(s.label_of_state, (std::vector<int>{0, 2}));
  EXPECT_EQ(s.confusion.rows(), 2);
  EXPECT_EQ(s.confusion.cols(), 3);
}

TEST(LabelScoring, StateWithoutSharedFramesHasNoLabel) {
  // State 2 is never used: the assignment pairs it with label 2, which it shares no frame with.
  const LabelScores s = score_against_labels({{0, 0, 1, 1}}, {{0, 0, 1, 2}}, 3, 3, 0);
  EXPECT_EQ(s.label_of_state[2], -1);
  EXPECT_DOUBLE_EQ(s.matched_accuracy, 0.75);
}

TEST(LabelScoring, UnlabelledFramesAreLeftOut) {
  // Counted, frames 1 and 3 would cost accuracy; the state change at 2 lies between two
  // unlabelled frames and is not a boundary.
  const LabelScores s = score_against_labels({{0, 1, 1, 0, 0}}, {{0, U, U, U, 0}}, 2, 1, 0);
  EXPECT_EQ(s.scored_frames, 2);
  EXPECT_EQ(s.confusion.sum(), 2);
  EXPECT_DOUBLE_EQ(s.matched_accuracy, 1.0);
  EXPECT_EQ(s.boundaries.predicted, 0);
  EXPECT_EQ(s.boundaries.actual, 0);
  const LabelScores none = score_against_labels({{0, 1}}, {{U, U}}, 2, 1, 0);
  EXPECT_EQ(none.scored_frames, 0);
  EXPECT_TRUE(std::isnan(none.matched_accuracy));
}

TEST(LabelScoring, MismatchedLengthsAreAProgrammingError) {
  EXPECT_THROW(score_against_labels({{0, 1}}, {{0}}, 2, 1, 0), std::invalid_argument);
  EXPECT_THROW(score_against_labels({{0, 5}}, {{0, 0}}, 2, 1, 0), std::invalid_argument);
}

// --- Reading labels files. ---------------------------------------------------------------------

std::string write_text(const std::string& name, const std::string& text) {
  const std::string dir = std::string(SWITCHDYN_TEST_TMP) + "/labels";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(FrameLabels, NamesMapToTheSameIdsAcrossFiles) {
  LabelSet set;
  const std::vector<int> first = read_label_column(write_text("walk.csv", "label\nwalk\nrun\r\nwalk\n"), &set);
  const std::vector<int> second = read_label_column(write_text("run.csv", "behaviour\nrun\n\n\"sit\"\n"), &set);
  EXPECT_EQ(first, (std::vector<int>{0, 1, 0}));
  EXPECT_EQ(second, (std::vector<int>{1, U, 2}));
  EXPECT_EQ(set.names, (std::vector<std::string>{"walk", "run", "sit"}));
}

TEST(FrameLabels, IntegerLabelsAreNamedByTheirValue) {
  LabelSet set;
  const std::vector<int> ids = read_label_column(write_text("ints.csv", "label\n3\n07\n+7\n 3 \n"), &set);
  EXPECT_EQ(ids, (std::vector<int>{0, 1, 1, 0}));
  EXPECT_EQ(set.names, (std::vector<std::string>{"3", "7"}));
}

void expect_input_error(const std::string& path, const std::string& fragment) {
  LabelSet set;
  try {
    read_label_column(path, &set);
    FAIL() << path << ": no error, expected '" << fragment << "'";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(FrameLabels, BadFilesNameTheFileAndLine) {
  expect_input_error(std::string(SWITCHDYN_TEST_TMP) + "/labels/nope.csv", "nope.csv: no such file");
  expect_input_error(write_text("empty.csv", "\n\n"), "empty.csv: empty file");
  expect_input_error(write_text("no_header.csv", "1\n2\n"), "no_header.csv:1: header: expected a column name");
  expect_input_error(write_text("wide_header.csv", "label,frame\nwalk,0\n"), "wide_header.csv:1: header: expected one column");
  expect_input_error(write_text("two_columns.csv", "label\nwalk\nrun,2\n"), "two_columns.csv:3: row: expected one column (a label per frame), found 2");
}

TEST(FrameLabels, CountMustMatchTheSequence) {
  EXPECT_NO_THROW(check_label_count("labels.csv", {0, 1}, "walk", 2));
  try {
    check_label_count("labels.csv", std::vector<int>(120, 0), "walk", 118);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("labels.csv: 120 labels, but sequence walk has 118 frames"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace switchdyn
