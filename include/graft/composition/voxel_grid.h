// SPDX-License-Identifier: GPL-3.0-or-later
// The regular voxel grid over a composition's transition volume, and what each voxel holds.
#pragma once

#include <graft/core/error.h>

#include <algorithm>
#include <array>
#include <limits>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace graft {

/// An axis-aligned box of nx * ny * nz cubic voxels of side `h`, the first with its low corner
/// at `origin`. Voxel (x, y, z) has the linear index x + nx * (y + ny * z).
struct VoxelGrid {
  std::array<double, 3> origin{0, 0, 0};
  double h = 1;
  std::array<std::uint32_t, 3> dims{0, 0, 0};

  std::size_t size() const { return std::size_t(dims[0]) * dims[1] * dims[2]; }
  std::size_t index(std::uint32_t x, std::uint32_t y, std::uint32_t z) const {
    return x + std::size_t(dims[0]) * (y + std::size_t(dims[1]) * z);
  }
  std::array<std::uint32_t, 3> coords(std::size_t i) const {
    const std::size_t x = i % dims[0], yz = i / dims[0];
    return {static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(yz % dims[1]),
            static_cast<std::uint32_t>(yz / dims[1])};
  }
  /// The voxel coordinate (may be outside [0, dims)) holding the point, along one axis.
  long cell(int axis, double v) const { return static_cast<long>(std::floor((v - origin[axis]) / h)); }
  /// The same, clamped to the grid: the nearest voxel's coordinate. Requires a non-empty grid.
  long clamped_cell(int axis, double v) const {
    const long c = cell(axis, v), last = static_cast<long>(dims[axis]) - 1;
    return c < 0 ? 0 : (c > last ? last : c);
  }
  std::array<double, 3> low_corner(std::uint32_t x, std::uint32_t y, std::uint32_t z) const {
    return {origin[0] + x * h, origin[1] + y * h, origin[2] + z * h};
  }
  std::array<double, 3> high() const {
    return {origin[0] + dims[0] * h, origin[1] + dims[1] * h, origin[2] + dims[2] * h};
  }
};

/// The squared Euclidean distance, in voxel sides, from each voxel's centre to the nearest
/// voxel with `seed` set (Felzenszwalb and Huttenlocher's separable transform: exact, one pass
/// per axis); infinity everywhere when no voxel is a seed. O(voxels).
inline std::vector<double> squared_distance_transform(const VoxelGrid& g, const std::vector<char>& seed) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> dist(g.size(), inf);
  bool any = false;
  for (std::size_t i = 0; i < dist.size() && i < seed.size(); ++i)
    if (seed[i]) dist[i] = 0, any = true;
  if (!any) return dist;
  const std::size_t longest = std::max({g.dims[0], g.dims[1], g.dims[2]});
  std::vector<double> f(longest), d(longest), z(longest + 2);
  std::vector<long> v(longest);
  // One line: f holds 0 at seeds, a squared distance so far, or infinity; replaced by the
  // lower envelope of the parabolas rooted at its finite entries.
  auto line = [&](std::size_t n) {
    long k = -1;
    for (long q = 0; q < static_cast<long>(n); ++q) {
      if (!std::isfinite(f[q])) continue;
      if (k < 0) {
        v[0] = q, z[0] = -inf, z[1] = inf, k = 0;
        continue;
      }
      auto meet = [&](long a, long b) {
        return ((f[a] + double(a) * a) - (f[b] + double(b) * b)) / (2.0 * double(a - b));
      };
      double s = meet(q, v[k]);
      while (k > 0 && s <= z[k]) s = meet(q, v[--k]);
      if (k == 0 && s <= z[0]) {  // cannot happen with z[0] = -inf
        v[0] = q;
        continue;
      }
      ++k;
      v[k] = q, z[k] = s, z[k + 1] = inf;
    }
    if (k < 0) return;  // no finite entry: the line stays at infinity
    k = 0;
    for (long q = 0; q < static_cast<long>(n); ++q) {
      while (z[k + 1] < q) ++k;
      const double dq = double(q - v[k]);
      d[q] = dq * dq + f[v[k]];
    }
    for (std::size_t q = 0; q < n; ++q) f[q] = d[q];
  };
  for (int axis = 0; axis < 3; ++axis) {
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    for (std::uint32_t j = 0; j < g.dims[a1]; ++j)
      for (std::uint32_t i = 0; i < g.dims[a2]; ++i) {
        std::array<std::uint32_t, 3> c{};
        c[a1] = j;
        c[a2] = i;
        for (std::uint32_t t = 0; t < g.dims[axis]; ++t) {
          c[axis] = t;
          f[t] = dist[g.index(c[0], c[1], c[2])];
        }
        line(g.dims[axis]);
        for (std::uint32_t t = 0; t < g.dims[axis]; ++t) {
          c[axis] = t;
          dist[g.index(c[0], c[1], c[2])] = f[t];
        }
      }
  }
  return dist;
}

