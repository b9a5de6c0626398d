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
  // Fast path: a soup that is already an oriented manifold without unused points goes in face
  // by face (vertex i is point i). add_face refuses a bad edge, and one walk around each vertex
  // finds a vertex whose faces form two fans, which add_face lets through. Anything else goes
  // the slow way: CGAL orients the soup and splits pinched vertices.
  {
    using Index = SurfaceMesh::size_type;
    out.reserve(static_cast<Index>(points.size()), static_cast<Index>(3 * polys.size() / 2 + 3),
                static_cast<Index>(polys.size()));
    for (const auto& p : points) out.add_vertex(p);
    std::vector<std::uint32_t> degree(points.size(), 0);
    bool ok = true;
    for (const auto& t : polys) {
      const SurfaceMesh::Vertex_index a(static_cast<Index>(t[0])), b(static_cast<Index>(t[1])),
          c(static_cast<Index>(t[2]));
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || out.add_face(a, b, c) == SurfaceMesh::null_face()) {
        ok = false;
        break;
      }
      ++degree[t[0]], ++degree[t[1]], ++degree[t[2]];
    }
    for (auto v : out.vertices()) {
      if (!ok) break;
      if (degree[v.idx()] == 0) {
        ok = false;
        break;
      }
      std::uint32_t faces = 0;
      for (auto h : CGAL::halfedges_around_target(out.halfedge(v), out)) faces += !out.is_border(h);
      ok = faces == degree[v.idx()];
    }
    if (ok) return;
  }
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
