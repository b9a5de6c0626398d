// SPDX-License-Identifier: GPL-3.0-or-later
// Snapping's crossing test on a merged mesh: the pairs of crossing faces among some of its faces
// (internal; included by snap_pipeline_impl.h and the merge stages).
#pragma once

#include <graft/snapping/snap_impl.h>

#include <CGAL/Polygon_mesh_processing/self_intersections.h>

#include <algorithm>
#include <array>
#include <utility>
#include <vector>

namespace graft {
namespace internal {
namespace snapping {

// The corners of triangle f of m (a direct walk: CGAL's face circulator is several times
// slower over whole meshes).
inline std::array<SurfaceMesh::Vertex_index, 3> corners(const SurfaceMesh& m, SurfaceMesh::Face_index f) {
  const auto h = m.halfedge(f);
  return {m.target(h), m.target(m.next(h)), m.source(h)};
}
inline CGAL::Bbox_3 face_box(const SurfaceMesh& m, SurfaceMesh::Face_index f) {
  const auto c = corners(m, f);
  return m.point(c[0]).bbox() + m.point(c[1]).bbox() + m.point(c[2]).bbox();
}

// The pairs of crossing faces among `faces` of `m` (CGAL's self_intersections), each pair once
// as (smaller, larger), sorted. Large sets are split in two halves along their box's longest
// side, searched at the same time: a face goes into each half its box reaches, so two faces
// that cross meet in the half that holds a point they share.
inline void crossing_faces(const SurfaceMesh& m, const std::vector<SurfaceMesh::Face_index>& faces,
                           std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>>& out) {
  namespace PMP = CGAL::Polygon_mesh_processing;
  using FacePair = std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>;
  out.clear();
  std::vector<FacePair> lo, hi;
  if (faces.size() < 4096) {
    PMP::self_intersections(faces, m, std::back_inserter(out));
  } else {
    std::vector<CGAL::Bbox_3> box(faces.size());
    CGAL::Bbox_3 all;
    for (std::size_t i = 0; i < faces.size(); ++i) box[i] = face_box(m, faces[i]), all += box[i];
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (all.max(k) - all.min(k) > all.max(axis) - all.min(axis)) axis = k;
    std::vector<double> centre(faces.size());
    for (std::size_t i = 0; i < faces.size(); ++i) centre[i] = 0.5 * (box[i].min(axis) + box[i].max(axis));
    std::nth_element(centre.begin(), centre.begin() + centre.size() / 2, centre.end());
    const double split = centre[centre.size() / 2];
    std::vector<SurfaceMesh::Face_index> low, high;
    for (std::size_t i = 0; i < faces.size(); ++i) {
      if (box[i].min(axis) <= split) low.push_back(faces[i]);
      if (box[i].max(axis) >= split) high.push_back(faces[i]);
    }
    both([&] { PMP::self_intersections(low, m, std::back_inserter(lo)); },
         [&] { PMP::self_intersections(high, m, std::back_inserter(hi)); });
    out = std::move(lo);
    out.insert(out.end(), hi.begin(), hi.end());
  }
  for (auto& [f, g] : out)
    if (g < f) std::swap(f, g);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

}  // namespace snapping
}  // namespace internal
}  // namespace graft
