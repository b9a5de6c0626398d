// SPDX-License-Identifier: GPL-3.0-or-later
// Definitions for transition_surface.h (compiled into graft::instances).
#pragma once

#include <graft/composition/transition_surface.h>
#include <graft/core/error.h>

#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>

#include <unordered_map>

namespace graft {

TransitionSurface transition_surface(const VoxelGrid& g, const std::vector<std::uint8_t>& labels) {
  if (labels.size() != g.size())
    throw Error(ErrorCategory::invalid_argument, "transition_surface: one label per voxel is needed");
  TransitionSurface s;
  std::unordered_map<std::uint64_t, std::uint32_t> corner_id;
  const std::uint64_t cx = g.dims[0] + 1ull, cy = g.dims[1] + 1ull;
  auto corner = [&](std::uint32_t x, std::uint32_t y, std::uint32_t z) {
    const std::uint64_t key = x + cx * (y + cy * std::uint64_t(z));
    auto [it, fresh] = corner_id.try_emplace(key, static_cast<std::uint32_t>(s.points.size()));
    if (fresh) s.points.push_back(g.low_corner(x, y, z));
    return it->second;
  };
  for (std::uint32_t z = 0; z < g.dims[2]; ++z)
    for (std::uint32_t y = 0; y < g.dims[1]; ++y)
      for (std::uint32_t x = 0; x < g.dims[0]; ++x) {
        const std::uint8_t l = labels[g.index(x, y, z)];
        for (int axis = 0; axis < 3; ++axis) {
          std::array<std::uint32_t, 3> q{x, y, z};
          if (++q[axis] >= g.dims[axis] || labels[g.index(q[0], q[1], q[2])] == l) continue;
          // The side at coordinate q[axis] along `axis`, spanned by the two other axes.
          const int u = (axis + 1) % 3, v = (axis + 2) % 3;
          std::array<std::uint32_t, 3> c = q;
          auto at = [&](int du, int dv) {
            std::array<std::uint32_t, 3> p = c;
            p[u] += du, p[v] += dv;
            return corner(p[0], p[1], p[2]);
          };
          // (u, v, axis) is right-handed: counter-clockwise in (u, v) faces +axis.
          std::array<std::uint32_t, 4> quad{at(0, 0), at(1, 0), at(1, 1), at(0, 1)};
          if (l == 1) std::swap(quad[1], quad[3]);  // B on the low side: face -axis
          s.quads.push_back(quad);
        }
      }
  return s;
}

void transition_surface_mesh(const TransitionSurface& s, SurfaceMesh& out) {
  std::vector<Point_3> points;
  points.reserve(s.points.size());
  for (const auto& p : s.points) points.emplace_back(p[0], p[1], p[2]);
  std::vector<std::array<std::size_t, 3>> tris;
  tris.reserve(2 * s.quads.size());
  for (const auto& q : s.quads) {
    tris.push_back({q[0], q[1], q[2]});
    tris.push_back({q[0], q[2], q[3]});
  }
  namespace PMP = CGAL::Polygon_mesh_processing;
  PMP::orient_polygon_soup(points, tris);  // keeps the orientation where it is consistent; splits pinches
  out.clear();
  PMP::polygon_soup_to_polygon_mesh(points, tris, out);
}

}  // namespace graft
