#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "datasets/keypoints.h"
#include "datasets/motion_file.h"
#include "datasets/pickle_columns.h"
#include "datasets/preprocess.h"
#include "tests/datasets/keypoint_fixtures.h"
#include "tests/datasets/test_util.h"

namespace switchdyn {
namespace {

using fixtures::Column;
using testing_util::expect_input_error;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Equal, with NaN equal to NaN.
void expect_same(const RowMatrix& got, const RowMatrix& want) {
  ASSERT_EQ(got.rows(), want.rows());
  ASSERT_EQ(got.cols(), want.cols());
  for (long t = 0; t < got.rows(); ++t) {
    for (long c = 0; c < got.cols(); ++c) {
      if (std::isnan(want(t, c))) EXPECT_TRUE(std::isnan(got(t, c))) << "frame " << t << " column " << c << ": " << got(t, c);
      else EXPECT_EQ(got(t, c), want(t, c)) << "frame " << t << " column " << c;
    }
  }
}

RowMatrix rows(std::initializer_list<std::initializer_list<double>> values) {
  RowMatrix m(static_cast<long>(values.size()), static_cast<long>(values.begin()->size()));
  long t = 0;
  for (const auto& row : values) {
    long c = 0;
    for (double v : row) m(t, c++) = v;
    ++t;
  }
  return m;
}

std::vector<std::vector<double>> as_rows(const RowMatrix& m) {
  std::vector<std::vector<double>> out;
  for (long t = 0; t < m.rows(); ++t) out.emplace_back(m.row(t).data(), m.row(t).data() + m.cols());
  return out;
}

// Single-animal 2-D: snout and tail over four frames. Frame 1's snout was not found (NaN),
// frame 2's tail has likelihood 0.3 (under DeepLabCut's 0.6), frame 3's snout 0.65.
const std::vector<Column> kSingleColumns = {{"", "snout", "x"}, {"", "snout", "y"}, {"", "snout", "likelihood"},
                                            {"", "tail", "x"},  {"", "tail", "y"},  {"", "tail", "likelihood"}};
const RowMatrix kSingleValues = rows({{10.5, 20.25, 0.99, 30, 40, 0.95},
                                      {kNaN, kNaN, kNaN, 31, 41, 0.9},
                                      {12, 22, 0.97, 32.125, 42, 0.3},
                                      {13, 23, 0.65, 33, 43, 0.8}});
// What the reader must give at the default threshold: NaN rows, the 0.3 point masked.
const RowMatrix kSingleMasked = rows({{10.5, 20.25, 30, 40}, {kNaN, kNaN, 31, 41}, {12, 22, kNaN, kNaN}, {13, 23, 33, 43}});

// Two individuals, one body part each frame; m2 is missing in frame 0 and unsure in frame 2.
const std::vector<Column> kMultiColumns = {{"m1", "nose", "x"}, {"m1", "nose", "y"}, {"m1", "nose", "likelihood"},
                                           {"m2", "nose", "x"}, {"m2", "nose", "y"}, {"m2", "nose", "likelihood"}};
const RowMatrix kMultiValues = rows({{1, 2, 0.9, kNaN, kNaN, kNaN}, {3, 4, 0.9, 7, 8, 0.99}, {5, 6, 0.9, 9, 10, 0.1}});

TEST(DeepLabCutCsv, SingleAnimalReadsBackWithNaNRowsAndLowLikelihoodMasked) {
  const std::string text = fixtures::deeplabcut_csv(kSingleColumns, as_rows(kSingleValues));
  ASSERT_TRUE(looks_like_deeplabcut_csv(text));
  EXPECT_FALSE(looks_like_anipose_csv(text));
  const std::vector<Sequence> s = parse_deeplabcut_csv(text, "dir/mouseDLC.csv", KeypointOptions());
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].name, "mouseDLC");
  EXPECT_EQ(s[0].columns, (std::vector<std::string>{"snout_x", "snout_y", "tail_x", "tail_y"}));
  EXPECT_EQ(s[0].frame_rate, 0.0);
  EXPECT_TRUE(s[0].image_coordinates);
  expect_same(s[0].values, kSingleMasked);
}

