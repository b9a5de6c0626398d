// SPDX-License-Identifier: GPL-3.0-or-later
// How well one surface lies on another, from points sampled on them: the pieces the model
// database's search (database.cpp) and part-in-whole alignment (align_impl.h) share.
// Stratified area sampling with a portable hash, capped point-to-surface distances, trimmed
// means, the inverse of a transform and the placements that map one principal frame onto
// another.
#pragma once

#include <graft/core/internal/vec3.h>
#include <graft/registration/icp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace graft {
namespace internal {

// A portable 64-bit mix (splitmix64's finalizer): deterministic numbers on every platform.
inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
inline double hashed_unit(std::uint64_t seed, std::uint64_t i, int k) {  // in [0, 1)
  return static_cast<double>(mix64(seed ^ mix64(4 * i + static_cast<std::uint64_t>(k))) >> 11) * 0x1.0p-53;
}

struct SampleTriangle {
  V3 a, b, c, n;  // n: unit normal
  double area = 0;
};

// The triangle a, b, c with its normal and area; false when it has no area (or is not finite).
inline bool make_triangle(const V3& a, const V3& b, const V3& c, SampleTriangle& t) {
  const V3 n = cross3(sub3(b, a), sub3(c, a));
  const double len = std::sqrt(dot3(n, n));
  if (!(len > 0) || !std::isfinite(len)) return false;
  t.a = a, t.b = b, t.c = c;
  t.n = {n[0] / len, n[1] / len, n[2] / len};
  t.area = 0.5 * len;
  return true;
}

inline double total_area(const std::vector<SampleTriangle>& tris) {
  double a = 0;
  for (const auto& t : tris) a += t.area;
  return a;
}

// `n` points spread over the triangles by area (stratified: the i-th falls in the i-th n-th of
// the cumulative area), each with its triangle's normal; only those `keep` accepts. The same
// triangles and seed give the same points on every platform. O(n log T).
template <class Keep>
PointCloud sample_surface(const std::vector<SampleTriangle>& tris, std::size_t n, std::uint64_t seed, Keep&& keep) {
  PointCloud cloud;
  if (tris.empty() || n == 0) return cloud;
  std::vector<double> cumulative(tris.size());
  double total = 0;
  for (std::size_t i = 0; i < tris.size(); ++i) cumulative[i] = total += tris[i].area;
  for (std::size_t i = 0; i < n; ++i) {
    const double u = (static_cast<double>(i) + hashed_unit(seed, i, 0)) / static_cast<double>(n) * total;
    const std::size_t f = std::min<std::size_t>(
        static_cast<std::size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), u) - cumulative.begin()),
        tris.size() - 1);
    const SampleTriangle& t = tris[f];
    const double r1 = std::sqrt(hashed_unit(seed, i, 1)), r2 = hashed_unit(seed, i, 2);
    const double wa = 1 - r1, wb = r1 * (1 - r2), wc = r1 * r2;
    const V3 p{wa * t.a[0] + wb * t.b[0] + wc * t.c[0], wa * t.a[1] + wb * t.b[1] + wc * t.c[1],
                  wa * t.a[2] + wb * t.b[2] + wc * t.c[2]};
    if (!keep(p)) continue;
    cloud.points.push_back(p);
    cloud.normals.push_back(t.n);
  }
  return cloud;
}

// The distance of p to the surface a target's samples stand for, divided by tau and capped at 1:
// point to plane at the nearest sample, less the samples' spacing along the plane (a point
// between samples is on the surface).
inline double capped_distance(const IcpTarget& t, double spacing, const V3& p, double tau) {
  double d2 = 0;
  const std::uint32_t i = t.tree().nearest(p, (tau + spacing) * (tau + spacing), d2);
  if (i == KdTree::none) return 1;
  const V3 d = sub3(p, t.cloud().points[i]);
  const double dn = std::abs(dot3(d, t.cloud().normals[i]));
  const double dt = std::max(0.0, std::sqrt(std::max(0.0, d2 - dn * dn)) - spacing);
  return std::min(1.0, std::sqrt(dn * dn + dt * dt) / tau);
}

