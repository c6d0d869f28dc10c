#pragma once
// A drawing surface over cairo that writes a PNG or an SVG file (chosen by the file's
// extension), with the few primitives the figures need: text with alignment, lines, filled
// shapes, and plot axes with "nice" ticks. Internal to plots/.

#include <cairo.h>

#include <string>
#include <vector>

#include "plots/palette.h"

namespace switchdyn {

enum class ImageFormat { kPng, kSvg };

// ".png" or ".svg" (case-blind); InputError naming the path otherwise.
ImageFormat image_format_for(const std::string& path);

enum class Align { kStart, kCentre, kEnd };

class Canvas {
 public:
  // A white width x height surface that finish() writes to path.
  Canvas(const std::string& path, int width, int height);
  ~Canvas();
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  cairo_t* cr() { return cr_; }
  int width() const { return width_; }
  int height() const { return height_; }

  void set_colour(const Rgb& c, double alpha = 1.0) { cairo_set_source_rgba(cr_, c.r, c.g, c.b, alpha); }
  void line(double x0, double y0, double x1, double y1, const Rgb& c, double width = 1.0);
  void polyline(const std::vector<double>& xs, const std::vector<double>& ys, const Rgb& c, double width = 1.5,
                double alpha = 1.0);
  void fill_rect(double x, double y, double w, double h, const Rgb& c, double alpha = 1.0);
  void stroke_rect(double x, double y, double w, double h, const Rgb& c, double width = 1.0);
  void arrow(double x0, double y0, double x1, double y1, const Rgb& c, double width = 1.2, double head = 5.0);
  void dot(double x, double y, double radius, const Rgb& c, double alpha = 1.0);
  // Text at (x, y) aligned horizontally by h and vertically by v; angle in radians
  // (-pi/2 reads bottom to top).
  void text(double x, double y, const std::string& s, double size, Align h = Align::kStart, Align v = Align::kEnd,
            const Rgb& c = Rgb{}, bool bold = false, double angle = 0.0);
  double text_width(const std::string& s, double size, bool bold = false);

  // Writes the file (through a temporary name and a rename, like the CSV writer).
  void finish();

 private:
  std::string path_, temporary_;
  ImageFormat format_;
  int width_, height_;
  cairo_surface_t* surface_ = nullptr;
  cairo_t* cr_ = nullptr;
  bool finished_ = false;
};

// Round tick positions covering [lo, hi], about `target` of them.
std::vector<double> nice_ticks(double lo, double hi, int target = 5);
// A tick label with as many decimals as the tick step needs.
std::string tick_label(double value, double step);

// A plot area in pixels and the data range it shows.
struct Axes {
  double left = 0, top = 0, width = 0, height = 0;
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;

  double px(double x) const { return left + (x - x0) / (x1 - x0) * width; }
  double py(double y) const { return top + (1.0 - (y - y0) / (y1 - y0)) * height; }
  double right() const { return left + width; }
  double bottom() const { return top + height; }
};

struct AxisText {
  std::string title, x_label, y_label;
  bool x_ticks = true, y_ticks = true;
};

// Widens a degenerate or empty range and pads it by `pad` of its size on each side.
void pad_range(double* lo, double* hi, double pad = 0.04);

// Frame, grid lines, tick labels and axis labels; leaves the clip set to the plot area when
// clip is true (undo with cairo_reset_clip).
void draw_axes(Canvas& canvas, const Axes& axes, const AxisText& text, bool clip = true);

struct LegendEntry {
  std::string label;
  Rgb colour;
  enum class Kind { kLine, kPatch, kBand } kind = Kind::kLine;
};
// A legend box whose top-right corner is at (right, top).
void draw_legend(Canvas& canvas, double right, double top, const std::vector<LegendEntry>& entries, double size = 12);

constexpr double kFontSize = 13.0;       // tick and legend text
constexpr double kTitleSize = 15.0;
constexpr const char* kFontFace = "DejaVu Sans";

}  // namespace switchdyn
