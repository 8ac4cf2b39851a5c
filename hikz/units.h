#pragma once
// Angle units, named by what they convert, so that a constant cannot mean pi/180 in one file
// and 180/pi in the next (the project once had both spelt kDeg).
//   angle_rad = angle_deg * kRadPerDeg;   angle_deg = angle_rad * kDegPerRad
#include <numbers>

namespace hikz {

inline constexpr double kRadPerDeg = std::numbers::pi / 180.0;
inline constexpr double kDegPerRad = 180.0 / std::numbers::pi;

constexpr double deg_to_rad(double deg) { return deg * kRadPerDeg; }
constexpr double rad_to_deg(double rad) { return rad * kDegPerRad; }

}  // namespace hikz