TEST(DeepLabCutCsv, MinConfidenceMovesTheMask) {
  const std::string text = fixtures::deeplabcut_csv(kSingleColumns, as_rows(kSingleValues));
  KeypointOptions strict;
  strict.min_confidence = 0.7;  // frame 3's snout (0.65) goes too
  const Sequence s = parse_deeplabcut_csv(text, "m.csv", strict).front();
  EXPECT_TRUE(std::isnan(s.values(3, 0)) && std::isnan(s.values(3, 1)));
  EXPECT_EQ(s.values(3, 2), 33);
  KeypointOptions none;
  none.min_confidence = 0;  // every found point kept, the NaN row still missing
  const Sequence all = parse_deeplabcut_csv(text, "m.csv", none).front();
  EXPECT_EQ(all.values(2, 2), 32.125);
  EXPECT_TRUE(std::isnan(all.values(1, 0)));
}

TEST(DeepLabCutCsv, TwoIndividualsAreTwoSequencesOrTheOneNamed) {
  const std::string text = fixtures::deeplabcut_csv(kMultiColumns, as_rows(kMultiValues));
  ASSERT_TRUE(looks_like_deeplabcut_csv(text));
  const std::vector<Sequence> both = parse_deeplabcut_csv(text, "pair.csv", KeypointOptions());
  ASSERT_EQ(both.size(), 2u);
  EXPECT_EQ(both[0].name, "pair_m1");
  EXPECT_EQ(both[1].name, "pair_m2");
  EXPECT_EQ(both[1].columns, (std::vector<std::string>{"nose_x", "nose_y"}));
  expect_same(both[0].values, rows({{1, 2}, {3, 4}, {5, 6}}));
  expect_same(both[1].values, rows({{kNaN, kNaN}, {7, 8}, {kNaN, kNaN}}));
  KeypointOptions pick;
  pick.individual = "m2";
  const std::vector<Sequence> one = parse_deeplabcut_csv(text, "pair.csv", pick);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].name, "pair_m2");
  pick.individual = "m3";
  expect_input_error([&] { parse_deeplabcut_csv(text, "pair.csv", pick); }, {"pair.csv", "no individual named 'm3'", "m1, m2"});
}

TEST(DeepLabCutCsv, ThreeDimensionalWithoutLikelihoodAndLabelledDataIndexColumns) {
  const std::vector<Column> columns = {{"", "a", "x"}, {"", "a", "y"}, {"", "a", "z"}};
  const Sequence s = parse_deeplabcut_csv(fixtures::deeplabcut_csv(columns, {{1, 2, 3}, {4, 5, kNaN}}), "t.csv", KeypointOptions()).front();
  EXPECT_EQ(s.columns, (std::vector<std::string>{"a_x", "a_y", "a_z"}));
  EXPECT_FALSE(s.image_coordinates);
  expect_same(s.values, rows({{1, 2, 3}, {kNaN, kNaN, kNaN}}));
  // CollectedData (human labels): three index columns, no likelihood, empty cells unlabelled.
  const std::string labelled =
      "scorer,,,me,me\nbodyparts,,,ear,ear\ncoords,,,x,y\nlabeled-data,v1,img0.png,5,6\nlabeled-data,v1,img1.png,,\n";
  const Sequence l = parse_deeplabcut_csv(labelled, "CollectedData_me.csv", KeypointOptions()).front();
  expect_same(l.values, rows({{5, 6}, {kNaN, kNaN}}));
}

