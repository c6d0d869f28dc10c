#include "plots/palette.h"

#include <cmath>
#include <cstdio>

namespace switchdyn {

std::string Rgb::hex() const {
  auto byte = [](double v) { return static_cast<int>(std::lround(std::fmin(1.0, std::fmax(0.0, v)) * 255.0)); };
  char text[8];
  std::snprintf(text, sizeof text, "#%02x%02x%02x", byte(r), byte(g), byte(b));
  return text;
}

Rgb state_colour(int s) {
  // The "tab10" qualitative set: distinct at a glance and for the common colour deficiencies.
  static const unsigned kHues[10] = {0x1f77b4, 0xff7f0e, 0x2ca02c, 0xd62728, 0x9467bd,
                                     0x8c564b, 0xe377c2, 0x7f7f7f, 0xbcbd22, 0x17becf};
  if (s < 0) return Rgb::from_hex(0xdddddd);
  Rgb c = Rgb::from_hex(kHues[s % 10]);
  const double shade = std::pow(0.6, (s / 10) % 3);
  return {c.r * shade, c.g * shade, c.b * shade};
}

}  // namespace switchdyn