/// Bits of a voxel after joint rasterization.
enum VoxelBits : std::uint8_t {
  voxel_a = 1,       ///< a face of A meets the voxel
  voxel_b = 2,       ///< a face of B meets the voxel
  voxel_keep_a = 4,  ///< a constrained ("keep") face of A meets it: tied to the source
  voxel_keep_b = 8,  ///< a constrained face of B meets it: tied to the sink
};

/// The three kinds of voxel of eq. 2: no surface, one model's surface, both.
enum class VoxelKind : std::uint8_t { empty = 0, boundary = 1, intersection = 2 };

inline VoxelKind voxel_kind(std::uint8_t bits) {
  const bool a = bits & voxel_a, b = bits & voxel_b;
  return a && b ? VoxelKind::intersection : (a || b ? VoxelKind::boundary : VoxelKind::empty);
}

/// Joint rasterization: one byte of VoxelBits per voxel.
struct VoxelRaster {
  VoxelGrid grid;
  std::vector<std::uint8_t> bits;
};

/// Marks the voxels outside one model: ORs `flag` into flags[v] for every voxel reached by a
/// 6-connected flood from the grid's outer voxels through voxels without `model_bit`. The
/// rasterized surface is 6-tight (every voxel a face meets is marked), so a closed model's
/// inside is not reached; for an open one the flood leaks and everything counts as outside.
/// Requires flags.size() == the grid's size and `flag` not set before. Linear in the voxels.
inline void mark_outside(const VoxelRaster& r, std::uint8_t model_bit, std::vector<std::uint8_t>& flags,
                         std::uint8_t flag) {
  // A scanline flood: each step fills one open run along x and seeds the open runs beside it
  // in the four neighbouring rows (no division per voxel, rows in memory order).
  const VoxelGrid& g = r.grid;
  const std::size_t nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
  if (nx == 0 || ny == 0 || nz == 0) return;
  const std::uint8_t* bits = r.bits.data();
  std::uint8_t* f = flags.data();
  auto open = [&](std::size_t v) { return !(f[v] & flag) && !(bits[v] & model_bit); };
  std::vector<std::array<std::uint32_t, 3>> stack;
  // Seeds the start of every open run of row (y, z) within [x0, x1].
  auto seed_runs = [&](std::size_t x0, std::size_t x1, std::size_t y, std::size_t z) {
    const std::size_t row = nx * (y + ny * z);
    for (std::size_t x = x0; x <= x1; ++x)
      if (open(row + x) && (x == x0 || !open(row + x - 1)))
        stack.push_back({static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y), static_cast<std::uint32_t>(z)});
  };
  for (std::size_t z = 0; z < nz; ++z)
    for (std::size_t y = 0; y < ny; ++y)
      if (y == 0 || z == 0 || y + 1 == ny || z + 1 == nz)
        seed_runs(0, nx - 1, y, z);
      else {
        seed_runs(0, 0, y, z);
        seed_runs(nx - 1, nx - 1, y, z);
      }
  while (!stack.empty()) {
    const auto [sx, sy, sz] = stack.back();
    stack.pop_back();
    const std::size_t row = nx * (sy + ny * std::size_t(sz));
    if (!open(row + sx)) continue;
    std::size_t x0 = sx, x1 = sx;
    while (x0 > 0 && open(row + x0 - 1)) --x0;
    while (x1 + 1 < nx && open(row + x1 + 1)) ++x1;
    for (std::size_t x = x0; x <= x1; ++x) f[row + x] |= flag;
    if (sy > 0) seed_runs(x0, x1, sy - 1, sz);
    if (sy + 1 < ny) seed_runs(x0, x1, sy + 1, sz);
    if (sz > 0) seed_runs(x0, x1, sy, sz - 1);
    if (sz + 1 < nz) seed_runs(x0, x1, sy, sz + 1);
  }
}

}  // namespace graft
