// SPDX-License-Identifier: GPL-3.0-or-later
// Definitions for transform_mesh.h.
#pragma once

#include <graft/core/transform_mesh.h>

#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/boost/graph/properties.h>

namespace graft {

template <class FaceGraph>
void transform_mesh(FaceGraph& mesh, const Transform& t) {
  auto vpm = get(CGAL::vertex_point, mesh);
  using Point = typename boost::property_traits<decltype(vpm)>::value_type;
  for (auto v : vertices(mesh)) {
    const Point& p = get(vpm, v);
    const auto q = t.apply({CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())});
    put(vpm, v, Point(q[0], q[1], q[2]));
  }
  if (t.reverses_orientation()) CGAL::Polygon_mesh_processing::reverse_face_orientations(mesh);
}

template <class FaceGraph>
FaceGraph transformed_copy(const FaceGraph& mesh, const Transform& t) {
  FaceGraph copy(mesh);
  transform_mesh(copy, t);
  return copy;
}

}  // namespace graft
