// SPDX-License-Identifier: GPL-3.0-or-later
// Element -> small integer maps over any FaceGraph, for per-element arrays (internal).
#pragma once

#include <CGAL/boost/graph/named_params_helper.h>

#include <cstddef>
#include <type_traits>
#include <vector>

namespace graft::internal {

/// Maps the vertices, halfedges, edges or faces of a mesh to integers in [0, size()), for
/// indexing std::vectors. Uses the mesh's own index map (Surface_mesh: the element index, which
/// may leave gaps where elements were removed; Polyhedron_3: a map CGAL initialises 0..n-1).
template <class FaceGraph, class Descriptor>
class Dense_index {
  using GT = boost::graph_traits<FaceGraph>;
  static auto make(const FaceGraph& g) {
    if constexpr (std::is_same_v<Descriptor, typename GT::vertex_descriptor>)
      return CGAL::get_initialized_vertex_index_map(g);
    else if constexpr (std::is_same_v<Descriptor, typename GT::halfedge_descriptor>)
      return CGAL::get_initialized_halfedge_index_map(g);
    else if constexpr (std::is_same_v<Descriptor, typename GT::edge_descriptor>)
      return CGAL::get_initialized_edge_index_map(g);
    else
      return CGAL::get_initialized_face_index_map(g);
  }

 public:
  template <class Range>
  Dense_index(const FaceGraph& g, const Range& elements) : map_(make(g)) {
    for (auto d : elements) {
      const std::size_t i = static_cast<std::size_t>(get(map_, d));
      if (i + 1 > size_) size_ = i + 1;
    }
  }
  std::size_t operator()(Descriptor d) const { return static_cast<std::size_t>(get(map_, d)); }
  std::size_t size() const { return size_; }
  /// The underlying CGAL index property map (for boost::iterator_property_map and the like).
  const auto& map() const { return map_; }

 private:
  decltype(make(std::declval<const FaceGraph&>())) map_;
  std::size_t size_ = 0;
};

}  // namespace graft::internal
