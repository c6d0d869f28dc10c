#include "plots/canvas.h"

#include <cairo-svg.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "datasets/errors.h"

namespace switchdyn {

ImageFormat image_format_for(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".png") return ImageFormat::kPng;
  if (ext == ".svg") return ImageFormat::kSvg;
  throw InputError(path + ": expected an image file name ending in .png or .svg, found '" + ext + "'");
}

Canvas::Canvas(const std::string& path, int width, int height)
    : path_(path), format_(image_format_for(path)), width_(width), height_(height) {
  if (width <= 0 || height <= 0 || width > 20000 || height > 20000) {
    throw InputError(path + ": image size " + std::to_string(width) + "x" + std::to_string(height) + " out of range");
  }
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  temporary_ = path + ".tmp" + std::to_string(::getpid());
  surface_ = format_ == ImageFormat::kSvg ? cairo_svg_surface_create(temporary_.c_str(), width, height)
                                          : cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  if (cairo_surface_status(surface_) != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error(path + ": cannot create the drawing surface (" +
                             cairo_status_to_string(cairo_surface_status(surface_)) + ")");
  }
  cr_ = cairo_create(surface_);
  cairo_set_source_rgb(cr_, 1, 1, 1);
  cairo_paint(cr_);
  cairo_set_line_join(cr_, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr_, CAIRO_LINE_CAP_ROUND);
}

Canvas::~Canvas() {
  if (cr_) cairo_destroy(cr_);
  if (surface_) cairo_surface_destroy(surface_);
  if (!finished_) {
    std::error_code ec;
    std::filesystem::remove(temporary_, ec);
  }
}

void Canvas::finish() {
  cairo_surface_flush(surface_);
  cairo_status_t status = CAIRO_STATUS_SUCCESS;
  if (format_ == ImageFormat::kPng) {
    status = cairo_surface_write_to_png(surface_, temporary_.c_str());
  } else {
    cairo_surface_finish(surface_);
    status = cairo_surface_status(surface_);
  }
  if (status != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error(path_ + ": cannot be written (" + cairo_status_to_string(status) + ")");
  }
  std::error_code ec;
  std::filesystem::rename(temporary_, path_, ec);
  if (ec) throw std::runtime_error(path_ + ": cannot be written (" + ec.message() + ")");
  finished_ = true;
}

void Canvas::line(double x0, double y0, double x1, double y1, const Rgb& c, double width) {
  cairo_move_to(cr_, x0, y0);
  cairo_line_to(cr_, x1, y1);
  set_colour(c);
  cairo_set_line_width(cr_, width);
  cairo_stroke(cr_);
}

void Canvas::polyline(const std::vector<double>& xs, const std::vector<double>& ys, const Rgb& c, double width,
                      double alpha) {
  // A NaN breaks the line, so gaps in the data stay gaps.
  bool drawing = false;
  for (size_t i = 0; i < xs.size() && i < ys.size(); ++i) {
    if (!std::isfinite(xs[i]) || !std::isfinite(ys[i])) {
      drawing = false;
      continue;
    }
    if (drawing) cairo_line_to(cr_, xs[i], ys[i]);
    else cairo_move_to(cr_, xs[i], ys[i]);
    drawing = true;
  }
  set_colour(c, alpha);
  cairo_set_line_width(cr_, width);
  cairo_stroke(cr_);
}

void Canvas::fill_rect(double x, double y, double w, double h, const Rgb& c, double alpha) {
  cairo_rectangle(cr_, x, y, w, h);
  set_colour(c, alpha);
  cairo_fill(cr_);
}

void Canvas::stroke_rect(double x, double y, double w, double h, const Rgb& c, double width) {
  cairo_rectangle(cr_, x, y, w, h);
  set_colour(c);
  cairo_set_line_width(cr_, width);
  cairo_stroke(cr_);
}

void Canvas::arrow(double x0, double y0, double x1, double y1, const Rgb& c, double width, double head) {
  const double dx = x1 - x0, dy = y1 - y0, length = std::hypot(dx, dy);
  if (!(length > 1e-9)) return;
  line(x0, y0, x1, y1, c, width);
  const double ux = dx / length, uy = dy / length, h = std::min(head, 0.6 * length + 1.5);
  cairo_move_to(cr_, x1, y1);
  cairo_line_to(cr_, x1 - h * ux + 0.5 * h * uy, y1 - h * uy - 0.5 * h * ux);
  cairo_line_to(cr_, x1 - h * ux - 0.5 * h * uy, y1 - h * uy + 0.5 * h * ux);
  cairo_close_path(cr_);
  set_colour(c);
  cairo_fill(cr_);
}

void Canvas::dot(double x, double y, double radius, const Rgb& c, double alpha) {
  cairo_arc(cr_, x, y, radius, 0, 2 * M_PI);
  set_colour(c, alpha);
  cairo_fill(cr_);
}

void Canvas::text(double x, double y, const std::string& s, double size, Align h, Align v, const Rgb& c, bool bold,
                  double angle) {
  cairo_select_font_face(cr_, kFontFace, CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr_, size);
  cairo_text_extents_t extents;
  cairo_text_extents(cr_, s.c_str(), &extents);
  cairo_font_extents_t font;
  cairo_font_extents(cr_, &font);
  const double dx = h == Align::kStart ? 0.0 : h == Align::kCentre ? -extents.x_advance / 2 : -extents.x_advance;
  // Vertical placement by the font's ascent, so labels of one row line up whatever their letters.
  const double dy = v == Align::kEnd ? 0.0 : v == Align::kCentre ? font.ascent / 2 - font.descent / 4 : font.ascent;
  cairo_save(cr_);
  cairo_translate(cr_, x, y);
  cairo_rotate(cr_, angle);
  cairo_move_to(cr_, dx, dy);
  set_colour(c);
  cairo_show_text(cr_, s.c_str());
  cairo_restore(cr_);
}

