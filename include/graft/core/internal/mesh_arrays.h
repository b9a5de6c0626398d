// SPDX-License-Identifier: GPL-3.0-or-later
// A FaceGraph as plain arrays: points and polygons by dense index (internal).
#pragma once

#include <graft/core/internal/index_maps.h>

#include <CGAL/boost/graph/iterator.h>
#include <CGAL/boost/graph/properties.h>

#include <array>
#include <cstdint>
#include <vector>

namespace graft::internal {

struct Mesh_arrays {
  std::vector<std::array<double, 3>> points;
  std::vector<std::vector<std::uint32_t>> faces;
};

// Vertices numbered densely in the order of vertices(mesh); faces in the order of faces(mesh).
template <class FaceGraph>
Mesh_arrays to_arrays(const FaceGraph& mesh) {
  using GT = boost::graph_traits<FaceGraph>;
  Mesh_arrays a;
  const auto vpm = get(CGAL::vertex_point, mesh);
  const Dense_index<FaceGraph, typename GT::vertex_descriptor> vid(mesh, vertices(mesh));
  std::vector<std::uint32_t> number(vid.size());
  for (auto v : vertices(mesh)) {
    number[vid(v)] = static_cast<std::uint32_t>(a.points.size());
    const auto& p = get(vpm, v);
    a.points.push_back({CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())});
  }
  for (auto f : faces(mesh)) {
    std::vector<std::uint32_t> poly;
    for (auto v : CGAL::vertices_around_face(halfedge(f, mesh), mesh)) poly.push_back(number[vid(v)]);
    a.faces.push_back(std::move(poly));
  }
  return a;
}

}  // namespace graft::internal
