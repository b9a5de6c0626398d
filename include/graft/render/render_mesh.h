// SPDX-License-Identifier: GPL-3.0-or-later
// From a CGAL FaceGraph to the renderer's plain arrays.
#pragma once

#include <graft/core/color.h>
#include <graft/core/error.h>
#include <graft/core/internal/index_maps.h>
#include <graft/render/render.h>

#include <CGAL/boost/graph/iterator.h>
#include <CGAL/boost/graph/properties.h>

#include <vector>

namespace graft::render {

/// The triangles of `mesh` for render(): polygons are drawn as fans from their first corner.
/// `face_colors` is empty (every face gets `color`) or one colour per face in the order of
/// faces(mesh); a polygon's triangles all get its colour.
/// Throws Error(invalid_argument) when face_colors has the wrong size. Complexity: O(V + F).
template <class FaceGraph>
RenderMesh to_render_mesh(const FaceGraph& mesh, const std::vector<Rgb>& face_colors = {},
                          Rgb color = Rgb{200, 200, 205}) {
  using GT = boost::graph_traits<FaceGraph>;
  const std::size_t nf = static_cast<std::size_t>(std::distance(faces(mesh).begin(), faces(mesh).end()));
  if (!face_colors.empty() && face_colors.size() != nf)
    throw Error(ErrorCategory::invalid_argument, std::to_string(face_colors.size()) + " face colours for " +
                                                      std::to_string(nf) + " faces");
  RenderMesh out;
  out.color = color;
  const auto vpm = get(CGAL::vertex_point, mesh);
  const graft::internal::Dense_index<FaceGraph, typename GT::vertex_descriptor> vid(mesh, vertices(mesh));
  std::vector<std::uint32_t> number(vid.size());
  for (auto v : vertices(mesh)) {
    number[vid(v)] = static_cast<std::uint32_t>(out.points.size());
    const auto& p = get(vpm, v);
    out.points.push_back({CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())});
  }
  std::size_t i = 0;
  for (auto f : faces(mesh)) {
    std::vector<std::uint32_t> poly;
    for (auto v : CGAL::vertices_around_face(halfedge(f, mesh), mesh)) poly.push_back(number[vid(v)]);
    for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
      out.triangles.push_back({poly[0], poly[k], poly[k + 1]});
      if (!face_colors.empty()) out.face_colors.push_back(face_colors[i]);
    }
    ++i;
  }
  return out;
}

}  // namespace graft::render
