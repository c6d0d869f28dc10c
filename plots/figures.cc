#include "plots/figures.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "datasets/csv.h"
#include "datasets/errors.h"
#include "plots/canvas.h"
#include "plots/palette.h"

namespace switchdyn {
namespace {

const Rgb kText = Rgb::from_hex(0x222222);
const Rgb kMuted = Rgb::from_hex(0x888888);

int states_in(const std::vector<int>& states, int given) {
  if (given > 0) return given;
  int most = 0;
  for (int s : states) most = std::max(most, s + 1);
  return most;
}

std::vector<LegendEntry> state_legend(int num_states) {
  std::vector<LegendEntry> entries;
  for (int s = 0; s < num_states; ++s) entries.push_back({"state " + std::to_string(s), state_colour(s), LegendEntry::Kind::kPatch});
  return entries;
}

// A legend laid out in one row, right-aligned at (right, y).
void legend_row(Canvas& canvas, double right, double y, const std::vector<LegendEntry>& entries) {
  const double swatch = 18, gap = 16;
  double width = 0;
  for (const LegendEntry& e : entries) width += swatch + 5 + canvas.text_width(e.label, kFontSize) + gap;
  double x = right - width + gap;
  for (const LegendEntry& e : entries) {
    if (e.kind == LegendEntry::Kind::kLine) canvas.line(x, y, x + swatch, y, e.colour, 2.5);
    else canvas.fill_rect(x, y - 6, swatch, 12, e.colour, e.kind == LegendEntry::Kind::kBand ? 0.3 : 1.0);
    canvas.text(x + swatch + 5, y, e.label, kFontSize, Align::kStart, Align::kCentre, kText);
    x += swatch + 5 + canvas.text_width(e.label, kFontSize) + gap;
  }
}

// Runs of equal values: (first index, one past the last, value).
template <typename T>
std::vector<std::tuple<int, int, T>> runs_of(const std::vector<T>& values) {
  std::vector<std::tuple<int, int, T>> runs;
  for (int i = 0; i < static_cast<int>(values.size());) {
    int j = i + 1;
    while (j < static_cast<int>(values.size()) && values[j] == values[i]) ++j;
    runs.emplace_back(i, j, values[i]);
    i = j;
  }
  return runs;
}

// Pale colours for human labels, kept apart from the saturated state colours.
Rgb label_colour(int index) {
  static const unsigned kPastel[8] = {0xd9d9d9, 0xfdd9a0, 0xbfe3c0, 0xc8d8ef, 0xf2c4de, 0xe6dcc3, 0xd7c9ea, 0xc3e8e8};
  return Rgb::from_hex(kPastel[index % 8]);
}

// The time axis under strips or panels: frames, or seconds when the rate is known.
void time_axis(Canvas& canvas, double left, double width, double y, double frames, double frame_rate) {
  const bool seconds = frame_rate > 0;
  const double end = seconds ? frames / frame_rate : frames;
  const std::vector<double> ticks = nice_ticks(0, end, std::max(2, static_cast<int>(width / 90)));
  canvas.line(left, y, left + width, y, kMuted, 1.0);
  for (double t : ticks) {
    const double x = left + t / end * width;
    canvas.line(x, y, x, y + 4, kMuted, 1.0);
    canvas.text(x, y + 6, tick_label(t, ticks.size() > 1 ? ticks[1] - ticks[0] : 1.0), kFontSize - 1, Align::kCentre,
                Align::kStart, kText);
  }
  canvas.text(left + width / 2, y + 24, seconds ? "time (s)" : "frame", kFontSize, Align::kCentre, Align::kStart, kText);
}

double finite_min(const Eigen::VectorXd& v, double start) {
  for (long i = 0; i < v.size(); ++i) if (std::isfinite(v[i])) start = std::min(start, v[i]);
  return start;
}
double finite_max(const Eigen::VectorXd& v, double start) {
  for (long i = 0; i < v.size(); ++i) if (std::isfinite(v[i])) start = std::max(start, v[i]);
  return start;
}

}  // namespace

void require_image_path(const std::string& path) { image_format_for(path); }

void draw_segmentation(const SegmentationFigure& figure, const std::string& path) {
  if (figure.strips.empty()) throw InputError(path + ": no sequences to draw");
  std::vector<int> all;
  size_t frames = 1;
  bool any_labels = false;
  for (const SegmentationStrip& s : figure.strips) {
    all.insert(all.end(), s.states.begin(), s.states.end());
    frames = std::max(frames, s.states.size());
    any_labels = any_labels || !s.labels.empty();
  }
  const int num_states = std::max(1, states_in(all, figure.num_states));
  const double strip_h = 26, label_h = 22, gap = 16, top = 64, bottom = 56;
  double height = top + bottom;
  for (const SegmentationStrip& s : figure.strips) height += strip_h + (s.labels.empty() ? 0 : label_h + 3) + gap;

  Canvas canvas(path, figure.width, static_cast<int>(std::ceil(height)));
  double name_w = 0;
  for (const SegmentationStrip& s : figure.strips) name_w = std::max(name_w, canvas.text_width(s.name, kFontSize));
  if (any_labels) name_w = std::max(name_w, canvas.text_width("labels", kFontSize - 1));
  const double left = 20 + name_w + 10, width = figure.width - left - 24;
  canvas.text(20, 28, figure.title, kTitleSize, Align::kStart, Align::kCentre, kText, true);
  legend_row(canvas, figure.width - 24, 28, state_legend(num_states));

  double y = top;
  for (const SegmentationStrip& s : figure.strips) {
    const double frame_w = width / static_cast<double>(frames);
    canvas.text(left - 10, y + strip_h / 2, s.name, kFontSize, Align::kEnd, Align::kCentre, kText);
    for (const auto& [begin, end, state] : runs_of(s.states)) {
      // Overlap by a fraction of a pixel so antialiased edges leave no white seams.
      canvas.fill_rect(left + begin * frame_w, y, (end - begin) * frame_w + 0.6, strip_h, state_colour(state));
    }
    canvas.stroke_rect(left, y, s.states.size() * frame_w, strip_h, kMuted, 0.8);
    y += strip_h;
    if (!s.labels.empty()) {
      y += 3;
      canvas.text(left - 10, y + label_h / 2, "labels", kFontSize - 1, Align::kEnd, Align::kCentre, kMuted);
      std::map<std::string, int> index;
      for (const std::string& l : s.labels) if (!l.empty() && !index.count(l)) index.emplace(l, static_cast<int>(index.size()) + 1);
      for (const auto& [begin, end, label] : runs_of(s.labels)) {
        const double x = left + begin * frame_w, w = (end - begin) * frame_w;
        canvas.fill_rect(x, y, w + 0.6, label_h, label.empty() ? Rgb{1, 1, 1} : label_colour(index[label]));
        if (!label.empty()) {
          canvas.line(x, y, x, y + label_h, Rgb{1, 1, 1}, 1.5);
          if (canvas.text_width(label, kFontSize - 2) + 6 < w) {
            canvas.text(x + w / 2, y + label_h / 2, label, kFontSize - 2, Align::kCentre, Align::kCentre, kText);
          }
        }
      }
      canvas.stroke_rect(left, y, s.labels.size() * frame_w, label_h, kMuted, 0.8);
      y += label_h;
    }
    y += gap;
  }
  time_axis(canvas, left, width, y - gap + 8, static_cast<double>(frames), figure.frame_rate);
  canvas.finish();
}

void draw_prediction(const PredictionFigure& figure, const std::string& path) {
  if (figure.channels.empty()) throw InputError(path + ": no channels to draw");
  const long frames = figure.channels[0].truth.size();
  const bool strip = !figure.states.empty();
  const double top = 60, gap = 34, strip_h = 14, bottom = 58;
  const double height = top + figure.channels.size() * (figure.panel_height + gap) + (strip ? strip_h + 10 : 0) + bottom - gap;
  Canvas canvas(path, figure.width, static_cast<int>(std::ceil(height)));
  const double left = 82, width = figure.width - left - 24;
  canvas.text(20, 26, figure.title, kTitleSize, Align::kStart, Align::kCentre, kText, true);
  char band[64];
  std::snprintf(band, sizeof band, "prediction \xc2\xb1 %g sd", figure.band_sds);
  legend_row(canvas, figure.width - 24, 26,
             {{"truth", truth_colour(), LegendEntry::Kind::kLine},
              {"prediction", predicted_colour(), LegendEntry::Kind::kLine},
              {band, predicted_colour(), LegendEntry::Kind::kBand}});

  const double t_scale = figure.frame_rate > 0 ? 1.0 / figure.frame_rate : 1.0;
  double y = top;
  for (const ChannelTrace& c : figure.channels) {
    Axes a;
    a.left = left;
    a.top = y;
    a.width = width;
    a.height = figure.panel_height;
    a.x0 = 0;
    a.x1 = std::max<long>(1, frames - 1) * t_scale;
    const Eigen::VectorXd lo = c.mean - figure.band_sds * c.sd, hi = c.mean + figure.band_sds * c.sd;
    // The range of the truth and the mean; the band is clipped to it (an sd spike, e.g. at the
    // first predicted frame, must not flatten the curves).
    a.y0 = finite_min(c.truth, finite_min(c.mean, INFINITY));
    a.y1 = finite_max(c.truth, finite_max(c.mean, -INFINITY));
    pad_range(&a.y0, &a.y1, 0.12);
    draw_axes(canvas, a, {c.name, "", "", false, true});
    // Band: upper edge forward, lower edge back, one closed path per unbroken run.
    cairo_t* cr = canvas.cr();
    for (long t = 0; t < frames;) {
      while (t < frames && !(std::isfinite(lo[t]) && std::isfinite(hi[t]))) ++t;
      long end = t;
      while (end < frames && std::isfinite(lo[end]) && std::isfinite(hi[end])) ++end;
      if (end > t) {
        cairo_move_to(cr, a.px(t * t_scale), a.py(hi[t]));
        for (long i = t + 1; i < end; ++i) cairo_line_to(cr, a.px(i * t_scale), a.py(hi[i]));
        for (long i = end - 1; i >= t; --i) cairo_line_to(cr, a.px(i * t_scale), a.py(lo[i]));
        cairo_close_path(cr);
        canvas.set_colour(predicted_colour(), 0.22);
        cairo_fill(cr);
      }
      t = end;
    }
    std::vector<double> xs(frames), truth(frames), mean(frames);
    for (long t = 0; t < frames; ++t) {
      xs[t] = a.px(t * t_scale);
      truth[t] = std::isfinite(c.truth[t]) ? a.py(c.truth[t]) : NAN;
      mean[t] = std::isfinite(c.mean[t]) ? a.py(c.mean[t]) : NAN;
    }
    canvas.polyline(xs, truth, truth_colour(), 1.6);
    canvas.polyline(xs, mean, predicted_colour(), 1.6);
    if (figure.first_predicted > 0) {
      const double x = a.px(figure.first_predicted * t_scale);
      const double dash[2] = {4.0, 4.0};
      cairo_set_dash(cr, dash, 2, 0);
      canvas.line(x, a.top, x, a.bottom(), kMuted, 1.0);
      cairo_set_dash(cr, nullptr, 0, 0);
    }
    cairo_reset_clip(cr);
    y += figure.panel_height + gap;
  }
  y -= gap;
  if (strip) {
    y += 10;
    const double frame_w = width / std::max<double>(1, frames - 1);
    for (const auto& [begin, end, state] : runs_of(figure.states)) {
      canvas.fill_rect(left + (begin - 0.5) * frame_w, y, (end - begin) * frame_w + 0.6, strip_h, state_colour(state));
    }
    canvas.text(left - 6, y + strip_h / 2, "state", kFontSize - 1, Align::kEnd, Align::kCentre, kText);
    y += strip_h;
  }
  // Frame t sits at x = t (not t + 1/2), so the axis spans frames - 1 steps.
  time_axis(canvas, left, width, y + 6, std::max<long>(1, frames - 1), figure.frame_rate);
  canvas.finish();
}

FitHistory read_fit_history(const std::string& path) {
  const Sequence table = read_csv_sequence(path);
  auto column = [&](const std::string& name) {
    const auto it = std::find(table.columns.begin(), table.columns.end(), name);
    if (it == table.columns.end()) {
      throw InputError(path + ": expected a '" + name + "' column (the CSV `switchdyn fit --history` writes)");
    }
    const Eigen::VectorXd v = table.values.col(it - table.columns.begin());
    return std::vector<double>(v.data(), v.data() + v.size());
  };
  FitHistory h;
  h.round = column("round");
  h.elbo = column("elbo");
  h.reconstruction = column("reconstruction");
  h.categorical_kl = column("categorical_kl");
  h.gaussian_kl = column("gaussian_kl");
  if (h.round.empty()) throw InputError(path + ": holds no rounds");
  return h;
}

void draw_fit_history(const FitHistory& h, const std::string& title, const std::string& path) {
  const int width = 1000, height = 640;
  Canvas canvas(path, width, height);
  canvas.text(20, 26, title, kTitleSize, Align::kStart, Align::kCentre, kText, true);
  const std::vector<std::pair<std::string, const std::vector<double>*>> panels = {
      {"ELBO (nats)", &h.elbo},
      {"reconstruction E[log p(x|z)]", &h.reconstruction},
      {"categorical KL (states)", &h.categorical_kl},
      {"Gaussian KL (latents)", &h.gaussian_kl}};
  const Rgb colours[4] = {Rgb::from_hex(0x0b3c5d), Rgb::from_hex(0x1f77b4), state_colour(1), state_colour(2)};
  const double pw = (width - 100 - 90) / 2.0, ph = (height - 60 - 110) / 2.0;
  for (int i = 0; i < 4; ++i) {
    Axes a;
    a.left = 95 + (i % 2) * (pw + 90);
    a.top = 60 + (i / 2) * (ph + 70);
    a.width = pw;
    a.height = ph;
    const std::vector<double>& v = *panels[i].second;
    a.x0 = h.round.front();
    a.x1 = h.round.back();
    a.y0 = *std::min_element(v.begin(), v.end());
    a.y1 = *std::max_element(v.begin(), v.end());
    if (a.x1 <= a.x0) a.x1 = a.x0 + 1;
    pad_range(&a.y0, &a.y1, 0.06);
    draw_axes(canvas, a, {panels[i].first, "round", "", true, true});
    std::vector<double> xs, ys;
    for (size_t r = 0; r < v.size(); ++r) {
      xs.push_back(a.px(h.round[r]));
      ys.push_back(a.py(v[r]));
    }
    canvas.polyline(xs, ys, colours[i], 2.0);
    if (v.size() < 60) for (size_t r = 0; r < v.size(); ++r) canvas.dot(xs[r], ys[r], 2.2, colours[i]);
    cairo_reset_clip(canvas.cr());
  }
  canvas.finish();
}

void draw_flow_field(const FlowFigure& figure, const std::string& path) {
  if (figure.states.empty()) throw InputError(path + ": no states to draw");
  // One range for all panels, so the states' flows compare directly; equal scales on x and y,
  // the panel's height following the data's aspect.
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  auto grow = [&](const Eigen::Vector2d& p) {
    if (!p.allFinite()) return;
    x0 = std::min(x0, p.x()); x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y()); y1 = std::max(y1, p.y());
  };
  for (const Eigen::Vector2d& p : figure.data_path) grow(p);
  for (const StateFlowPanel& s : figure.states) for (const Eigen::Vector2d& p : s.from) grow(p);
  pad_range(&x0, &x1, 0.05);
  pad_range(&y0, &y1, 0.05);
  const double aspect = std::clamp((y1 - y0) / (x1 - x0), 0.45, 1.6);
  const double pw = figure.panel_size, ph = pw * aspect;
  // Widen the shorter range so one data unit is as long on both axes.
  if ((y1 - y0) / (x1 - x0) < aspect) {
    const double c = (y0 + y1) / 2, h = (x1 - x0) * aspect / 2;
    y0 = c - h; y1 = c + h;
  } else {
    const double c = (x0 + x1) / 2, h = (y1 - y0) / aspect / 2;
    x0 = c - h; x1 = c + h;
  }
  // Arrows show one step of the mean transition, scaled so the longest spans about one grid
  // cell; the scale is printed.
  // (A high quantile, not the maximum: far from the data a few steps can be very long.)
  double cell = INFINITY;
  std::vector<double> lengths;
  for (const StateFlowPanel& s : figure.states) {
    for (size_t i = 0; i < s.from.size(); ++i) lengths.push_back((s.to[i] - s.from[i]).norm());
  }
  // A grid cell: the area the arrows' tails cover, shared among them.
  if (!figure.states[0].from.empty()) {
    double gx0 = INFINITY, gx1 = -INFINITY, gy0 = INFINITY, gy1 = -INFINITY;
    for (const Eigen::Vector2d& p : figure.states[0].from) {
      gx0 = std::min(gx0, p.x()); gx1 = std::max(gx1, p.x());
      gy0 = std::min(gy0, p.y()); gy1 = std::max(gy1, p.y());
    }
    cell = std::sqrt(std::max(1e-24, (gx1 - gx0) * (gy1 - gy0)) / figure.states[0].from.size());
  }
  double longest = 0;
  if (!lengths.empty()) {
    std::nth_element(lengths.begin(), lengths.begin() + lengths.size() * 9 / 10, lengths.end());
    longest = lengths[lengths.size() * 9 / 10];
  }
  const double arrow_scale = longest > 0 && std::isfinite(cell) ? std::min(1.0, 0.9 * cell / longest) : 1.0;

