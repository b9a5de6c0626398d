// SPDX-License-Identifier: GPL-3.0-or-later
// Stroke cutting stage 6, "the split": the two parts as meshes, from the side of every face.
// Internal; included by stroke_cut_impl.h.
#pragma once

#include <graft/core/error.h>
#include <graft/core/types.h>

#include <CGAL/boost/graph/Euler_operations.h>

#include <array>
#include <string>
#include <vector>

namespace graft {
namespace internal {
namespace cutting {

/// Part s holds the faces of side s (by face index of `m`, a mesh without removed elements),
/// its unused points left out; `loops[s]` counts its border loops. The larger part is `m`
/// without the other side's faces, the smaller built face by face.
/// Throws Error(invalid_argument) for a side other than 0 or 1, Error(internal) if a part would
/// be non-manifold (the smoothing resolves pinches).
/// Complexity: O(F).
inline void split_parts(const SurfaceMesh& m, const std::vector<int>& side, SurfaceMesh (&parts)[2],
                        std::size_t (&loops)[2]) {
  const std::size_t nf = side.size();
  std::size_t count[2] = {0, 0};
  for (auto l : side) {
    if (l != 0 && l != 1)
      throw Error(ErrorCategory::invalid_argument, "stroke cut: a face's side must be 0 or 1 (it is " + std::to_string(l) + ")");
    ++count[l];
  }
  const int big = count[0] >= count[1] ? 0 : 1;
  for (int s = 0; s < 2; ++s) {
    SurfaceMesh& part = parts[s];
    part.clear();
    if (s == big) {
      part = m;
      for (std::size_t f = 0; f < nf; ++f)
        if (side[f] != s) CGAL::Euler::remove_face(part.halfedge(SurfaceMesh::Face_index(f)), part);
      part.collect_garbage();
    } else {
      std::vector<SurfaceMesh::Vertex_index> map(m.number_of_vertices(), SurfaceMesh::null_vertex());
      for (std::size_t f = 0; f < nf; ++f) {
        if (side[f] != s) continue;
        std::array<SurfaceMesh::Vertex_index, 3> tri;
        int k = 0;
        for (auto v : CGAL::vertices_around_face(m.halfedge(SurfaceMesh::Face_index(f)), m)) {
          auto& nv = map[v.idx()];
          if (nv == SurfaceMesh::null_vertex()) nv = part.add_vertex(m.point(v));
          tri[k++] = nv;
        }
        if (part.add_face(tri[0], tri[1], tri[2]) == SurfaceMesh::null_face())
          throw Error(ErrorCategory::internal, "stroke cut: a part came out non-manifold",
                      "please report this mesh and stroke");
      }
    }
    loops[s] = 0;
    std::vector<char> seen(part.number_of_halfedges(), 0);
    for (auto h : part.halfedges()) {
      if (!part.is_border(h) || seen[h.idx()]) continue;
      ++loops[s];
      for (auto x : CGAL::halfedges_around_face(h, part)) seen[x.idx()] = 1;
    }
  }
}

}  // namespace cutting
}  // namespace internal
}  // namespace graft
