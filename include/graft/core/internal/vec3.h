// SPDX-License-Identifier: GPL-3.0-or-later
// Small 3D vector helpers on std::array<double, 3>, for the internal code of several modules
// (stroke cutting, the database search, alignment): one copy.
#pragma once

#include <array>
#include <cmath>

namespace graft {
namespace internal {

using V3 = std::array<double, 3>;
inline V3 sub3(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline double dot3(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline V3 cross3(const V3& a, const V3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double norm3(const V3& a) { return std::sqrt(dot3(a, a)); }

}  // namespace internal
}  // namespace graft