  const int n = static_cast<int>(figure.states.size());
  const double gap = 70, left0 = 80, top = 74;
  const int width = static_cast<int>(left0 + n * pw + (n - 1) * gap + 30);
  const int height = static_cast<int>(top + ph + 64);
  Canvas canvas(path, width, height);
  canvas.text(20, 24, figure.title, kTitleSize, Align::kStart, Align::kCentre, kText, true);
  char note[96];
  std::snprintf(note, sizeof note, "arrows: one step of the state's mean transition, drawn x %.2g", arrow_scale);
  canvas.text(20, 46, note, kFontSize - 1, Align::kStart, Align::kCentre, kMuted);
  legend_row(canvas, width - 24, 24,
             {{"data (dots: inferred state)", Rgb::from_hex(0xaaaaaa), LegendEntry::Kind::kLine},
              {"roll-out under the state", Rgb::from_hex(0x333333), LegendEntry::Kind::kLine}});

  for (int s = 0; s < n; ++s) {
    Axes a;
    a.left = left0 + s * (pw + gap);
    a.top = top;
    a.width = pw;
    a.height = ph;
    a.x0 = x0; a.x1 = x1; a.y0 = y0; a.y1 = y1;
    draw_axes(canvas, a, {"state " + std::to_string(s), figure.x_label, s == 0 ? figure.y_label : "", true, true});
    std::vector<double> xs, ys;
    for (const Eigen::Vector2d& p : figure.data_path) {
      xs.push_back(a.px(p.x()));
      ys.push_back(a.py(p.y()));
    }
    canvas.polyline(xs, ys, Rgb::from_hex(0xbbbbbb), 1.0);
    for (size_t i = 0; i < xs.size(); ++i) {
      const int st = i < figure.data_states.size() ? figure.data_states[i] : -1;
      canvas.dot(xs[i], ys[i], 2.2, state_colour(st), st == s ? 0.9 : 0.2);
    }
    const StateFlowPanel& panel = figure.states[s];
    const Rgb colour = state_colour(s);
    const Rgb dark{colour.r * 0.5, colour.g * 0.5, colour.b * 0.5};
    for (size_t i = 0; i < panel.from.size(); ++i) {
      Eigen::Vector2d step = arrow_scale * (panel.to[i] - panel.from[i]);
      if (step.norm() > 1.5 * cell) step *= 1.5 * cell / step.norm();  // the long tail, clipped
      const Eigen::Vector2d tip = panel.from[i] + step;
      canvas.arrow(a.px(panel.from[i].x()), a.py(panel.from[i].y()), a.px(tip.x()), a.py(tip.y()), colour, 1.3, 5);
    }
    for (const std::vector<Eigen::Vector2d>& r : panel.rollouts) {
      std::vector<double> rx, ry;
      for (const Eigen::Vector2d& p : r) {
        rx.push_back(a.px(p.x()));
        ry.push_back(a.py(p.y()));
      }
      canvas.polyline(rx, ry, dark, 2.2, 0.9);
      if (!rx.empty()) canvas.dot(rx[0], ry[0], 4, dark);
      if (rx.size() >= 2) canvas.arrow(rx[rx.size() - 2], ry[ry.size() - 2], rx.back(), ry.back(), dark, 2.2, 9);
    }
    cairo_reset_clip(canvas.cr());
  }
  canvas.finish();
}

