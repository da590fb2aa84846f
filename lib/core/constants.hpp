// Mathematical constants, one definition each.
#pragma once

namespace lab {

constexpr double kPi = 3.14159265358979323846;

}  // namespace lab
