// Mathematical constants, one definition each.
#pragma once

namespace lab {

constexpr double kPi = 3.14159265358979323846;

// Degrees to radians and back: the one expression of each conversion (files
// written before these helpers hold the same bits: each is the expression
// the code used inline).
constexpr double deg_to_rad(double deg) { return deg * kPi / 180.0; }
constexpr double rad_to_deg(double rad) { return rad * (180.0 / kPi); }

}  // namespace lab