TEST(DeepLabCutCsv, BadHeadersAndRowsNameTheFileAndLine) {
  const std::string good = fixtures::deeplabcut_csv(kSingleColumns, as_rows(kSingleValues));
  std::string no_coords = good;
  no_coords.replace(no_coords.find("coords"), 6, "coordz");
  expect_input_error([&] { parse_deeplabcut_csv(no_coords, "a.csv", {}); }, {"a.csv:3:", "expected the row 'coords', found 'coordz'"});
  expect_input_error([&] { parse_deeplabcut_csv("scorer,s\nbodyparts,b\n", "b.csv", {}); }, {"b.csv", "'coords'", "end of the file"});
  std::string bad_coord = good;
  bad_coord.replace(bad_coord.find(",likelihood"), 11, ",score");
  expect_input_error([&] { parse_deeplabcut_csv(bad_coord, "c.csv", {}); }, {"c.csv:3:", "column 4", "found 'score'"});
  expect_input_error([&] { parse_deeplabcut_csv("scorer,s,s\nbodyparts,b,b\ncoords,x,x\n0,1,2\n", "d.csv", {}); }, {"d.csv:3:", "'x' twice"});
  expect_input_error([&] { parse_deeplabcut_csv("scorer,s\nbodyparts,b\ncoords,x\n0,1\n", "e.csv", {}); }, {"e.csv", "has no y column"});
  expect_input_error([&] { parse_deeplabcut_csv("scorer,s,s\nbodyparts,b,b\ncoords,x\n0,1\n", "f.csv", {}); },
                     {"f.csv:3:", "has 2 cells, the row 'scorer' 3"});
  expect_input_error([&] { parse_deeplabcut_csv("scorer,s,s\nbodyparts,b,b\ncoords,x,y\n0,1\n", "g.csv", {}); },
                     {"g.csv:4:", "expected 3 values", "found 2"});
  expect_input_error([&] { parse_deeplabcut_csv("scorer,s,s\nbodyparts,b,b\ncoords,x,y\n0,1,zz\n", "h.csv", {}); },
                     {"h.csv:4:", "'b y'", "found 'zz'"});
  expect_input_error([&] { parse_deeplabcut_csv("scorer,s,s\nbodyparts,b,b\ncoords,x,y\n", "i.csv", {}); }, {"i.csv", "no data rows"});
  KeypointOptions pick;
  pick.individual = "m1";
  expect_input_error([&] { parse_deeplabcut_csv(good, "j.csv", pick); }, {"j.csv", "one unnamed individual"});
}

TEST(KeypointCsv, PlainCsvIsNeitherFormat) {
  EXPECT_FALSE(looks_like_deeplabcut_csv("a_x,a_y,a_z\n1,2,3\n"));
  EXPECT_FALSE(looks_like_anipose_csv("a_x,a_y,a_z\n1,2,3\n"));
  EXPECT_FALSE(looks_like_deeplabcut_csv("scorer,b\n1,2\n"));  // a column named scorer
  EXPECT_FALSE(looks_like_anipose_csv("fnum,a_x,a_y,a_z\n0,1,2,3\n"));  // no score or error column
  // And through the dispatcher a plain table keeps every column.
  const std::string path = testing_util::write_temp("plain_fnum.csv", "fnum,a_x,a_y,a_z\n0,1,2,3\n1,4,5,6\n");
  const Sequence s = read_motion_file(path, LoadOptions());
  EXPECT_EQ(s.columns, (std::vector<std::string>{"fnum", "a_x", "a_y", "a_z"}));
}

// anipose: body parts a and b, with the error/ncams/score columns and the alignment columns
// anipose adds; frame 1 of b was not triangulated (NaN), frame 2's b has a low score.
std::string anipose_text() {
  return "a_x,a_y,a_z,a_error,a_ncams,a_score,b_x,b_y,b_z,b_error,b_ncams,b_score,M_00,center_0,fnum\n"
         "1,2,3,0.5,3,0.9,4,5,6,1.5,2,0.8,1,0,0\n"
         "1.5,2.5,3.5,0.4,3,0.95,,,,,0,,1,0,1\n"
         "2,3,4,0.3,3,0.9,7,8,9,9.5,2,0.2,1,0,2\n";
}

TEST(AniposeCsv, ReadsBodyPartsOnlyAndMasksByScore) {
  const std::string text = anipose_text();
  ASSERT_TRUE(looks_like_anipose_csv(text));
  EXPECT_FALSE(looks_like_deeplabcut_csv(text));
  const Sequence s = parse_anipose_csv(text, "pose-3d/session1.csv", KeypointOptions()).front();
  EXPECT_EQ(s.name, "session1");
  EXPECT_EQ(s.columns, (std::vector<std::string>{"a_x", "a_y", "a_z", "b_x", "b_y", "b_z"}));
  EXPECT_FALSE(s.image_coordinates);
  expect_same(s.values, rows({{1, 2, 3, 4, 5, 6}, {1.5, 2.5, 3.5, kNaN, kNaN, kNaN}, {2, 3, 4, 7, 8, 9}}));
  KeypointOptions strict;
  strict.min_confidence = 0.5;
  const Sequence m = parse_anipose_csv(text, "s.csv", strict).front();
  EXPECT_TRUE(std::isnan(m.values(2, 3)));
  EXPECT_EQ(m.values(2, 0), 2);
}

