#pragma once
// Colours shared by every figure and by the HTML viewer, so a state has one colour everywhere.

#include <string>

namespace switchdyn {

struct Rgb {
  double r = 0.0, g = 0.0, b = 0.0;  // each in [0, 1]

  std::string hex() const;  // "#rrggbb"
  static Rgb from_hex(unsigned value) {
    return {((value >> 16) & 0xff) / 255.0, ((value >> 8) & 0xff) / 255.0, (value & 0xff) / 255.0};
  }
};

// Colour of discrete state s (0-based): ten well-separated hues, then the same hues darkened.
Rgb state_colour(int s);

// Colours of the three kinds of motion in the viewer and in trajectory plots. None of them is a
// state colour, so a test can tell a bone from a state marker by its pixels.
inline Rgb observed_colour() { return Rgb::from_hex(0x0b3c5d); }
inline Rgb predicted_colour() { return Rgb::from_hex(0xb5179e); }
inline Rgb generated_colour() { return Rgb::from_hex(0x2a9d8f); }
inline Rgb truth_colour() { return Rgb::from_hex(0x202020); }

}  // namespace switchdyn
