#pragma once
// Euler-angle rotations shared by the skeleton readers. Matrices act on column vectors
// (x_world = R x_local). Internal to datasets/.

#include <Eigen/Core>
#include <cmath>

namespace switchdyn {

constexpr double kDegreesToRadians = 3.14159265358979323846 / 180.0;

// Rotation by `radians` about coordinate axis 0 (x), 1 (y) or 2 (z).
inline Eigen::Matrix3d axis_rotation(int axis, double radians) {
  const double c = std::cos(radians);
  const double s = std::sin(radians);
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  const int a = (axis + 1) % 3;
  const int b = (axis + 2) % 3;
  r(a, a) = c;
  r(a, b) = -s;
  r(b, a) = s;
  r(b, b) = c;
  return r;
}

// Maps 'x'/'X' → 0, 'y'/'Y' → 1, 'z'/'Z' → 2, anything else → -1.
inline int axis_index(char c) {
  switch (c) {
    case 'x': case 'X': return 0;
    case 'y': case 'Y': return 1;
    case 'z': case 'Z': return 2;
    default: return -1;
  }
}

}  // namespace switchdyn
