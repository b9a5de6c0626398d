// SPDX-License-Identifier: GPL-3.0-or-later
// Definitions for mesh_report.h. Include this only to inspect a mesh type other than
// graft::SurfaceMesh (whose instantiation is compiled in graft::instances).
#pragma once

#include <graft/core/mesh_report.h>
#include <graft/core/internal/index_maps.h>

#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/shape_predicates.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/named_params_helper.h>
#include <CGAL/Kernel_traits.h>
#include <CGAL/tags.h>

#include <boost/property_map/property_map.hpp>

#include <cmath>
#include <iterator>
#include <vector>

namespace graft {

namespace internal {
// Counts the output of a CGAL algorithm without storing it.
struct Counting_output {
  std::size_t* n;
  using iterator_category = std::output_iterator_tag;
  using value_type = void;
  using difference_type = std::ptrdiff_t;
  using pointer = void;
  using reference = void;
  Counting_output& operator*() { return *this; }
  Counting_output& operator++() { return *this; }
  Counting_output operator++(int) { return *this; }
  template <class T>
  Counting_output& operator=(const T&) {
    ++*n;
    return *this;
  }
};
}  // namespace internal

template <class FaceGraph>
MeshReport inspect_mesh(const FaceGraph& mesh, const InspectOptions& options) {
  namespace PMP = CGAL::Polygon_mesh_processing;
  using GT = boost::graph_traits<FaceGraph>;
  MeshReport r;

  const auto vpm = get(CGAL::vertex_point, mesh);
  r.faces = static_cast<std::size_t>(std::distance(faces(mesh).begin(), faces(mesh).end()));
  r.edges = static_cast<std::size_t>(std::distance(edges(mesh).begin(), edges(mesh).end()));

  // Vertices, isolated ones, finiteness, bounding box.
  bool first = true;
  for (auto v : vertices(mesh)) {
    if (halfedge(v, mesh) == GT::null_halfedge()) {
      ++r.isolated_vertices;
      continue;
    }
    ++r.vertices;
    const auto& p = get(vpm, v);
    const double c[3] = {CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())};
    if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2])) {
      ++r.non_finite_points;
      continue;
    }
    for (int i = 0; i < 3; ++i) {
      if (first || c[i] < r.bbox_min[i]) r.bbox_min[i] = c[i];
      if (first || c[i] > r.bbox_max[i]) r.bbox_max[i] = c[i];
    }
    first = false;
  }
  if (!first) {
    double d2 = 0;
    for (int i = 0; i < 3; ++i) d2 += (r.bbox_max[i] - r.bbox_min[i]) * (r.bbox_max[i] - r.bbox_min[i]);
    r.bbox_diagonal = std::sqrt(d2);
  }

  r.triangle_mesh = r.faces > 0 && CGAL::is_triangle_mesh(mesh);

  // Border edges and loops: walk each border cycle once.
  const internal::Dense_index<FaceGraph, typename GT::halfedge_descriptor> hid(mesh, halfedges(mesh));
  std::vector<char> seen(hid.size(), 0);
  for (auto h : halfedges(mesh)) {
    if (!CGAL::is_border(h, mesh)) continue;
    ++r.border_edges;
    if (seen[hid(h)]) continue;
    ++r.border_loops;
    auto g = h;
    do {
      seen[hid(g)] = 1;
      g = next(g, mesh);
    } while (g != h && !seen[hid(g)]);
  }
  r.closed = r.faces > 0 && r.border_edges == 0;

  internal::Counting_output nmv{&r.non_manifold_vertices};
  PMP::non_manifold_vertices(mesh, nmv);

  if (options.measures && r.faces > 0) {
    const internal::Dense_index<FaceGraph, typename GT::face_descriptor> fid(mesh, faces(mesh));
    std::vector<std::size_t> component(fid.size(), 0);
    r.components = PMP::connected_components(mesh, boost::make_iterator_property_map(component.begin(), fid.map()),
                                             CGAL::parameters::face_index_map(fid.map()));
  }
  r.euler_characteristic = static_cast<long>(r.vertices) - static_cast<long>(r.edges) + static_cast<long>(r.faces);
  if (options.measures && r.closed && r.manifold())
    r.genus = (2 * static_cast<long>(r.components) - r.euler_characteristic) / 2;

  if (r.triangle_mesh && r.non_finite_points == 0) {
    if (options.measures) {
      internal::Counting_output deg{&r.degenerate_faces};
      PMP::degenerate_faces(mesh, deg);
      r.area = CGAL::to_double(PMP::area(mesh));
      if (r.closed && r.manifold()) r.volume = CGAL::to_double(PMP::volume(mesh));
    }
    if (options.self_intersections) {
      std::size_t pairs = 0;
      internal::Counting_output si{&pairs};
#if defined(CGAL_LINKED_WITH_TBB)
      PMP::self_intersections<CGAL::Parallel_tag>(mesh, si);
#else
      PMP::self_intersections<CGAL::Sequential_tag>(mesh, si);
#endif
      r.self_intersections = pairs;
    }
  }
  return r;
}

}  // namespace graft
