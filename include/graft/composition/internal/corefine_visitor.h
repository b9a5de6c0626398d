// SPDX-License-Identifier: GPL-3.0-or-later
// The corefinement visitor the exact join (seam_impl.h) and the rim curtain join
// (rim_patch.cpp) share: it keeps a per-face tag across CGAL's face splits.
#pragma once

#include <CGAL/Polygon_mesh_processing/corefinement.h>

#include <cstdint>

namespace graft {
namespace internal {

// Corefinement visitor: carries each face's source face over to the faces it is split into,
// and, on the transition surface in the second corefinement, keeps the marks of the first
// curve on the edges it splits.
template <class Mesh>
struct SeamVisitor : CGAL::Polygon_mesh_processing::Corefinement::Default_visitor<Mesh> {
  using H = typename Mesh::Halfedge_index;
  using F = typename Mesh::Face_index;
  struct State {
    Mesh* model = nullptr;  // its faces carry their source face in `src`
    typename Mesh::template Property_map<F, std::uint32_t> src;
    Mesh* surface = nullptr;
    typename Mesh::template Property_map<typename Mesh::Edge_index, bool> first_curve;  // on `surface`, may be absent
    bool track_first = false;
    std::uint32_t parent_src = 0;
    bool splitting_first = false;
  };
  State* s;
  explicit SeamVisitor(State* state) : s(state) {}
  void before_subface_creations(F f_old, Mesh& tm) {
    if (&tm == s->model) s->parent_src = s->src[f_old];
  }
  void after_subface_created(F f_new, Mesh& tm) {
    if (&tm == s->model) s->src[f_new] = s->parent_src;
  }
  void before_edge_split(H h, Mesh& tm) {
    s->splitting_first = false;
    if (&tm != s->surface || !s->track_first) return;
    s->splitting_first = s->first_curve[tm.edge(h)];
  }
  void edge_split(H hnew, Mesh& tm) {
    if (&tm != s->surface || !s->splitting_first) return;
    s->first_curve[tm.edge(hnew)] = true;
  }
};

}  // namespace internal
}  // namespace graft
