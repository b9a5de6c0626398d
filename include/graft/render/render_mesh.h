// SPDX-License-Identifier: GPL-3.0-or-later
// From a CGAL FaceGraph to the renderer's plain arrays.
#pragma once

#include <graft/core/color.h>
#include <graft/core/error.h>
#include <graft/core/internal/mesh_arrays.h>
#include <graft/render/render.h>

#include <vector>

namespace graft::render {

/// The triangles of `mesh` for render(): polygons are drawn as fans from their first corner.
/// `face_colors` is empty (every face gets `color`) or one colour per face in the order of
/// faces(mesh); a polygon's triangles all get its colour.
/// Throws Error(invalid_argument) when face_colors has the wrong size. Complexity: O(V + F).
template <class FaceGraph>
RenderMesh to_render_mesh(const FaceGraph& mesh, const std::vector<Rgb>& face_colors = {},
                          Rgb color = Rgb{200, 200, 205}) {
  const std::size_t nf = static_cast<std::size_t>(std::distance(faces(mesh).begin(), faces(mesh).end()));
  if (!face_colors.empty() && face_colors.size() != nf)
    throw Error(ErrorCategory::invalid_argument,
                std::to_string(face_colors.size()) + " face colours for " + std::to_string(nf) + " faces");
  graft::internal::Mesh_arrays a = graft::internal::to_arrays(mesh);
  RenderMesh out;
  out.color = color;
  out.points = std::move(a.points);
  for (std::size_t i = 0; i < a.faces.size(); ++i) {
    const auto& poly = a.faces[i];
    for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
      out.triangles.push_back({poly[0], poly[k], poly[k + 1]});
      if (!face_colors.empty()) out.face_colors.push_back(face_colors[i]);
    }
  }
  return out;
}

}  // namespace graft::render
