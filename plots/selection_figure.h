#pragma once
// The model-selection figure of `switchdyn select`: one panel per score, the score's mean
// against the number of states S with +/- 1 SE bars, one line per latent dimension K (and lag
// set); in the deciding panel the settings within one (paired) SE of the best ringed thin, the
// recommended one ringed thick, and the reason written beneath. Plain data in, PNG or SVG out.

#include <string>
#include <vector>

namespace switchdyn {

struct SelectionCurve {
  std::string label;  // "K=2", "K=5 lags {1}"
  std::vector<double> states, mean, se;
};

struct SelectionPanel {
  std::string title;       // "held-out ELBO per frame (higher is better)"
  std::vector<SelectionCurve> curves;
  bool deciding = false;   // the panel whose score chose the recommendation
  std::vector<std::vector<bool>> within;  // per curve and point: within one SE of the best (deciding panel)
  int chosen_curve = -1, chosen_point = -1;  // ringed (in every panel)
  int best_curve = -1, best_point = -1;      // marked with a star-like cross in this panel
};

struct SelectionFigure {
  std::string title = "Model selection";
  std::vector<SelectionPanel> panels;
  std::string caption;  // the recommendation and why
  int panel_width = 380, panel_height = 320;
};

void draw_selection(const SelectionFigure& figure, const std::string& path);

}  // namespace switchdyn
