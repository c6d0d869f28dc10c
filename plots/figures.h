#pragma once
// The paper's figures for a user's own data, drawn with cairo into PNG or SVG files (the file
// name's extension chooses). Each figure takes plain data (what the CLI read from the files the
// other commands write) and a path; sizes are in pixels and chosen from the content when 0.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "datasets/sequence.h"

namespace switchdyn {

// InputError unless path ends in .png or .svg (checked before any slow work).
void require_image_path(const std::string& path);

// Segmentation strips (Figs. 3, 5, 7, 8): one bar per sequence, time on x, colour = state;
// human labels, when given, in a second bar beneath with their names written in.
struct SegmentationStrip {
  std::string name;
  std::vector<int> states;           // per frame, the most likely state
  std::vector<std::string> labels;   // per frame; empty: no label bar; "" for an unlabelled frame
};
struct SegmentationFigure {
  std::vector<SegmentationStrip> strips;
  int num_states = 0;      // 0: one more than the largest state seen
  double frame_rate = 0;   // > 0: time axis in seconds, else in frames
  std::string title = "Segmentation";
  int width = 1000;
};
void draw_segmentation(const SegmentationFigure& figure, const std::string& path);

// One-step predictions against the truth with a shaded band of `band_sds` standard deviations
// (Fig. 9), one panel per channel, the state strip along the bottom when states are given.
struct ChannelTrace {
  std::string name;
  Eigen::VectorXd truth, mean, sd;  // same length; NaN where unknown
};
struct PredictionFigure {
  std::vector<ChannelTrace> channels;
  std::vector<int> states;     // per frame; may be empty
  int num_states = 0;
  int first_predicted = 0;     // frames before hold the reconstruction (marked)
  double band_sds = 1.0;
  double frame_rate = 0;
  std::string title = "One-step prediction";
  int width = 1000;
  int panel_height = 170;
};
void draw_prediction(const PredictionFigure& figure, const std::string& path);

// The ELBO and its three terms per round of a fit (the `fit --history` CSV).
struct FitHistory {
  std::vector<double> round, elbo, reconstruction, categorical_kl, gaussian_kl;
};
// Reads round,...,elbo,reconstruction,categorical_kl,gaussian_kl columns (by name) of a CSV.
FitHistory read_fit_history(const std::string& path);
void draw_fit_history(const FitHistory& history, const std::string& title, const std::string& path);

// State-specific flow field (Fig. 2): per state a panel of arrows (where the state's mean
// transition takes each point in one step) and of trajectories rolled out under that state,
// over the data's own path coloured by the inferred state.
struct StateFlowPanel {
  std::vector<Eigen::Vector2d> from, to;       // arrow tails and heads
  std::vector<std::vector<Eigen::Vector2d>> rollouts;
};
struct FlowFigure {
  std::vector<StateFlowPanel> states;
  std::vector<Eigen::Vector2d> data_path;
  std::vector<int> data_states;  // per point of data_path
  std::string x_label = "x", y_label = "y";
  std::string title = "State-specific flow";
  int panel_size = 420;
};
void draw_flow_field(const FlowFigure& figure, const std::string& path);

// Trajectories of generated (or any) motion, one panel per path group (e.g. one `generate`
// file per state). In plane mode two channels are drawn against each other (2-D data such as
// the pendulum); in time mode each chosen channel against the step, one row per channel.
struct TrajectoryPath {
  RowMatrix points;          // steps x channels (the figure's channels)
  std::vector<int> states;   // per step; empty: drawn in the panel's colour
};
struct TrajectoryPanel {
  std::string title;
  std::vector<TrajectoryPath> paths;
  int colour_state = -1;     // >= 0: paths without states drawn in this state's colour
};
struct TrajectoryFigure {
  std::vector<TrajectoryPanel> panels;
  std::vector<std::string> channels;   // names, one per points column
  bool plane = false;                  // two channels, x against y
  int num_states = 0;
  std::string title = "Generated trajectories";
  int panel_width = 420, panel_height = 0;  // 0: square in plane mode, 150 a channel otherwise
};
void draw_trajectories(const TrajectoryFigure& figure, const std::string& path);

}  // namespace switchdyn