TEST(AniposeCsv, BadFilesNameTheProblem) {
  expect_input_error([&] { parse_anipose_csv("a_x,a_y,a_score\n1,2,3\n", "n.csv", {}); }, {"n.csv:1:", "no column 'fnum'"});
  expect_input_error([&] { parse_anipose_csv("a_x,a_y,a_score,fnum\n1,2,3,0\n", "z.csv", {}); }, {"z.csv:1:", "has no z column"});
  expect_input_error([&] { parse_anipose_csv("a_x,a_y,a_z,a_score,fnum\n1,2,3,1,0\n1,2,3,1,5\n", "g.csv", {}); },
                     {"g.csv:3:", "expected frame 1", "found 5"});
  expect_input_error([&] { parse_anipose_csv("a_x,a_y,a_z,a_score,fnum\n1,2,3,1\n", "w.csv", {}); }, {"w.csv:2:", "expected 5 values"});
  expect_input_error([&] { parse_anipose_csv("a_x,a_y,a_z,a_score,fnum\n", "e.csv", {}); }, {"e.csv", "no data rows"});
}

TEST(PickledColumns, ReadsWhatPandasWroteAndRefusesTheRest) {
  // values_block_0_kind of a two-animal frame as pandas 1.5.3 / PyTables 3.7 wrote it.
  const std::string written =
      "(lp0\n(VDLC_x\np1\nVm1\np2\nVsnout\np3\nVx\np4\ntp5\na(g1\ng2\ng3\nVy\np6\ntp7\na(g1\nVm2\np8\ng3\ng4\ntp9\na.";
  const auto columns = parse_pickled_column_tuples(written, "t");
  ASSERT_EQ(columns.size(), 3u);
  EXPECT_EQ(columns[1], (std::vector<std::string>{"DLC_x", "m1", "snout", "y"}));
  EXPECT_EQ(columns[2], (std::vector<std::string>{"DLC_x", "m2", "snout", "x"}));
  EXPECT_EQ(parse_pickled_column_tuples("(lp0\n(Vna\\u00efve\np1\ntp2\na.", "u")[0][0], "na\xc3\xafve");
  EXPECT_EQ(parse_pickled_column_tuples(fixtures::pickled_columns({{"s", "b", "x"}, {"s", "b", "y"}}), "f")[1][2], "y");
  expect_input_error([] { parse_pickled_column_tuples("\x80\x04K\x01.", "p.h5: attribute k"); }, {"p.h5: attribute k", "protocol 4"});
  expect_input_error([] { parse_pickled_column_tuples("(lp0\ncos\nsystem\n.", "q"); }, {"q: byte 5", "opcode 'c'"});
  expect_input_error([] { parse_pickled_column_tuples("(lp0\n(Vx\n", "r"); }, {"r", "truncated"});
  expect_input_error([] { parse_pickled_column_tuples("(lp0\ng7\n.", "s"); }, {"s", "never PUT"});
  // A list copied into itself doubles at each GET: the budget stops it.
  std::string doubling = "(lp0\n";
  for (int k = 0; k < 40; ++k) doubling += "g0\nap0\n";
  expect_input_error([&] { parse_pickled_column_tuples(doubling + ".", "d"); }, {"d", "more than"});
}

TEST(KeypointFiles, DispatchRequiresTheFrameRateAndAppliesJointsToPairs) {
  const std::string path = testing_util::write_temp("walk_dlc.csv", fixtures::deeplabcut_csv(kSingleColumns, as_rows(kSingleValues)));
  LoadOptions options;
  expect_input_error([&] { load_motion_sequences(path, options); }, {"walk_dlc.csv", "DeepLabCut file does not store", "--fps"});
  options.preprocess.fps = 25;
  options.preprocess.keep = {"tail"};
  const Sequence s = load_motion_file(path, options);
  EXPECT_EQ(s.frame_rate, 25);
  EXPECT_EQ(s.columns, (std::vector<std::string>{"tail_x", "tail_y"}));
  EXPECT_TRUE(s.image_coordinates);
  expect_same(s.values, kSingleMasked.rightCols(2));
  const std::string pair = testing_util::write_temp("pair.csv", fixtures::deeplabcut_csv(kMultiColumns, as_rows(kMultiValues)));
  LoadOptions plain;
  plain.preprocess.fps = 30;
  EXPECT_EQ(load_motion_sequences(pair, plain).size(), 2u);
  expect_input_error([&] { load_motion_file(pair, plain); }, {"pair.csv", "holds 2 individuals (pair_m1, pair_m2)", "--individual"});
}

