// SPDX-License-Identifier: GPL-3.0-or-later
// Snapping stage "shared join": the merge of two parts that share their overlap exactly (two
// parts cut from one mesh with a band in common, snapped back): one mesh of both parts'
// triangles, those they share once (internal; included by snap_pipeline_impl.h).
#pragma once

#include <graft/core/internal/soup_mesh.h>
#include <graft/snapping/internal/crossings.h>
#include <graft/snapping/snap_impl.h>

#include <algorithm>
#include <array>
#include <set>
#include <utility>
#include <vector>

namespace graft {
namespace internal {
namespace snapping {

// The merge of parts that share their overlap exactly: after the snap, B's points that lie on
// A's to rounding (1e-6 of an edge) are A's points, and the triangles of B that are triangles
// of A (the same three points) are A's; the rest of B's triangles join A's. Two parts cut from
// one mesh with a band in common come back as that mesh, whatever the band's shape and its
// loops. False (nothing written) when no triangle is shared, or when the union is not an
// oriented manifold soup (an edge in more than two triangles, or twice in one direction);
// the caller checks the result like any merge. O((n_A + n_B) log n_A).
// Crossings counted as new (r.new_self_intersections): a triangle of A's against one of B's
// near where they meet; with `bent_a` and `bent_b` (per point of each part: Soft-ICP moved it
// other than rigidly), only pairs with a bent corner: the join adds no triangle, so two
// triangles that each kept their shape and their part's rigid placement crossed already where
// the parts were put (a part cut from a mesh that crosses itself keeps those crossings).
inline bool merge_shared(const Part& a, const Part& b, const std::vector<std::uint32_t>& check_a,
                         const std::vector<std::uint32_t>& check_b, bool refined, SurfaceMesh& out, SnapResult& r,
                         const std::vector<char>* bent_a = nullptr, const std::vector<char>* bent_b = nullptr) {
  const double h = 0.5 * (a.mean_edge + b.mean_edge);
  const double eps = 1e-6 * h;
  // Shared points can only be near the overlap: A's points in the box of both parts' points
  // there (check_a, check_b: the corners of the triangles the merge would clip), grown by an
  // edge; without three of B's points there on A's, the parts share nothing.
  CGAL::Bbox_3 box;
  for (auto v : check_a) box += CGAL::Bbox_3(a.pos[v][0], a.pos[v][1], a.pos[v][2], a.pos[v][0], a.pos[v][1], a.pos[v][2]);
  for (auto v : check_b) box += CGAL::Bbox_3(b.pos[v][0], b.pos[v][1], b.pos[v][2], b.pos[v][0], b.pos[v][1], b.pos[v][2]);
  auto inside = [&](const V3& p) {
    return p[0] >= box.xmin() - h && p[0] <= box.xmax() + h && p[1] >= box.ymin() - h && p[1] <= box.ymax() + h &&
           p[2] >= box.zmin() - h && p[2] <= box.zmax() + h;
  };
  std::vector<KdTree::Point> near_pts;
  std::vector<std::uint32_t> near_ids;
  for (std::uint32_t v = 0; v < a.size(); ++v)
    if (inside(a.pos[v])) near_pts.push_back(a.pos[v]), near_ids.push_back(v);
  if (near_pts.empty()) return false;
  const KdTree tree(near_pts, false);
  auto on_a = [&](const V3& p) {
    double d2;
    const auto k = tree.nearest(p, eps * eps, d2);
    return k == KdTree::none ? none : near_ids[k];
  };
  std::size_t on = 0;
  for (std::size_t i = 0; i < check_b.size() && on < 3; ++i) on += on_a(b.pos[check_b[i]]) != none;
  if (on < 3) return false;
  std::vector<std::array<double, 3>> pts(a.pos.begin(), a.pos.end());
  std::vector<std::uint32_t> to(b.size());
  std::size_t shared_points = 0;
  for (std::uint32_t w = 0; w < b.size(); ++w) {
    const std::uint32_t k = inside(b.pos[w]) ? on_a(b.pos[w]) : none;
    if (k != none) {
      to[w] = k, ++shared_points;
    } else {
      to[w] = static_cast<std::uint32_t>(pts.size()), pts.push_back(b.pos[w]);
    }
  }
  if (shared_points < 3) return false;
  auto key = [](std::array<std::uint32_t, 3> t) {
    std::sort(t.begin(), t.end());
    return t;
  };
  std::set<std::array<std::uint32_t, 3>> of_a;  // A's triangles near the overlap
  for (const auto& t : a.tris)
    if (inside(a.pos[t[0]]) && inside(a.pos[t[1]]) && inside(a.pos[t[2]])) of_a.insert(key(t));
  std::vector<std::array<std::uint32_t, 3>> tris(a.tris.begin(), a.tris.end());
  std::size_t shared_triangles = 0;
  for (const auto& t : b.tris) {
    const std::array<std::uint32_t, 3> m{to[t[0]], to[t[1]], to[t[2]]};
    if (m[0] == m[1] || m[1] == m[2] || m[0] == m[2]) return false;  // B's triangle collapses
    if (of_a.count(key(m))) {
      ++shared_triangles;
      continue;
    }
    tris.push_back(m);
  }
  if (shared_triangles == 0) return false;
  // An oriented manifold soup: each directed edge once, each edge in at most two triangles.
  std::set<std::pair<std::uint32_t, std::uint32_t>> directed;
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k)
      if (!directed.insert({t[k], t[(k + 1) % 3]}).second) return false;
  soup_to_mesh(pts, tris, out);
  r.shared_triangles = shared_triangles;
  r.seam_loops = r.pairs.size();  // the snapped pairs, joined on what they share
  r.open_loops = border_loop_count(out);
  // Crossings that the join made: a triangle of A's against one of B's, near where they meet
  // (and, on refined parts, whose faces there are not the user's, any pair).
  CGAL::Bbox_3 joins;
  for (std::uint32_t w = 0; w < b.size(); ++w)
    if (to[w] < a.size()) joins += CGAL::Bbox_3(b.pos[w][0], b.pos[w][1], b.pos[w][2], b.pos[w][0], b.pos[w][1], b.pos[w][2]);
  joins = CGAL::Bbox_3(joins.xmin() - 2 * h, joins.ymin() - 2 * h, joins.zmin() - 2 * h, joins.xmax() + 2 * h,
                       joins.ymax() + 2 * h, joins.zmax() + 2 * h);
  std::vector<SurfaceMesh::Face_index> near;
  for (auto f : out.faces())
    if (CGAL::do_overlap(face_box(out, f), joins)) near.push_back(f);
  std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> all;
  crossing_faces(out, near, all);
  const std::size_t from_a = a.tris.size();  // soup_to_mesh keeps the triangles' order
  // The soup's points: A's, then B's own (a point of B on one of A's is A's, and lies where A's
  // does): bent as their part says.
  std::vector<char> bent_point;
  if (bent_a && bent_b) {
    bent_point.assign(bent_a->begin(), bent_a->end());
    bent_point.resize(pts.size(), 0);
    for (std::uint32_t w = 0; w < b.size(); ++w)
      if (to[w] >= a.size()) bent_point[to[w]] = (*bent_b)[w];
  }
  auto bent = [&](std::size_t t) {  // a triangle of the soup with a bent corner
    return bent_point.empty() || bent_point[tris[t][0]] || bent_point[tris[t][1]] || bent_point[tris[t][2]];
  };
  r.new_self_intersections = 0;
  for (const auto& [f, g] : all)
    r.new_self_intersections +=
        refined || ((f.idx() < from_a) != (g.idx() < from_a) && (bent(f.idx()) || bent(g.idx())));
  return true;
}

}  // namespace snapping
}  // namespace internal
}  // namespace graft
