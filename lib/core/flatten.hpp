// Row-major flattening of per-item vectors and small arrays into the flat
// buffers the HDF5 layer writes ({n, 3}, {n, K} datasets), and back.
#pragma once
#include <array>
#include <cstddef>
#include <vector>

#include "core/vec3.hpp"

namespace lab {

// {x0, y0, z0, x1, ...}: an {n, 3} dataset.
inline std::vector<double> flatten(const std::vector<Vec3>& v) {
  std::vector<double> out;
  out.reserve(3 * v.size());
  for (const Vec3& a : v) out.insert(out.end(), {a.x, a.y, a.z});
  return out;
}

// An {n, K} dataset of K-arrays (contact pairs, tetrahedron vertices, ...).
template <class T, size_t K>
std::vector<T> flatten(const std::vector<std::array<T, K>>& v) {
  std::vector<T> out;
  out.reserve(K * v.size());
  for (const auto& a : v) out.insert(out.end(), a.begin(), a.end());
  return out;
}

// The inverse of flatten for Vec3 (v.size() a multiple of 3).
inline std::vector<Vec3> unflatten3(const std::vector<double>& v) {
  std::vector<Vec3> out(v.size() / 3);
  for (size_t i = 0; i < out.size(); ++i) out[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
  return out;
}

}  // namespace lab