// The mean of the smallest `fraction` of `v` (1 when v is empty). Reorders v.
inline double trimmed_mean(std::vector<double>& v, double fraction) {
  if (v.empty()) return 1;
  const std::size_t k = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(fraction * v.size())));
  std::nth_element(v.begin(), v.begin() + (k - 1), v.end());
  double s = 0;
  for (std::size_t i = 0; i < k; ++i) s += v[i];
  return s / static_cast<double>(k);
}

// The inverse of an affine map (a Transform is always invertible).
inline Transform inverse(const Transform& t) {
  const auto& m = t.matrix();
  const double a = m[0], b = m[1], c = m[2], d = m[4], e = m[5], f = m[6], g = m[8], h = m[9], i = m[10];
  const double co[9] = {e * i - f * h, c * h - b * i, b * f - c * e, f * g - d * i, a * i - c * g,
                        c * d - a * f, d * h - e * g, b * g - a * h, a * e - b * d};
  const double det = a * co[0] + b * co[3] + c * co[6];
  Transform::Matrix r{};
  for (int row = 0; row < 3; ++row) {
    double s = 0;
    for (int col = 0; col < 3; ++col) {
      r[4 * row + col] = co[3 * row + col] / det;
      s -= r[4 * row + col] * m[4 * col + 3];
    }
    r[4 * row + 3] = s;
  }
  return Transform::from_matrix(r);
}

// x -> R^T (x - t) for a rigid x -> R x + t (exact transposition, no division).
inline Transform rigid_inverse(const Transform& t) {
  const auto& m = t.matrix();
  Transform::Matrix r{};
  for (int i = 0; i < 3; ++i) {
    double s = 0;
    for (int k = 0; k < 3; ++k) {
      r[4 * i + k] = m[4 * k + i];
      s -= m[4 * k + i] * m[4 * k + 3];
    }
    r[4 * i + 3] = s;
  }
  return Transform::from_matrix(r);
}

// The placements x -> scale R x + t that map frame `from` onto frame `to` (centroid onto
// centroid, axes onto axes up to sign): the 4 sign choices that keep a right-handed frame, or
// all 24 axis assignments when two spreads of either frame are within 15%; with `mirrors`,
// the reflected ones too (8 or 48).
inline std::vector<Transform> frame_placements(const PrincipalFrame& from, const PrincipalFrame& to,
                                               double scale = 1, bool mirrors = false) {
  std::vector<Transform> out;
  const auto& sm = from.spread;
  const auto& si = to.spread;
  auto close = [](double a, double b) { return a < 1.15 * b && b < 1.15 * a; };
  const bool ambiguous = close(sm[0], sm[1]) || close(sm[1], sm[2]) || close(si[0], si[1]) || close(si[1], si[2]);
  std::array<int, 3> perm{0, 1, 2};
  do {
    for (int signs = 0; signs < 8; ++signs) {
      if (!ambiguous && perm != std::array<int, 3>{0, 1, 2}) continue;
      // D: axis i of `to` <- sign_i * axis perm[i] of `from`.
      double d[3][3] = {};
      for (int i = 0; i < 3; ++i) d[i][perm[i]] = (signs >> i) & 1 ? -1.0 : 1.0;
      const double det = d[0][0] * (d[1][1] * d[2][2] - d[1][2] * d[2][1]) -
                         d[0][1] * (d[1][0] * d[2][2] - d[1][2] * d[2][0]) +
                         d[0][2] * (d[1][0] * d[2][1] - d[1][1] * d[2][0]);
      if (det < 0 && !mirrors) continue;
      // R = A_to^T D A_from (rows of A: the axes).
      Transform::Matrix m{};
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
          double v = 0;
          for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) v += to.axes[i][r] * d[i][j] * from.axes[j][c];
          m[4 * r + c] = scale * v;
        }
      for (int r = 0; r < 3; ++r) {
        double t = to.centroid[r];
        for (int c = 0; c < 3; ++c) t -= m[4 * r + c] * from.centroid[c];
        m[4 * r + 3] = t;
      }
      out.push_back(Transform::from_matrix(m));
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  return out;
}

}  // namespace internal
}  // namespace graft