TEST(KeypointFiles, FolderWithBothTheCsvAndTheH5OfOneAnalysisIsAnError) {
  const std::string folder = testing_util::temp_dir() + "/twins";
  std::filesystem::create_directories(folder);
  testing_util::write_temp("twins/v1DLC.csv", "x\n1\n");
  testing_util::write_temp("twins/v1DLC.h5", "not read");
  expect_input_error([&] { expand_motion_paths({folder}); }, {"twins", "both v1DLC.h5 and v1DLC.csv"});
}

#ifdef SWITCHDYN_HAVE_HDF5

TEST(Hdf5, BuildHasHdf5) { EXPECT_TRUE(hdf5_supported()); }

fixtures::SleapArrays two_flies() {
  fixtures::SleapArrays a;
  a.nodes = {"head", "thorax"};
  a.track_names = {"fly0", "fly1"};
  // [track][frame][node]; fly1 is absent in frame 1 (NaN, occupancy 0), its head unsure in frame 2.
  a.xy = {{{{{1, 2}}, {{3, 4}}}, {{{5, 6}}, {{7, 8}}}, {{{9, 10}}, {{11, 12}}}},
          {{{{21, 22}}, {{23, 24}}}, {{{kNaN, kNaN}}, {{kNaN, kNaN}}}, {{{29, 30}}, {{31, 32}}}}};
  a.scores = {{{0.9, 0.8}, {0.9, 0.8}, {0.9, 0.8}}, {{0.7, 0.6}, {kNaN, kNaN}, {0.05, 0.6}}};
  a.occupancy = {{1, 1}, {1, 0}, {1, 1}};
  return a;
}

TEST(Sleap, AnalysisFileReadsBackPerTrack) {
  const std::string path = testing_util::temp_dir() + "/flies.analysis.h5";
  fixtures::write_sleap(path, two_flies());
  const std::vector<Sequence> s = read_keypoint_hdf5(path, KeypointOptions());
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].name, "flies.analysis_fly0");
  EXPECT_EQ(s[1].columns, (std::vector<std::string>{"head_x", "head_y", "thorax_x", "thorax_y"}));
  EXPECT_TRUE(s[0].image_coordinates);
  expect_same(s[0].values, rows({{1, 2, 3, 4}, {5, 6, 7, 8}, {9, 10, 11, 12}}));
  // SLEAP's default 0 keeps the unsure head; the tracker's NaN stays missing.
  expect_same(s[1].values, rows({{21, 22, 23, 24}, {kNaN, kNaN, kNaN, kNaN}, {29, 30, 31, 32}}));
  KeypointOptions options;
  options.min_confidence = 0.1;
  options.individual = "fly1";
  const std::vector<Sequence> one = read_keypoint_hdf5(path, options);
  ASSERT_EQ(one.size(), 1u);
  expect_same(one[0].values, rows({{21, 22, 23, 24}, {kNaN, kNaN, kNaN, kNaN}, {kNaN, kNaN, 31, 32}}));
}

TEST(Sleap, OccupancyZeroIsMissingAndAnUntrackedFileIsOneSequence) {
  fixtures::SleapArrays a = two_flies();
  a.occupancy = {{1, 1}, {1, 1}, {0, 1}};  // fly0 not in frame 2 although points were left
  const std::string path = testing_util::temp_dir() + "/occ.h5";
  fixtures::write_sleap(path, a);
  EXPECT_TRUE(read_keypoint_hdf5(path, KeypointOptions())[0].values.row(2).array().isNaN().all());
  fixtures::SleapArrays single = two_flies();
  single.xy.resize(1);
  single.scores.resize(1);
  single.track_names.clear();
  single.occupancy = {{1}, {1}, {1}};
  const std::string one = testing_util::temp_dir() + "/single.h5";
  fixtures::write_sleap(one, single);
  const std::vector<Sequence> s = read_keypoint_hdf5(one, KeypointOptions());
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].name, "single");
}

