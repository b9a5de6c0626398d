// SPDX-License-Identifier: GPL-3.0-or-later
// The regular voxel grid over a composition's transition volume, and what each voxel holds.
#pragma once

#include <graft/core/error.h>

#include <array>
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

}  // namespace graft
