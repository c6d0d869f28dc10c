#pragma once
// Gap fills that read the other markers, the motion lab's baselines beside the channel-by-channel
// interpolations of gap_filling.h. A marker is `width` consecutive channels (3 for x/y/z
// triplets); it is missing in a frame where any of its channels is. Only missing entries are
// written; where a method has nothing to go on (no marker observed through the gap, too few
// frames to learn from) the entry stays NaN, for the caller's fallback.

#include <limits>
#include <vector>

#include "datasets/sequence.h"

namespace switchdyn {

// A run of frames [first, last] over which one marker is missing.
struct MarkerGap {
  long marker = 0;
  long first = 0, last = 0;
  long length() const { return last - first + 1; }
};
std::vector<MarkerGap> marker_gaps(const RowMatrix& data, int width);

// Principal component regression on the other markers, after Gløersen & Federolf (2016, PLoS
// ONE 11(3): e0152616): per gap, the markers observed throughout it are the predictors; on the
// frames where the gap's marker and its predictors are all observed, each frame is taken relative
// to its predictors' centroid (the body's travel through the room is no pattern between markers)
// and the channels are standardised, and the principal components of that matrix (N) and of the same with the gap's
// marker zeroed (N0) are related by a least-squares map of their scores, T = T0 B. In the gap,
// the zeroed frame's scores t0 give t = t0 B and the frame N = t Vᵀ, whose marker columns are the
// fill. Components: the fewest explaining `variance_kept` of N0's variance.
struct PcaRegressionOptions {
  double variance_kept = 0.99;
  // Fewer training frames than this and the predictors observed least often are dropped; none
  // left: the gap stays NaN.
  int min_training_frames = 10;
  // ... or than this share of the frames that hold the gap's marker.
  double min_training_share = 0.5;
  // At most this many predictors, those whose distance to the gap's marker varies least (the
  // paper uses every marker).
  int max_predictors = std::numeric_limits<int>::max();
};
RowMatrix fill_pca_regression(const RowMatrix& data, int width, const PcaRegressionOptions& options = {});

// Rigid-body fill (the labs' "rigid body" / "pattern" fill): the `donors` markers whose distance
// to the gap's marker varies least over the recording, among those observed through the gap and
// at its edges, carry the marker's position at each edge into the gap by their rigid motion
// (Kabsch, each donor weighted; with fewer than three donors, their weighted centroid's
// translation); the carries from the two edges are blended linearly across the gap. Needs x/y/z
// triplets (width 3). The defaults are the labs' fill: three donors, equally weighted.
struct RigidBodyOptions {
  int donors = 3;
  // Donor i weighted by (s_min / s_i)^rigidity_power in the least-squares rigid motion, s_i the
  // sd of its distance to the gap's marker and s_min the least of them; 0: equal weights.
  double rigidity_power = 0;
};
// Every marker as a donor, weighted by the fourth power of its rigidity (the combined imputer's
// candidate): more donors average out the noise and the loose ones, which a few equally weighted
// donors cannot, count little. Measured against powers 0-5 and 3-20 donors on rolling, 85_02 and
// HDM05 (docs/results.md).
inline RigidBodyOptions rigidity_weighted_donors() {
  RigidBodyOptions o;
  o.donors = std::numeric_limits<int>::max();
  o.rigidity_power = 4;
  return o;
}
RowMatrix fill_rigid_body(const RowMatrix& data, const RigidBodyOptions& options = {});

// Soft inter-marker distance constraints on a fill, after Tits, Tilmanne and Dutoit (2018, PLoS
// ONE 13(7): e0199744), who impose a skeleton's distances on their averaged recovery: in each
// frame where a marker is missing (all three channels), its filled position p0, of sd sigma (the
// fill's), is moved to the p minimising
//   |p - p0|^2 / sigma^2 + sum_j (|p - q_j| - d_j)^2 / (n s_j^2)
// over the n <= `neighbours` markers q_j observed in that frame whose distance to it varies least
// (sd s_j over the recording, median d_j); Gauss-Newton from p0. The n constraints count as one
// (each 1/n of its precision) because their errors are not independent: the neighbours of a
// marker move with one segment. The sd becomes the Gauss-Newton posterior's, sqrt(diag H^-1).
// Entries observed in `gappy`, and missing markers without neighbours or with a NaN or zero-sd
// fill, are left as they are.
struct DistanceConstraintOptions {
  int neighbours = 6;
  int iterations = 10;
};
struct ConstrainedFill {
  RowMatrix mean, sd;
};
ConstrainedFill constrain_marker_distances(const RowMatrix& gappy, const RowMatrix& filled, const RowMatrix& sd,
                                           const DistanceConstraintOptions& options = {});

}  // namespace switchdyn