void draw_trajectories(const TrajectoryFigure& figure, const std::string& path) {
  if (figure.panels.empty()) throw InputError(path + ": no trajectories to draw");
  if (figure.plane && figure.channels.size() != 2) throw InputError(path + ": plane mode needs exactly two channels");
  const int n = static_cast<int>(figure.panels.size());
  const int rows = figure.plane ? 1 : static_cast<int>(figure.channels.size());
  const double pw = figure.panel_width;
  const double ph = figure.panel_height > 0 ? figure.panel_height : figure.plane ? pw : 150;
  const double gap_x = 60, gap_y = 36, left0 = 85, top = 70;
  const int width = static_cast<int>(left0 + n * pw + (n - 1) * gap_x + 30);
  const int height = static_cast<int>(top + rows * ph + (rows - 1) * gap_y + 64);
  Canvas canvas(path, width, height);
  canvas.text(20, 26, figure.title, kTitleSize, Align::kStart, Align::kCentre, kText, true);
  int num_states = figure.num_states;
  for (const TrajectoryPanel& p : figure.panels) {
    num_states = std::max(num_states, p.colour_state + 1);
    for (const TrajectoryPath& t : p.paths) num_states = std::max(num_states, states_in(t.states, 0));
  }
  if (num_states > 0) legend_row(canvas, width - 24, 26, state_legend(num_states));

  // Shared ranges per row (time mode) or for the plane, so panels compare directly.
  std::vector<double> lo(figure.channels.size(), INFINITY), hi(figure.channels.size(), -INFINITY);
  long steps = 1;
  for (const TrajectoryPanel& p : figure.panels) {
    for (const TrajectoryPath& t : p.paths) {
      steps = std::max<long>(steps, t.points.rows());
      for (size_t c = 0; c < figure.channels.size(); ++c) {
        lo[c] = finite_min(t.points.col(c), lo[c]);
        hi[c] = finite_max(t.points.col(c), hi[c]);
      }
    }
  }
  for (size_t c = 0; c < lo.size(); ++c) pad_range(&lo[c], &hi[c], 0.05);
  if (figure.plane) {
    const double half = std::max(hi[0] - lo[0], hi[1] - lo[1]) / 2, cx = (lo[0] + hi[0]) / 2, cy = (lo[1] + hi[1]) / 2;
    lo = {cx - half, cy - half};
    hi = {cx + half, cy + half};
  }
  for (int p = 0; p < n; ++p) {
    const TrajectoryPanel& panel = figure.panels[p];
    for (int r = 0; r < rows; ++r) {
      Axes a;
      a.left = left0 + p * (pw + gap_x);
      a.top = top + r * (ph + gap_y);
      a.width = pw;
      a.height = ph;
      if (figure.plane) {
        a.x0 = lo[0]; a.x1 = hi[0]; a.y0 = lo[1]; a.y1 = hi[1];
      } else {
        a.x0 = 0; a.x1 = std::max<long>(1, steps - 1); a.y0 = lo[r]; a.y1 = hi[r];
      }
      AxisText text;
      text.title = r == 0 ? panel.title : "";
      if (figure.plane) {
        text.x_label = figure.channels[0];
        text.y_label = p == 0 ? figure.channels[1] : "";
      } else {
        text.x_label = r == rows - 1 ? "step" : "";
        text.y_label = p == 0 ? figure.channels[r] : "";
      }
      draw_axes(canvas, a, text);
      for (size_t k = 0; k < panel.paths.size(); ++k) {
        const TrajectoryPath& t = panel.paths[k];
        const Rgb base = panel.colour_state >= 0 ? state_colour(panel.colour_state) : generated_colour();
        auto point = [&](long i) {
          return figure.plane ? Eigen::Vector2d(a.px(t.points(i, 0)), a.py(t.points(i, 1)))
                              : Eigen::Vector2d(a.px(static_cast<double>(i)), a.py(t.points(i, r)));
        };
        if (t.states.empty()) {
          std::vector<double> xs, ys;
          for (long i = 0; i < t.points.rows(); ++i) {
            const Eigen::Vector2d q = point(i);
            xs.push_back(q.x());
            ys.push_back(q.y());
          }
          canvas.polyline(xs, ys, base, 1.6, panel.paths.size() > 1 ? 0.75 : 1.0);
        } else {
          // Each step's segment in the colour of the state that produced it.
          for (long i = 1; i < t.points.rows(); ++i) {
            const Eigen::Vector2d q0 = point(i - 1), q1 = point(i);
            if (q0.allFinite() && q1.allFinite()) canvas.line(q0.x(), q0.y(), q1.x(), q1.y(), state_colour(t.states[i]), 1.8);
          }
        }
        if (t.points.rows() > 0 && figure.plane) {
          const Eigen::Vector2d q = point(0);
          if (q.allFinite()) canvas.dot(q.x(), q.y(), 3.5, Rgb::from_hex(0x222222));
        }
      }
      cairo_reset_clip(canvas.cr());
    }
  }
  canvas.finish();
}

}  // namespace switchdyn
