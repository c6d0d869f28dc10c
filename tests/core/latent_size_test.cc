// The latent size chosen from the data when the user gives none.
#include "solvers/train/latent_size.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace switchdyn {
namespace {

// T frames of D channels that mix `rank` independent sinusoids of decreasing size, plus noise.
Sequence mixed_sources(int frames, int channels, int rank, double noise_sd, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd mixing(rank, channels);
  for (int r = 0; r < rank; ++r) {
    for (int c = 0; c < channels; ++c) mixing(r, c) = normal(rng);
  }
  Sequence s;
  s.values = RowMatrix::Zero(frames, channels);
  for (int t = 0; t < frames; ++t) {
    for (int r = 0; r < rank; ++r) s.values.row(t) += std::sin(0.05 * (r + 1) * t + r) * mixing.row(r);
    for (int c = 0; c < channels; ++c) s.values(t, c) += noise_sd * normal(rng);
  }
  for (int c = 0; c < channels; ++c) s.columns.push_back("c" + std::to_string(c));
  return s;
}

TEST(LatentSize, FollowsTheNumberOfSourcesInTheData) {
  const LatentSizeChoice choice =
      choose_latent_dim({mixed_sources(600, 24, 4, 0.01, 1)}, NormalizationMode::kChannelMeanGlobalScale);
  EXPECT_EQ(choice.latent_dim, 4);
  EXPECT_EQ(choice.components, 4);
  EXPECT_GE(choice.explained, 0.95);
  EXPECT_NE(choice.explanation().find("K=4 from the data"), std::string::npos) << choice.explanation();
}

TEST(LatentSize, StaysWithinItsBounds) {
  // One source: at least two dimensions (the pendulum's angle and velocity need two).
  const LatentSizeChoice one = choose_latent_dim({mixed_sources(400, 12, 1, 0.001, 2)}, NormalizationMode::kChannelMeanGlobalScale);
  EXPECT_EQ(one.components, 1);
  EXPECT_EQ(one.latent_dim, 2);
  EXPECT_NE(one.explanation().find("at least 2"), std::string::npos) << one.explanation();
  // Noise in 40 channels: every component counts, capped at 10.
  const LatentSizeChoice noise = choose_latent_dim({mixed_sources(400, 40, 0, 1.0, 3)}, NormalizationMode::kChannelMeanGlobalScale);
  EXPECT_GT(noise.components, 10);
  EXPECT_EQ(noise.latent_dim, 10);
  EXPECT_NE(noise.explanation().find("at most 10"), std::string::npos) << noise.explanation();
  // Never more dimensions than channels.
  const LatentSizeChoice narrow = choose_latent_dim({mixed_sources(200, 1, 1, 0.01, 4)}, NormalizationMode::kChannelMeanGlobalScale);
  EXPECT_EQ(narrow.latent_dim, 1);
}

TEST(LatentSize, MissingEntriesAndSeveralSequences) {
  Sequence a = mixed_sources(300, 15, 3, 0.01, 5), b = mixed_sources(300, 15, 3, 0.01, 5);
  for (int t = 40; t < 90; ++t) a.values.block(t, 0, 1, 3).setConstant(std::numeric_limits<double>::quiet_NaN());
  const LatentSizeChoice choice = choose_latent_dim({a, b}, NormalizationMode::kChannelMeanGlobalScale);
  EXPECT_EQ(choice.latent_dim, 3);
}

TEST(LatentSize, RefusesSequencesOfOtherChannels) {
  EXPECT_THROW(choose_latent_dim({mixed_sources(100, 6, 2, 0.01, 6), mixed_sources(100, 5, 2, 0.01, 7)},
                                 NormalizationMode::kChannelMeanGlobalScale),
               std::invalid_argument);
}

}  // namespace
}  // namespace switchdyn
