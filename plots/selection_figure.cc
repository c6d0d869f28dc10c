#include "plots/selection_figure.h"

#include <algorithm>
#include <cmath>

#include "datasets/errors.h"
#include "plots/canvas.h"
#include "plots/palette.h"

namespace switchdyn {
namespace {

const Rgb kInk = Rgb::from_hex(0x222222);
const Rgb kChosen = Rgb::from_hex(0xd62728);

// The caption, broken into lines of at most `width` pixels.
std::vector<std::string> wrap(Canvas& canvas, const std::string& text, double width, double size) {
  std::vector<std::string> lines;
  std::string line, word;
  auto flush_word = [&]() {
    if (word.empty()) return;
    const std::string candidate = line.empty() ? word : line + " " + word;
    if (!line.empty() && canvas.text_width(candidate, size) > width) {
      lines.push_back(line);
      line = word;
    } else {
      line = candidate;
    }
    word.clear();
  };
  for (char c : text) {
    if (c == ' ') flush_word();
    else word += c;
  }
  flush_word();
  if (!line.empty()) lines.push_back(line);
  return lines;
}

// An unfilled circle in the recommendation colour around a plotted point.
void ring(Canvas& canvas, double x, double y, double radius, double line_width, double alpha) {
  cairo_new_path(canvas.cr());
  cairo_arc(canvas.cr(), x, y, radius, 0, 2 * M_PI);
  canvas.set_colour(kChosen, alpha);
  cairo_set_line_width(canvas.cr(), line_width);
  cairo_stroke(canvas.cr());
}

void draw_panel(Canvas& canvas, const SelectionPanel& panel, const Axes& frame) {
  Axes a = frame;
  a.x0 = INFINITY, a.x1 = -INFINITY, a.y0 = INFINITY, a.y1 = -INFINITY;
  for (const SelectionCurve& c : panel.curves) {
    for (size_t i = 0; i < c.states.size(); ++i) {
      if (!std::isfinite(c.mean[i])) continue;
      const double se = std::isfinite(c.se[i]) ? c.se[i] : 0.0;
      a.x0 = std::min(a.x0, c.states[i]);
      a.x1 = std::max(a.x1, c.states[i]);
      a.y0 = std::min(a.y0, c.mean[i] - se);
      a.y1 = std::max(a.y1, c.mean[i] + se);
    }
  }
  if (!std::isfinite(a.x0)) {
    a.x0 = 0, a.x1 = 1, a.y0 = 0, a.y1 = 1;
  }
  a.x0 -= 0.4;
  a.x1 += 0.4;
  pad_range(&a.y0, &a.y1, 0.08);
  draw_axes(canvas, a, {panel.title, "states S", "", true, true});
  const int curves = static_cast<int>(panel.curves.size());
  for (int ci = 0; ci < curves; ++ci) {
    const SelectionCurve& c = panel.curves[ci];
    const Rgb colour = state_colour(ci);
    // Curves side by side around each S, so that their bars do not hide each other.
    const double offset = curves > 1 ? 0.12 * (ci - (curves - 1) / 2.0) : 0.0;
    std::vector<double> xs, ys;
    for (size_t i = 0; i < c.states.size(); ++i) {
      if (!std::isfinite(c.mean[i])) continue;
      const double x = a.px(c.states[i] + offset), y = a.py(c.mean[i]);
      const double se = std::isfinite(c.se[i]) ? c.se[i] : 0.0;
      canvas.line(x, a.py(c.mean[i] - se), x, a.py(c.mean[i] + se), colour, 1.2);
      canvas.line(x - 3, a.py(c.mean[i] - se), x + 3, a.py(c.mean[i] - se), colour, 1.2);
      canvas.line(x - 3, a.py(c.mean[i] + se), x + 3, a.py(c.mean[i] + se), colour, 1.2);
      canvas.dot(x, y, 3.2, colour);
      xs.push_back(x);
      ys.push_back(y);
      if (ci == panel.best_curve && static_cast<int>(i) == panel.best_point) {
        canvas.line(x - 7, y - 7, x + 7, y + 7, kInk, 1.6);
        canvas.line(x - 7, y + 7, x + 7, y - 7, kInk, 1.6);
      }
      if (panel.deciding && ci < static_cast<int>(panel.within.size()) && i < panel.within[ci].size() &&
          panel.within[ci][i]) {
        ring(canvas, x, y, 6.5, 1.0, 0.8);
      }
      if (ci == panel.chosen_curve && static_cast<int>(i) == panel.chosen_point) {
        ring(canvas, x, y, 9.0, 2.4, 1.0);
      }
    }
    canvas.polyline(xs, ys, colour, 1.8);
  }
  cairo_reset_clip(canvas.cr());
}

}  // namespace

void draw_selection(const SelectionFigure& figure, const std::string& path) {
  if (figure.panels.empty()) throw InputError(path + ": no scores to draw");
  const double left_margin = 80, gap = 80, top = 70;
  const int n = static_cast<int>(figure.panels.size());
  const int width = static_cast<int>(left_margin + n * figure.panel_width + (n - 1) * gap + 30);
  // Measure the caption on a scratch surface, then size the figure to fit it.
  std::vector<std::string> caption;
  {
    Canvas scratch(path + ".png", 10, 10);  // never written: only measures text
    caption = wrap(scratch, figure.caption, width - 40, kFontSize);
  }
  const int caption_lines = static_cast<int>(caption.size());
  const int legend_rows = static_cast<int>(figure.panels.front().curves.size());
  const int height = static_cast<int>(top + figure.panel_height + 60 + caption_lines * (kFontSize + 6) + 20);
  Canvas canvas(path, width, std::max(height, static_cast<int>(top + figure.panel_height + 40 + legend_rows * 4)));
  canvas.text(20, 28, figure.title, kTitleSize, Align::kStart, Align::kCentre, kInk, true);
  for (int p = 0; p < n; ++p) {
    Axes frame;
    frame.left = left_margin + p * (figure.panel_width + gap);
    frame.top = top;
    frame.width = figure.panel_width;
    frame.height = figure.panel_height;
    draw_panel(canvas, figure.panels[p], frame);
  }
  std::vector<LegendEntry> legend;
  for (size_t c = 0; c < figure.panels.front().curves.size(); ++c) {
    legend.push_back({figure.panels.front().curves[c].label, state_colour(static_cast<int>(c))});
  }
  legend.push_back({"thin ring: within 1 SE of the best; thick: recommended", kChosen});
  draw_legend(canvas, width - 20, 8, legend, 11);
  double y = top + figure.panel_height + 55;
  for (const std::string& line : caption) {
    canvas.text(20, y, line, kFontSize, Align::kStart, Align::kCentre, kInk);
    y += kFontSize + 6;
  }
  canvas.finish();
}

}  // namespace switchdyn