TEST(Sleap, MissingDatasetsAndMismatchedShapesAreErrors) {
  const std::string dir = testing_util::temp_dir();
  fixtures::write_sleap(dir + "/no_names.h5", two_flies(), {"node_names"});
  expect_input_error([&] { read_keypoint_hdf5(dir + "/no_names.h5", {}); }, {"no_names.h5: no dataset 'node_names'"});
  fixtures::SleapArrays three = two_flies();
  three.nodes.push_back("abdomen");
  fixtures::write_sleap(dir + "/names.h5", three);
  expect_input_error([&] { read_keypoint_hdf5(dir + "/names.h5", {}); }, {"names.h5: dataset 'node_names' has 3 names, but 'tracks' has 2 nodes"});
  fixtures::write_sleap(dir + "/no_tracks.h5", two_flies(), {"tracks"});
  expect_input_error([&] { read_keypoint_hdf5(dir + "/no_tracks.h5", {}); }, {"no_tracks.h5", "neither a SLEAP analysis file"});
  // point_scores of the wrong shape
  {
    fixtures::write_sleap(dir + "/scores.h5", two_flies(), {"point_scores"});
    const hid_t file = H5Fopen((dir + "/scores.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    fixtures::write_numbers(file, "point_scores", {2, 2, 4}, std::vector<double>(16, 1.0));
    H5Fclose(file);
  }
  expect_input_error([&] { read_keypoint_hdf5(dir + "/scores.h5", {}); }, {"scores.h5: dataset 'point_scores' has shape (2, 2, 4), expected (2, 2, 3)"});
  testing_util::write_temp("text.h5", "not hdf5 at all\n");
  expect_input_error([&] { read_keypoint_hdf5(dir + "/text.h5", {}); }, {"text.h5: not an HDF5 file"});
}

TEST(DeepLabCutHdf5, TableReadsBackLikeItsCsv) {
  const std::string path = testing_util::temp_dir() + "/mouseDLC_table.h5";
  fixtures::write_deeplabcut_table(path, kSingleColumns, as_rows(kSingleValues));
  const std::vector<Sequence> s = read_keypoint_hdf5(path, KeypointOptions());
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].columns, (std::vector<std::string>{"snout_x", "snout_y", "tail_x", "tail_y"}));
  expect_same(s[0].values, kSingleMasked);
  const std::string pair = testing_util::temp_dir() + "/pair.h5";
  fixtures::write_deeplabcut_table(pair, kMultiColumns, as_rows(kMultiValues));
  const std::vector<Sequence> both = read_keypoint_hdf5(pair, KeypointOptions());
  ASSERT_EQ(both.size(), 2u);
  EXPECT_EQ(both[1].name, "pair_m2");
  expect_same(both[1].values, rows({{kNaN, kNaN}, {7, 8}, {kNaN, kNaN}}));
}

TEST(DeepLabCutHdf5, BadTablesAreErrors) {
  const std::string dir = testing_util::temp_dir();
  fixtures::write_deeplabcut_table(dir + "/short.h5", kSingleColumns, as_rows(kSingleValues),
                                   fixtures::pickled_columns({{"s", "snout", "x"}, {"s", "snout", "y"}}));
  expect_input_error([&] { read_keypoint_hdf5(dir + "/short.h5", {}); }, {"short.h5", "names 2 columns, but its rows hold 6 values"});
  fixtures::write_deeplabcut_table(dir + "/levels.h5", {{"", "a", "x"}}, {{1}}, fixtures::pickled_columns({{"s", "a"}}));
  expect_input_error([&] { read_keypoint_hdf5(dir + "/levels.h5", {}); }, {"levels.h5", "column 1 has 2 names"});
  fixtures::write_deeplabcut_table(dir + "/coord.h5", {{"", "a", "x"}, {"", "a", "q"}}, {{1, 2}});
  expect_input_error([&] { read_keypoint_hdf5(dir + "/coord.h5", {}); }, {"coord.h5: table column 2", "found 'q'"});
  fixtures::write_deeplabcut_table(dir + "/proto.h5", {{"", "a", "x"}}, {{1}}, "\x80\x02]q\x00.");
  expect_input_error([&] { read_keypoint_hdf5(dir + "/proto.h5", {}); }, {"proto.h5: attribute df_with_missing/table.values_block_0_kind", "protocol 2"});
}

#else

TEST(Hdf5, BuildWithoutHdf5SaysSo) {
  EXPECT_FALSE(hdf5_supported());
  expect_input_error([] { read_keypoint_hdf5("x.h5", {}); }, {"x.h5", "built without HDF5"});
}

#endif

}  // namespace
}  // namespace switchdyn