double Canvas::text_width(const std::string& s, double size, bool bold) {
  cairo_select_font_face(cr_, kFontFace, CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr_, size);
  cairo_text_extents_t extents;
  cairo_text_extents(cr_, s.c_str(), &extents);
  return extents.x_advance;
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return ticks;
  // At least two ticks, so a label's step (and so its decimals) is known.
  for (int attempt = 0; attempt < 4 && ticks.size() < 2; ++attempt, target *= 2) {
    ticks.clear();
    const double raw = (hi - lo) / std::max(1, target);
    const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
    double step = magnitude;
    for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
      step = m * magnitude;
      if (step >= raw) break;
    }
    for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; k += 1) {
      const double t = k * step;
      ticks.push_back(std::fabs(t) < 1e-12 * step ? 0.0 : t);
    }
  }
  return ticks;
}

std::string tick_label(double value, double step) {
  char text[32];
  const double a = std::fabs(value);
  if (a != 0 && (a >= 1e6 || a < 1e-4)) {
    std::snprintf(text, sizeof text, "%.2g", value);
    return text;
  }
  const int decimals = step >= 1 ? 0 : std::min(6, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  const double scaled = step * std::pow(10.0, decimals);  // 2.5 needs one more decimal than 2
  std::snprintf(text, sizeof text, "%.*f", decimals + (std::fabs(scaled - std::round(scaled)) > 1e-6 ? 1 : 0), value);
  return text;
}

void pad_range(double* lo, double* hi, double pad) {
  if (!std::isfinite(*lo) || !std::isfinite(*hi)) {
    *lo = 0;
    *hi = 1;
  }
  if (*hi - *lo < 1e-12 * std::max(1.0, std::fabs(*lo))) {
    const double half = std::max(0.5, std::fabs(*lo) * 0.05);
    *lo -= half;
    *hi += half;
  }
  const double span = *hi - *lo;
  *lo -= pad * span;
  *hi += pad * span;
}

void draw_axes(Canvas& canvas, const Axes& a, const AxisText& text, bool clip) {
  const Rgb grid = Rgb::from_hex(0xe6e6e6), frame = Rgb::from_hex(0x555555), label = Rgb::from_hex(0x222222);
  const std::vector<double> xt = nice_ticks(a.x0, a.x1, std::max(2, static_cast<int>(a.width / 90)));
  const std::vector<double> yt = nice_ticks(a.y0, a.y1, std::max(2, static_cast<int>(a.height / 45)));
  for (double x : xt) canvas.line(a.px(x), a.top, a.px(x), a.bottom(), grid, 1.0);
  for (double y : yt) canvas.line(a.left, a.py(y), a.right(), a.py(y), grid, 1.0);
  canvas.stroke_rect(a.left, a.top, a.width, a.height, frame, 1.0);
  if (text.x_ticks && xt.size() > 1) {
    for (double x : xt) canvas.text(a.px(x), a.bottom() + 4, tick_label(x, xt[1] - xt[0]), kFontSize - 1, Align::kCentre, Align::kStart, label);
  }
  double widest = 0;
  if (text.y_ticks && yt.size() > 1) {
    for (double y : yt) {
      const std::string s = tick_label(y, yt[1] - yt[0]);
      widest = std::max(widest, canvas.text_width(s, kFontSize - 1));
      canvas.text(a.left - 5, a.py(y), s, kFontSize - 1, Align::kEnd, Align::kCentre, label);
    }
  }
  if (!text.title.empty()) canvas.text(a.left, a.top - 7, text.title, kTitleSize - 1, Align::kStart, Align::kEnd, label, true);
  if (!text.x_label.empty()) canvas.text(a.left + a.width / 2, a.bottom() + 22, text.x_label, kFontSize, Align::kCentre, Align::kStart, label);
  if (!text.y_label.empty()) {
    canvas.text(a.left - widest - 12, a.top + a.height / 2, text.y_label, kFontSize, Align::kCentre, Align::kEnd, label,
                false, -M_PI / 2);
  }
  if (clip) {
    cairo_rectangle(canvas.cr(), a.left, a.top, a.width, a.height);
    cairo_clip(canvas.cr());
  }
}

void draw_legend(Canvas& canvas, double right, double top, const std::vector<LegendEntry>& entries, double size) {
  if (entries.empty()) return;
  double widest = 0;
  for (const LegendEntry& e : entries) widest = std::max(widest, canvas.text_width(e.label, size));
  const double row = size + 6, swatch = 22, pad = 6;
  const double w = widest + swatch + 3 * pad, h = row * entries.size() + pad;
  const double left = right - w;
  canvas.fill_rect(left, top, w, h, Rgb{1, 1, 1}, 0.85);
  canvas.stroke_rect(left, top, w, h, Rgb::from_hex(0xbbbbbb), 1.0);
  for (size_t i = 0; i < entries.size(); ++i) {
    const LegendEntry& e = entries[i];
    const double y = top + pad + row * i + row / 2 - 2;
    const double x = left + pad;
    if (e.kind == LegendEntry::Kind::kLine) canvas.line(x, y, x + swatch, y, e.colour, 2.0);
    else canvas.fill_rect(x, y - size / 2 + 1, swatch, size - 2, e.colour, e.kind == LegendEntry::Kind::kBand ? 0.3 : 1.0);
    canvas.text(x + swatch + pad, y, e.label, size, Align::kStart, Align::kCentre, Rgb::from_hex(0x222222));
  }
}

}  // namespace switchdyn
