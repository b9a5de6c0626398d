// SPDX-License-Identifier: GPL-3.0-or-later
// A triangle soup (points and index triples) into a Surface_mesh (internal).
#pragma once

#include <graft/core/types.h>

#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>

#include <array>
#include <cstdint>
#include <vector>

namespace graft::internal {

// Triangles keep their order; pinched vertices are split (orient_polygon_soup) when the soup
// is not already a valid polygon mesh.
inline void soup_to_mesh(const std::vector<std::array<double, 3>>& pts,
                         const std::vector<std::array<std::uint32_t, 3>>& tris, SurfaceMesh& out) {
  namespace PMP = CGAL::Polygon_mesh_processing;
  std::vector<Point_3> points;
  points.reserve(pts.size());
  for (const auto& p : pts) points.emplace_back(p[0], p[1], p[2]);
  std::vector<std::array<std::size_t, 3>> polys;
  polys.reserve(tris.size());
  for (const auto& t : tris) polys.push_back({t[0], t[1], t[2]});
  out.clear();
  if (!PMP::is_polygon_soup_a_polygon_mesh(polys)) PMP::orient_polygon_soup(points, polys);  // splits pinches
  PMP::polygon_soup_to_polygon_mesh(points, polys, out);
}

// The number of border loops of a mesh (0: closed).
inline std::size_t border_loop_count(const SurfaceMesh& m) {
  std::vector<char> seen(m.num_halfedges() + m.number_of_removed_halfedges(), 0);
  std::size_t loops = 0;
  for (auto h : m.halfedges()) {
    if (!m.is_border(h) || seen[h.idx()]) continue;
    ++loops;
    for (auto x = h; !seen[x.idx()]; x = m.next(x)) seen[x.idx()] = 1;
  }
  return loops;
}

}  // namespace graft::internal
