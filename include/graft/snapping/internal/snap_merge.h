// SPDX-License-Identifier: GPL-3.0-or-later
// Snapping stage "the merge" (the paper's §6): the snapped parts cut where they overlap, the
// cut borders zipped, the band round the seam re-meshed and crossings unfolded, and the
// result checked against what the merge should leave (internal; included by
// snap_pipeline_impl.h). The cuts are internal/overlap_cut.h's and region_cut() below; parts
// that share their overlap point for point are joined by internal/shared_join.h.
#pragma once

#include <graft/snapping/internal/correspondence.h>
#include <graft/snapping/internal/crossings.h>
#include <graft/snapping/internal/overlap_cut.h>
#include <graft/snapping/internal/shared_join.h>
#include <graft/snapping/snap_impl.h>

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/shape_predicates.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <queue>
#include <set>
#include <string>
#include <unordered_set>
#include <vector>

namespace graft {
namespace internal {
namespace snapping {

// Keeps the part of `p` where f > 0, cutting edges where f crosses 0 (linear interpolation).
// Only the triangles flagged in `near` are looked at; `src` receives, per point of the result,
// the part's vertex it is (none for a point on the cut).
inline ClippedPart clip_positive(const Part& p, const std::vector<double>& f, const std::vector<char>& near,
                                 std::vector<std::uint32_t>& src) {
  ClippedPart out;
  src.clear();
  std::vector<std::uint32_t> number(p.size(), none);
  auto vid = [&](std::uint32_t v) {
    if (number[v] == none) {
      number[v] = static_cast<std::uint32_t>(out.points.size());
      out.points.push_back(p.pos[v]);
      out.on_cut.push_back(0);
      src.push_back(v);
    }
    return number[v];
  };
  std::unordered_map<std::uint64_t, std::uint32_t> cut;
  auto cut_point = [&](std::uint32_t u, std::uint32_t v) {  // f[u] > 0 >= f[v]
    const std::uint64_t key = (std::uint64_t(std::min(u, v)) << 32) | std::max(u, v);
    auto it = cut.find(key);
    if (it != cut.end()) return it->second;
    double t = f[u] / (f[u] - f[v]);
    if (!std::isfinite(t)) t = 1;
    t = std::clamp(t, 0.0, 1.0);
    V3 x;
    for (int c = 0; c < 3; ++c) x[c] = p.pos[u][c] + t * (p.pos[v][c] - p.pos[u][c]);
    const std::uint32_t id = static_cast<std::uint32_t>(out.points.size());
    out.points.push_back(x);
    out.on_cut.push_back(1);
    src.push_back(none);
    cut.emplace(key, id);
    return id;
  };
  for (std::size_t ti = 0; ti < p.tris.size(); ++ti) {
    if (!near[ti]) continue;
    const auto& t = p.tris[ti];
    const bool in[3] = {f[t[0]] > 0, f[t[1]] > 0, f[t[2]] > 0};
    const int count = in[0] + in[1] + in[2];
    if (count == 0) continue;
    if (count == 3) {
      out.triangles.push_back({vid(t[0]), vid(t[1]), vid(t[2])});
      out.face_origin.push_back(ti);
      continue;
    }
    // Rotate so that corner 0 is the odd one out (inside when count == 1, outside when 2).
    int s = 0;
    for (int k = 0; k < 3; ++k)
      if (in[k] == (count == 1)) s = k;
    const std::uint32_t a = t[s], b = t[(s + 1) % 3], c = t[(s + 2) % 3];
    if (count == 1) {
      out.triangles.push_back({vid(a), cut_point(a, b), cut_point(a, c)});
      out.face_origin.push_back(ti);
    } else {  // a outside, b and c inside: the quad b, c, ca, ab
      const std::uint32_t pb = vid(b), pc = vid(c), ab = cut_point(b, a), ac = cut_point(c, a);
      const double d1 = dist(out.points[pb], out.points[ac]), d2 = dist(out.points[pc], out.points[ab]);
      if (d1 <= d2) {
        out.triangles.push_back({pb, pc, ac});
        out.triangles.push_back({pb, ac, ab});
      } else {
        out.triangles.push_back({pb, pc, ab});
        out.triangles.push_back({pc, ac, ab});
      }
      out.face_origin.push_back(ti);
      out.face_origin.push_back(ti);
    }
  }
  return out;
}

// The value of a per-zone-vertex function of part p at the surface point of p's region nearest
// to x: nearest region vertex, then the closest point on its triangles, barycentric. Also
// the distance to that point.
inline double interpolate_at(const Part& p, const Zone& z, const KdTree& tree, const std::vector<double>& phi,
                             const V3& x, double& distance) {
  double d2;
  const auto r = tree.nearest(x, inf, d2);
  distance = std::sqrt(d2);
  if (r == KdTree::none) return 0;
  const std::uint32_t v = z.vertex[z.region[r]];
  double best = d2, value = phi[z.region[r]];
  for (std::uint32_t i = p.vt_off[v]; i < p.vt_off[v + 1]; ++i) {
    const auto& t = p.tris[p.vt[i]];
    if (z.local[t[0]] == none || z.local[t[1]] == none || z.local[t[2]] == none) continue;
    // Closest point on the triangle by its barycentric coordinates in the plane, clamped.
    const V3 e0 = sub(p.pos[t[1]], p.pos[t[0]]), e1 = sub(p.pos[t[2]], p.pos[t[0]]), w = sub(x, p.pos[t[0]]);
    const double a00 = dot(e0, e0), a01 = dot(e0, e1), a11 = dot(e1, e1), b0 = dot(w, e0), b1 = dot(w, e1);
    const double det = a00 * a11 - a01 * a01;
    if (!(det > 0)) continue;
    double s = (a11 * b0 - a01 * b1) / det, u = (a00 * b1 - a01 * b0) / det;
    if (s < 0 || u < 0 || s + u > 1) continue;  // outside: a neighbouring triangle or the vertex holds it
    V3 c;
    for (int k = 0; k < 3; ++k) c[k] = p.pos[t[0]][k] + s * e0[k] + u * e1[k];
    const double e2 = dot(sub(x, c), sub(x, c));
    if (e2 < best) {
      best = e2;
      value = (1 - s - u) * phi[z.local[t[0]]] + s * phi[z.local[t[1]]] + u * phi[z.local[t[2]]];
    }
  }
  distance = std::sqrt(best);
  return value;
}

// Re-meshes the triangles flagged in `in` (isotropic remeshing, CGAL) without touching the
// rest, and writes the whole mesh to `out`. The band is copied into a mesh of its own (so that
// the cost follows the band, not the mesh) and re-meshed to edge length h with its border
// constrained: border vertices stay, border edges are not collapsed but may be split at their
// midpoints. Moved vertices are not projected back onto the band: the band is a few edges
// wide and relaxation moves them in their tangent planes, so the error is second order in the
// move, and projection costs as much as the rest of the re-meshing. A triangle outside the
// band that held a split edge is then split into a fan at the new points, so that the band
// fits back without cracks.
// `mark` labels input triangles; `marked` receives the label per face of `out` (band faces and
// the triangles that took a split border edge: 1).
inline void remesh_band(const std::vector<V3>& points, const std::vector<std::array<std::uint32_t, 3>>& tris,
                        const std::vector<std::uint32_t>& off, const std::vector<std::uint32_t>& around,
                        const std::vector<char>& in, double h, int iterations, const std::vector<char>& mark,
                        SurfaceMesh& out, std::vector<char>& marked) {
  marked.clear();
  namespace PMP = CGAL::Polygon_mesh_processing;
  SurfaceMesh sub;
  auto orig = sub.add_property_map<SurfaceMesh::Vertex_index, std::uint32_t>("v:graft_orig", none).first;
  std::vector<SurfaceMesh::Vertex_index> to_sub(points.size(), SurfaceMesh::null_vertex());
  for (std::size_t f = 0; f < tris.size(); ++f) {
    if (!in[f]) continue;
    std::array<SurfaceMesh::Vertex_index, 3> t;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = tris[f][k];
      if (to_sub[v] == SurfaceMesh::null_vertex()) {
        to_sub[v] = sub.add_vertex(Point_3(points[v][0], points[v][1], points[v][2]));
        orig[to_sub[v]] = v;
      }
      t[k] = to_sub[v];
    }
    if (sub.add_face(t[0], t[1], t[2]) == SurfaceMesh::null_face()) {  // not a clean band: leave it
      soup_to_mesh(points, tris, out);
      if (out.number_of_faces() == tris.size()) marked = mark;
      return;
    }
  }
  // CGAL 5.5's tangential relaxation fails on degenerate triangles (a zero-area sliver the
  // zip made): such a band is left as it is.
  bool clean = CGAL::is_valid_polygon_mesh(sub);
  for (auto f : sub.faces()) clean = clean && !PMP::is_degenerate_triangle_face(f, sub);
  if (!clean) {
    soup_to_mesh(points, tris, out);
    if (out.number_of_faces() == tris.size()) marked = mark;
    return;
  }
  PMP::isotropic_remeshing(sub.faces(), h, sub,
                           CGAL::parameters::number_of_iterations(static_cast<unsigned>(iterations))
                               .collapse_constraints(false)
                               .do_project(false));
  sub.collect_garbage();
  // Points: the input's, then the band's new ones.
  std::vector<V3> pts(points);
  std::vector<std::uint32_t> sub_number(sub.num_vertices(), none);
  for (auto v : sub.vertices()) {
    if (orig[v] != none) {  // an original vertex: the remesher may have moved it (not on the border)
      sub_number[v.idx()] = orig[v];
      pts[orig[v]] = {sub.point(v).x(), sub.point(v).y(), sub.point(v).z()};
    } else {
      sub_number[v.idx()] = static_cast<std::uint32_t>(pts.size());
      pts.push_back({sub.point(v).x(), sub.point(v).y(), sub.point(v).z()});
    }
  }
  // Border runs a -> new points -> b (in the outside triangle's orientation): that triangle
  // (a, b, x) becomes a fan (a, m1, x), (m1, m2, x), ..., (mk, b, x).
  std::unordered_map<std::uint32_t, std::array<std::vector<std::uint32_t>, 3>>
      fans;  // outside triangle -> run per edge
  std::vector<char> seen(sub.num_halfedges(), 0);
  for (auto hd : sub.halfedges()) {
    if (!sub.is_border(hd) || seen[hd.idx()] || orig[sub.source(hd)] == none) continue;
    // Walk the loop from an original vertex.
    std::vector<std::uint32_t> run{orig[sub.source(hd)]};
    for (auto x = hd;; x = sub.next(x)) {
      seen[x.idx()] = 1;
      const auto t = sub.target(x);
      if (orig[t] == none) {
        run.push_back(sub_number[t.idx()]);
        continue;
      }
      run.push_back(orig[t]);
      if (run.size() > 2) {
        const std::uint32_t a = run.front(), b = run.back();
        for (std::uint32_t j = off[a]; j < off[a + 1]; ++j) {
          const std::uint32_t f = around[j];
          if (in[f]) continue;
          const auto& tri = tris[f];
          for (int k = 0; k < 3; ++k)
            if (tri[k] == a && tri[(k + 1) % 3] == b) fans[f][k] = run;
        }
      }
      run.assign(1, orig[t]);
      if (sub.next(x) == hd || seen[sub.next(x).idx()]) break;
    }
  }
  std::vector<std::array<std::uint32_t, 3>> res;
  res.reserve(tris.size());
  for (std::size_t f = 0; f < tris.size(); ++f) {
    if (in[f]) continue;
    const auto& tri = tris[f];
    const auto it = fans.find(static_cast<std::uint32_t>(f));
    if (it == fans.end()) {
      res.push_back(tri);
      marked.push_back(mark[f]);
      continue;
    }
    const auto& runs = it->second;
    const int split = !runs[0].empty() + !runs[1].empty() + !runs[2].empty();
    if (split == 1) {  // a fan from the corner opposite the split edge
      int k = 0;
      while (runs[k].empty()) ++k;
      const auto& run = runs[k];
      const std::uint32_t x = tri[(k + 2) % 3];
      for (std::size_t i = 0; i + 1 < run.size(); ++i) res.push_back({run[i], run[i + 1], x});
    } else {  // several split edges: a fan around a new point at the centroid
      const std::uint32_t c = static_cast<std::uint32_t>(pts.size());
      V3 g{0, 0, 0};
      for (auto v : tri)
        for (int d = 0; d < 3; ++d) g[d] += pts[v][d] / 3;
      pts.push_back(g);
      for (int k = 0; k < 3; ++k) {
        std::vector<std::uint32_t> run = runs[k];
        if (run.empty()) run = {tri[k], tri[(k + 1) % 3]};
        for (std::size_t i = 0; i + 1 < run.size(); ++i) res.push_back({run[i], run[i + 1], c});
      }
    }
    marked.resize(res.size(), 1);
  }
  for (auto f : sub.faces()) {
    std::array<std::uint32_t, 3> t;
    int k = 0;
    for (auto v : CGAL::vertices_around_face(sub.halfedge(f), sub)) t[k++] = sub_number[v.idx()];
    res.push_back(t);
    marked.push_back(1);
  }
  // Drop the points the band no longer uses; points are renumbered in order of first use.
  std::vector<std::uint32_t> number(pts.size(), none);
  std::vector<V3> used;
  for (auto& t : res)
    for (auto& v : t) {
      if (number[v] == none) number[v] = static_cast<std::uint32_t>(used.size()), used.push_back(pts[v]);
      v = number[v];
    }
  soup_to_mesh(used, res, out);
  if (out.number_of_faces() != res.size()) marked.assign(out.number_of_faces(), 1);  // rebuilt: check all
}

// Merge (§6): A keeps the side of its overlap away from its loop, B the side away from its own,
// split in the middle by A's normalised distance to its loop (carried over to B by closest
// points), with a gap of about one edge that the zipper bridges; then the band around the seam
// is re-meshed.
// What a merge should leave: the parts' pieces joined where they lie on each other, and the
// border loops that the other part does not cover (at least half of their vertices).
struct MergeTarget {
  std::size_t pieces = 0, loops = 0;
};

inline MergeTarget merge_target(const Part& a, const Part& b, const PartCut& cut_a, const PartCut& cut_b) {
  const std::uint32_t na = static_cast<std::uint32_t>(a.size());
  UnionFind sets(a.size() + b.size());
  std::vector<char> used(a.size() + b.size(), 0), covered(a.size() + b.size(), 0);
  for (const auto* p : {&a, &b}) {
    const std::uint32_t base = p == &a ? 0u : na;
    for (const auto& t : p->tris) {
      sets.unite(base + t[0], base + t[1]), sets.unite(base + t[0], base + t[2]);
      for (auto v : t) used[base + v] = 1;
    }
  }
  for (const auto& [v, w] : cut_a.touch) sets.unite(v, na + w), covered[v] = 1;
  for (const auto& [v, w] : cut_b.touch) sets.unite(na + v, w), covered[na + v] = 1;
  MergeTarget t;
  for (std::uint32_t v = 0; v < used.size(); ++v) t.pieces += used[v] && sets.find(v) == v;
  for (const auto* p : {&a, &b}) {
    const std::uint32_t base = p == &a ? 0u : na;
    for (const auto& loop : p->loops) {
      std::size_t c = 0;
      for (auto v : loop) c += covered[base + v];
      t.loops += 2 * c < loop.size();
    }
  }
  return t;
}

// What is wrong with a merged mesh against what the merge should leave (see snap.h).
struct MergeFlaws {
  bool flawed = false;
  std::size_t score = 0;  // how bad: 0 for none (see merge_flaws)
  std::string message;
};

inline MergeFlaws merge_flaws(const SurfaceMesh& merged, const Part& a, const Part& b, const MergeTarget& target,
                              const std::vector<std::uint32_t>& check_a, const std::vector<std::uint32_t>& check_b,
                              SnapResult& r) {
  MergeFlaws out;
  const double edge = 0.5 * (a.mean_edge + b.mean_edge);
  // Surface lost: points of the parts near the overlap (`check_a`, `check_b`) farther from the
  // merged surface than from the other part's surface, by more than a quarter edge (a cut that
  // took away more than the other part gives back); lost_distance is the most by which any is.
  // Surface added: the merged mesh's points near the overlap against both parts' surfaces
  // (added_distance, the farthest). Distances to the triangles within an edge of the checked
  // points' box (AABB trees).
  std::size_t lost = 0;
  double lost_by = 0, added_by = 0;
  {
    CGAL::Bbox_3 box;
    for (auto v : check_a) box += CGAL::Bbox_3(a.pos[v][0], a.pos[v][1], a.pos[v][2], a.pos[v][0], a.pos[v][1], a.pos[v][2]);
    for (auto v : check_b) box += CGAL::Bbox_3(b.pos[v][0], b.pos[v][1], b.pos[v][2], b.pos[v][0], b.pos[v][1], b.pos[v][2]);
    const CGAL::Bbox_3 grown(box.xmin() - edge, box.ymin() - edge, box.zmin() - edge, box.xmax() + edge,
                             box.ymax() + edge, box.zmax() + edge);
    auto pt = [](const V3& q) { return Point_3(q[0], q[1], q[2]); };
    using Triangles = std::vector<Kernel::Triangle_3>;
    using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, CGAL::AABB_triangle_primitive<Kernel, Triangles::const_iterator>>>;
    auto part_triangles = [&](const Part& p) {
      Triangles t;
      for (const auto& tri : p.tris) {
        const Kernel::Triangle_3 x(pt(p.pos[tri[0]]), pt(p.pos[tri[1]]), pt(p.pos[tri[2]]));
        if (CGAL::do_overlap(x.bbox(), grown)) t.push_back(x);
      }
      return t;
    };
    Triangles in_merged, in_a, in_b;
    for (auto f : merged.faces()) {
      const auto h0 = merged.halfedge(f);
      const Kernel::Triangle_3 x(merged.point(merged.source(h0)), merged.point(merged.target(h0)),
                                 merged.point(merged.target(merged.next(h0))));
      if (CGAL::do_overlap(x.bbox(), grown)) in_merged.push_back(x);
    }
    both([&] { in_a = part_triangles(a); }, [&] { in_b = part_triangles(b); });
    if (in_merged.empty()) {
      lost = check_a.size() + check_b.size();
    } else {
      Tree to_merged(in_merged.begin(), in_merged.end()), to_a(in_a.begin(), in_a.end()), to_b(in_b.begin(), in_b.end());
      for_blocks(3, 1, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
          Tree& t = i == 0 ? to_merged : i == 1 ? to_a : to_b;
          if (!t.empty()) t.build(), t.accelerate_distance_queries();
        }
      });
      auto distance = [](const Tree& t, const Point_3& x) {
        return t.empty() ? inf : std::sqrt(CGAL::to_double(t.squared_distance(x)));
      };
      // A point that the other mesh holds at the same place is at distance 0: no query.
      struct PointHash {
        std::size_t operator()(const V3& p) const {
          std::size_t h = std::hash<double>()(p[0]);
          h = h * 0x9e3779b97f4a7c15ULL ^ std::hash<double>()(p[1]);
          return h * 0x9e3779b97f4a7c15ULL ^ std::hash<double>()(p[2]);
        }
      };
      std::unordered_set<V3, PointHash> in_out, in_parts;
      for (auto v : merged.vertices()) {
        const Point_3& x = merged.point(v);
        if (CGAL::do_overlap(x.bbox(), grown)) in_out.insert(V3{x.x(), x.y(), x.z()});
      }
      for (const Part* p : {&a, &b})
        for (const auto& q : p->pos)
          if (in_out.count(q)) in_parts.insert(q);
      // The queries, in parallel: what is left to measure (counts and maxima, in any order).
      std::vector<std::pair<V3, char>> todo;  // a point and its kind: 0 of A, 1 of B, 2 of the merged mesh
      for (const auto* side : {&check_a, &check_b}) {
        const Part& p = side == &check_a ? a : b;
        for (auto v : *side)
          if (!in_out.count(p.pos[v])) todo.push_back({p.pos[v], side == &check_a ? 0 : 1});
      }
      for (const auto& q : in_out)
        if (!in_parts.count(q)) todo.push_back({q, 2});
      std::mutex m;
      for_blocks(todo.size(), 256, [&](std::size_t begin, std::size_t end) {
        std::size_t n = 0;
        double by = 0, add = 0;
        for (std::size_t i = begin; i < end; ++i) {
          const Point_3 x = pt(todo[i].first);
          if (todo[i].second == 2) {
            add = std::max(add, std::min(distance(to_a, x), distance(to_b, x)));
            continue;
          }
          // A point cut from its part may lie as far from the merged mesh as from the other
          // part (the parts bent onto each other keep a gap), and a quarter edge more.
          const double d = distance(to_merged, x), base = std::min(distance(todo[i].second == 0 ? to_b : to_a, x), d);
          n += d > base + 0.25 * edge;
          by = std::max(by, d - base);
        }
        const std::lock_guard<std::mutex> lock(m);
        lost += n, lost_by = std::max(lost_by, by), added_by = std::max(added_by, add);
      });
    }
  }
  r.pieces = piece_count(merged);
  // A border left open where both snapped parts have surface (within two mean edges of each,
  // for most of its points) should have been zipped, whatever the loop counts say.
  std::size_t loops_in_overlap = 0;
  if (r.open_loops > 0) {
    const KdTree near_a(a.pos, false), near_b(b.pos, false);
    const double tol2 = 4 * edge * edge;
    std::vector<char> seen(merged.num_halfedges(), 0);
    for (auto h : merged.halfedges()) {
      if (!merged.is_border(h) || seen[h.idx()]) continue;
      std::size_t n = 0, both_near = 0;
      for (auto x = h; !seen[x.idx()]; x = merged.next(x)) {
        seen[x.idx()] = 1;
        const auto& q = merged.point(merged.target(x));
        const KdTree::Point p{q.x(), q.y(), q.z()};
        double d2;
        ++n;
        both_near += near_a.nearest(p, tol2, d2) != KdTree::none && near_b.nearest(p, tol2, d2) != KdTree::none;
      }
      loops_in_overlap += 2 * both_near > n;
    }
  }
  auto excess = [](std::size_t x, std::size_t want) { return x > want ? x - want : 0; };
  // A tear (an open loop, a piece apart) weighs more than a crossing pair, which a fold of a
  // few faces makes by the dozen.
  out.score = 100 * (excess(r.open_loops, target.loops) + excess(r.pieces, target.pieces) + loops_in_overlap) +
              r.new_self_intersections + lost;
  out.flawed = out.score > 0;
  r.lost_points = lost;
  r.lost_distance = lost_by;
  r.added_distance = added_by;
  if (out.flawed)
    out.message = "the merged mesh has " + std::to_string(r.open_loops) + " border loops (the parts leave " +
                  std::to_string(target.loops) + " unjoined), " + std::to_string(r.pieces) + " pieces (" +
                  std::to_string(target.pieces) + " expected) and " + std::to_string(r.new_self_intersections) +
                  " pairs of crossing faces; " + std::to_string(loops_in_overlap) +
                  " border loops lie where both parts have surface: the parts' borders did not zip into one seam "
                  "where they overlap; " +
                  std::to_string(lost) +
                  " points of the parts lie farther from the merged mesh than from the other part, by more than a quarter "
                  "edge; try a wider overlap, or "
                  "--no-merge to keep the snapped parts apart";
  return out;
}

// The cut of the first SnapPaste merges: A kept beyond the middle of its snapping regions
// (its distance to the paired loop in units of R), B where its foot on A's region lies
// before that middle. Only the paired loops' regions are cut. It leaves the parts where they
// do not lie on each other (a bent overlap) cut on one line, where the overlap cut keeps both.
inline void region_cut(const Part& a, const Zone& za, const Part& b, const Zone& zb, PartCut& ca, PartCut& cb) {
  const double h = 0.5 * (a.mean_edge + b.mean_edge);
  std::vector<double> phi(za.vertex.size());  // A's distance to its loop in units of its region
  for (std::size_t i = 0; i < za.vertex.size(); ++i) phi[i] = za.d[i] / std::max(za.R[za.pair[i]], 1e-300);
  double Rmin = inf;
  for (double R : za.R) Rmin = std::min(Rmin, R);
  const double delta = 0.5 * h / Rmin;
  ca.f.assign(a.size(), 1e30), cb.f.assign(b.size(), 1e30);
  for (std::size_t i = 0; i < za.vertex.size(); ++i)
    ca.f[za.vertex[i]] = std::isfinite(phi[i]) ? phi[i] - (0.5 + delta) : 1e30;
  const KdTree atree = region_tree(a, za);
  std::vector<double> phi_b(zb.region.size());
  for_blocks(zb.region.size(), 512, [&](std::size_t begin, std::size_t end) {
    for (std::size_t q = begin; q < end; ++q) {
      double d;
      phi_b[q] = interpolate_at(a, za, atree, phi, b.pos[zb.vertex[zb.region[q]]], d);
    }
  });
  for (std::size_t q = 0; q < zb.region.size(); ++q) cb.f[zb.vertex[zb.region[q]]] = (0.5 - delta) - phi_b[q];
  auto near_of = [&](const Part& p, const Zone& z) {
    std::vector<char> near(p.tris.size(), 0);
    for (std::size_t t = 0; t < p.tris.size(); ++t) {
      bool in = true;
      for (auto v : p.tris[t]) {
        const std::uint32_t i = z.local[v];
        in = in && i != none && z.d[i] <= z.reach[z.pair[i]] + 8 * h;
      }
      near[t] = in;
    }
    return near;
  };
  ca.near = near_of(a, za), cb.near = near_of(b, zb);
}

// Cuts both parts as `cut_a` and `cut_b` say, zips the cut borders, re-meshes the band around
// the seam and unfolds crossings (see merge()).
inline void merge_cut(const Part& a, const Zone& za, const Part& b, const Zone& zb, const SnapOptions& opt,
                      const PartCut& cut_a, const PartCut& cut_b, SurfaceMesh& out, SnapResult& r) {
  namespace PMP = CGAL::Polygon_mesh_processing;
  const double h = 0.5 * (a.mean_edge + b.mean_edge);
  const std::vector<double>&fa = cut_a.f, &fb = cut_b.f;
  const std::vector<char>&near_a = cut_a.near, &near_b = cut_b.near;
  std::vector<std::uint32_t> src_a, src_b;
  const ClippedPart ca = clip_positive(a, fa, near_a, src_a), cb = clip_positive(b, fb, near_b, src_b);
  StitchOptions so;
  so.pair_distance = std::max(6 * h, 4 * r.mean_after);
  // No pin-hole is filled: a fan over a loop of cut points can fold, and CGAL 5.5's
  // tangential relaxation fails on the band around it.
  so.fill_perimeter = 0;
  so.smooth_iterations = 0;  // below, after the welding
  so.smooth_distance = 2 * h;
  StitchedMesh s = stitch(ca, cb, so);
  r.seam_loops = s.paired_loops;
  // Where the parts lie exactly on each other, their cut lines do too (the overlap cut is
  // antisymmetric on shared points): each cut point of B that coincides with one of A (to
  // 1e-6 of an edge) becomes it, and the zip's triangles between the two lines, which then
  // repeat a corner, go. The parts are joined edge to edge there, without a strip of flat
  // triangles (which cross their neighbours, and whose unfolding flattened the surface round
  // them). Only when every cut point of B has its match (a seam partly welded and partly
  // zipped would put three triangles on an edge); otherwise the zipped seam is smoothed.
  {
    const std::uint32_t na = static_cast<std::uint32_t>(ca.points.size()), nb = static_cast<std::uint32_t>(cb.points.size());
    std::vector<KdTree::Point> cut_pts;
    std::vector<std::uint32_t> cut_ids;
    for (std::uint32_t v = 0; v < na; ++v)
      if (ca.on_cut[v]) cut_pts.push_back(s.points[v]), cut_ids.push_back(v);
    std::vector<std::uint32_t> to(s.points.size());
    std::iota(to.begin(), to.end(), 0u);
    std::size_t welded = 0, cut_b = 0;
    const KdTree tree(cut_pts, false);
    const double eps = 1e-6 * h;
    for (std::uint32_t v = na; v < na + nb; ++v) {
      if (!cb.on_cut[v - na]) continue;
      ++cut_b;
      double d2;
      const auto k = cut_pts.empty() ? KdTree::none : tree.nearest(s.points[v], eps * eps, d2);
      if (k != KdTree::none) to[v] = cut_ids[k], ++welded;
    }
    // Every cut point of A must have its match too.
    bool all_a = welded > 0 && welded == cut_b;
    if (all_a) {
      std::vector<KdTree::Point> b_cut;
      for (std::uint32_t v = na; v < na + nb; ++v)
        if (cb.on_cut[v - na]) b_cut.push_back(s.points[v]);
      const KdTree tb(b_cut, false);
      for (std::size_t i = 0; i < cut_pts.size() && all_a; ++i) {
        double d2;
        all_a = tb.nearest(cut_pts[i], eps * eps, d2) != KdTree::none;
      }
    }
    if (all_a) {
      const std::size_t kept = internal::remap_triangles(s.triangles, to, [&](std::size_t t, std::size_t into) {
        if (t < s.origin.size()) s.origin[into] = s.origin[t];
      });
      if (s.origin.size() > kept) s.origin.resize(kept);
      r.welded_points = welded;
    } else {
      r.welded_points = 0;
      smooth_seam(s, 2, so.smooth_weight);
    }
  }
  // The whole mesh: the zipped overlap, then the far triangles of A and of B, sharing the
  // points where they meet.
  std::size_t near_triangles = s.triangles.size();
  std::vector<char> seam(s.triangles.size(), 0);
  for (std::size_t t = 0; t < s.triangles.size(); ++t) seam[t] = s.origin[t] == FaceOrigin::seam;
  std::size_t far_b_start = 0;  // the first far triangle of B
  std::vector<char> far_bent;   // per far triangle, in order
  {
    const std::size_t total = s.triangles.size() + a.tris.size() + b.tris.size();
    s.triangles.reserve(total), seam.reserve(total), far_bent.reserve(a.tris.size() + b.tris.size());
    s.points.reserve(s.points.size() + a.size() + b.size());
  }
  for (const auto* side : {&a, &b}) {
    const bool is_a = side == &a;
    if (!is_a) far_b_start = s.triangles.size();
    const auto& src = is_a ? src_a : src_b;
    const auto& near = is_a ? near_a : near_b;
    const std::uint32_t base = is_a ? 0u : static_cast<std::uint32_t>(ca.points.size());
    std::vector<std::uint32_t> index(side->size(), none);
    for (std::uint32_t i = 0; i < src.size(); ++i)
      if (src[i] != none) index[src[i]] = base + i;
    for (std::size_t t = 0; t < side->tris.size(); ++t) {
      if (near[t]) continue;
      std::array<std::uint32_t, 3> tri;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = side->tris[t][k];
        if (index[v] == none) index[v] = static_cast<std::uint32_t>(s.points.size()), s.points.push_back(side->pos[v]);
        tri[k] = index[v];
      }
      s.triangles.push_back(tri);
      seam.push_back(0);
      // A far triangle with a corner that did not move rigidly (the fade zone) counts as near
      // for the self-intersection check.
      const Zone& z = is_a ? za : zb;
      bool bent = false;
      for (auto v : side->tris[t]) {
        const std::uint32_t i = z.local[v];
        bent = bent || (i != none && z.d[i] < z.D[z.pair[i]]);
      }
      far_bent.push_back(bent);
    }
  }
  // Islands: small pieces of only near triangles that the cut made (a corner on a cut line),
  // every corner from the parts lying on the other part: slivers where the cut lines of the
  // two parts wove across each other, with the other part's surface there. They go.
  {
    UnionFind sets(s.points.size());
    for (const auto& t : s.triangles) sets.unite(t[0], t[1]), sets.unite(t[0], t[2]);
    std::vector<std::uint32_t> faces(s.points.size(), 0);
    std::vector<char> far(s.points.size(), 0), cut(s.points.size(), 0), bare(s.points.size(), 0);
    for (std::size_t t = 0; t < s.triangles.size(); ++t) {
      const std::uint32_t root = sets.find(s.triangles[t][0]);
      ++faces[root];
      if (t >= near_triangles) far[root] = 1;
    }
    std::vector<char> covered_a(a.size(), 0), covered_b(b.size(), 0);
    for (const auto& [v, w] : cut_a.touch) covered_a[v] = 1;
    for (const auto& [v, w] : cut_b.touch) covered_b[v] = 1;
    const std::uint32_t na = static_cast<std::uint32_t>(ca.points.size()), nb = static_cast<std::uint32_t>(cb.points.size());
    for (std::uint32_t v = 0; v < na + nb && v < s.points.size(); ++v) {
      const bool on_cut = v < na ? ca.on_cut[v] : cb.on_cut[v - na];
      const std::uint32_t from = v < na ? src_a[v] : src_b[v - na];
      if (on_cut) cut[sets.find(v)] = 1;
      if (!on_cut && from != none && !(v < na ? covered_a[from] : covered_b[from])) bare[sets.find(v)] = 1;
    }
    // An island with a corner the overlap cut did not find on the other part (its foot there
    // was on that part's border) still goes when all of its corners lie on the rest of the
    // merged mesh, within a quarter edge: it is a copy of surface the mesh has.
    std::vector<char> drop(s.points.size(), 0);
    {
      std::vector<std::uint32_t> candidates;
      for (std::uint32_t v = 0; v < s.points.size(); ++v)
        if (sets.find(v) == v && faces[v] > 0 && faces[v] <= 64 && !far[v] && cut[v])
          bare[v] ? candidates.push_back(v) : void(drop[v] = 1);
      const double tol2 = 0.0625 * h * h;
      for (const std::uint32_t root : candidates) {
        std::vector<std::uint32_t> corners;
        V3 lo{inf, inf, inf}, hi{-inf, -inf, -inf};
        for (std::size_t t = 0; t < near_triangles; ++t)
          if (sets.find(s.triangles[t][0]) == root)
            for (auto v : s.triangles[t]) {
              corners.push_back(v);
              for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], s.points[v][k]), hi[k] = std::max(hi[k], s.points[v][k]);
            }
        std::sort(corners.begin(), corners.end());
        corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
        std::vector<Kernel::Triangle_3> others;
        auto pt = [&](std::uint32_t v) { return Point_3(s.points[v][0], s.points[v][1], s.points[v][2]); };
        for (const auto& tri : s.triangles) {
          if (sets.find(tri[0]) == root) continue;
          bool meets = true;
          for (int k = 0; k < 3 && meets; ++k) {
            const double a0 = std::min({s.points[tri[0]][k], s.points[tri[1]][k], s.points[tri[2]][k]});
            const double a1 = std::max({s.points[tri[0]][k], s.points[tri[1]][k], s.points[tri[2]][k]});
            meets = a1 >= lo[k] - h && a0 <= hi[k] + h;
          }
          if (meets) others.emplace_back(pt(tri[0]), pt(tri[1]), pt(tri[2]));
        }
        bool on_rest = !others.empty();
        for (std::size_t i = 0; i < corners.size() && on_rest; ++i) {
          const Point_3 p = pt(corners[i]);
          double best = inf;
          for (const auto& tri : others) best = std::min(best, CGAL::to_double(CGAL::squared_distance(p, tri)));
          on_rest = best <= tol2;
        }
        drop[root] = on_rest;
      }
    }
    std::size_t kept = 0;
    for (std::size_t t = 0; t < near_triangles; ++t) {
      const std::uint32_t root = sets.find(s.triangles[t][0]);
      if (drop[root]) continue;
      s.triangles[kept] = s.triangles[t], seam[kept] = seam[t];
      if (t < s.origin.size()) s.origin[kept] = s.origin[t];
      ++kept;
    }
    const std::size_t dropped = near_triangles - kept;
    if (dropped > 0) {
      s.triangles.erase(s.triangles.begin() + kept, s.triangles.begin() + near_triangles);
      seam.erase(seam.begin() + kept, seam.begin() + near_triangles);
      if (s.origin.size() >= near_triangles) s.origin.erase(s.origin.begin() + kept, s.origin.begin() + near_triangles);
      near_triangles = kept;
      far_b_start -= dropped;
    }
  }
  // Per triangle: 1 made near the overlap or moved other than rigidly, 2 a far face of A that
  // moved rigidly, 3 one of B.
  std::vector<char> near_mark(s.triangles.size(), 2), marked;
  std::fill(near_mark.begin(), near_mark.begin() + near_triangles, 1);
  std::fill(near_mark.begin() + far_b_start, near_mark.end(), 3);
  for (std::size_t i = 0; i < far_bent.size(); ++i)
    if (far_bent[i]) near_mark[near_triangles + i] = 1;
  // The band: seam triangles and `remesh_rings` rings of triangles around them.
  if (opt.remesh_rings > 0) {
    const std::size_t nt = s.triangles.size();
    std::vector<std::uint32_t> off(s.points.size() + 1, 0), around;
    for (const auto& t : s.triangles)
      for (auto v : t) ++off[v + 1];
    for (std::size_t v = 0; v < s.points.size(); ++v) off[v + 1] += off[v];
    around.resize(off.back());
    std::vector<std::uint32_t> fill(off.begin(), off.end() - 1);
    for (std::uint32_t t = 0; t < nt; ++t)
      for (auto v : s.triangles[t]) around[fill[v]++] = t;
    std::vector<char> in(nt, 0);
    std::vector<std::uint32_t> band;
    for (std::uint32_t t = 0; t < nt; ++t)
      if (seam[t]) in[t] = 1, band.push_back(t);
    for (int ring = 0; ring < opt.remesh_rings; ++ring) {
      const std::size_t n = band.size();
      for (std::size_t i = 0; i < n; ++i)
        for (auto v : s.triangles[band[i]])
          for (std::uint32_t j = off[v]; j < off[v + 1]; ++j)
            if (!in[around[j]]) in[around[j]] = 1, band.push_back(around[j]);
    }
    remesh_band(s.points, s.triangles, off, around, in, h, opt.remesh_iterations, near_mark, out, marked);
  } else {
    soup_to_mesh(s.points, s.triangles, out);
    marked = out.number_of_faces() == near_mark.size() ? near_mark : std::vector<char>(out.number_of_faces(), 1);
  }
  r.open_loops = border_loop_count(out);
  // New self-intersections: pairs of crossing faces of which one was made near the overlap, or
  // which are far faces of different parts (far faces of one part moved rigidly together, so
  // their crossings are the input's own). Candidates: the near faces and every face with a
  // corner in their bounding box.
  auto mark_of = [&](SurfaceMesh::Face_index f) { return f.idx() < marked.size() ? marked[f.idx()] : char(1); };
  CGAL::Bbox_3 box;
  for (auto f : out.faces())
    if (mark_of(f) == 1) box += face_box(out, f);
  std::vector<SurfaceMesh::Face_index> near;
  for (auto f : out.faces()) {
    bool in = mark_of(f) == 1;
    for (auto v : corners(out, f)) in = in || CGAL::do_overlap(box, out.point(v).bbox());
    if (in) near.push_back(f);
  }
  using FacePair = std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>;
  std::vector<FacePair> pairs;
  auto find_new = [&](const std::vector<SurfaceMesh::Face_index>& faces) {
    pairs.clear();
    std::vector<FacePair> all;
    crossing_faces(out, faces, all);
    for (const auto& [f, g] : all)
      if (mark_of(f) == 1 || mark_of(g) == 1 || mark_of(f) != mark_of(g)) pairs.push_back({f, g});
  };
  find_new(near);
  // Where faces cross (a fold where the snap pressed one surface onto a narrower one), smooth
  // the vertices around them and look again, a few rounds: Laplacian steps on the crossing
  // faces' vertices and two rings around them, the mesh's border vertices kept.
  for (int round = 0; round < opt.unfold_rounds && !pairs.empty(); ++round) {
    std::vector<char> pick(out.num_vertices(), 0);
    std::vector<SurfaceMesh::Vertex_index> todo;
    for (const auto& [f, g] : pairs)
      for (auto x : {f, g})
        for (auto v : CGAL::vertices_around_face(out.halfedge(x), out))
          if (!pick[v.idx()]) pick[v.idx()] = 1, todo.push_back(v);
    for (int ring = 0; ring < 2; ++ring) {
      const std::size_t n = todo.size();
      for (std::size_t i = 0; i < n; ++i)
        for (auto w : CGAL::vertices_around_target(out.halfedge(todo[i]), out))
          if (!pick[w.idx()]) pick[w.idx()] = 1, todo.push_back(w);
    }
    for (int step = 0; step < 3; ++step) {
      std::vector<Point_3> next(todo.size());
      for (std::size_t i = 0; i < todo.size(); ++i) {
        const auto v = todo[i];
        next[i] = out.point(v);
        if (out.is_border(v)) continue;
        double c[3] = {0, 0, 0};
        int k = 0;
        for (auto w : CGAL::vertices_around_target(out.halfedge(v), out))
          c[0] += out.point(w).x(), c[1] += out.point(w).y(), c[2] += out.point(w).z(), ++k;
        if (k == 0) continue;
        const auto& p = out.point(v);
        next[i] = Point_3(0.5 * p.x() + 0.5 * c[0] / k, 0.5 * p.y() + 0.5 * c[1] / k, 0.5 * p.z() + 0.5 * c[2] / k);
      }
      for (std::size_t i = 0; i < todo.size(); ++i) out.point(todo[i]) = next[i];
    }
    r.unfold_rounds = round + 1;
    // Only faces around the moved points can have changed (every crossing pair had its
    // corners moved): look again among them and the faces whose box meets theirs.
    CGAL::Bbox_3 moved_box;
    for (auto v : todo) moved_box += out.point(v).bbox();
    std::vector<SurfaceMesh::Face_index> again;
    for (auto f : near)
      if (CGAL::do_overlap(face_box(out, f), moved_box)) again.push_back(f);
    find_new(again);
  }
  r.new_self_intersections = pairs.size();
}

// The merge (§6): both parts cut where they overlap, the cut borders zipped, the band around
// the seam re-meshed and crossings unfolded. Two cuts: the overlap cut (internal/
// overlap_cut.h: each point of the overlap goes to the part it lies deeper in, whatever the
// loops), first when `overlap_first` (the fit laid the parts on each other), and the region
// cut; when the first leaves flaws, the other is tried and the result with fewer is kept. Only the
// triangles near the overlap are clipped and zipped (the rest of each part is copied), so
// the cost follows the overlap.
inline MergeFlaws merge(const Part& a, const Zone& za, const Part& b, const Zone& zb, const SnapOptions& opt,
                        bool overlap_first, bool refined, SurfaceMesh& out, SnapResult& r) {
  const double h = 0.5 * (a.mean_edge + b.mean_edge);
  double Rmax = 0;
  for (double R : za.R) Rmax = std::max(Rmax, R);
  for (double R : zb.R) Rmax = std::max(Rmax, R);
  PartCut cut_a, cut_b;
  overlap_cut(a, b, 2 * Rmax + 4 * h, std::max(4 * r.mean_after, 0.5 * h), cut_a, cut_b);
  const MergeTarget target = merge_target(a, b, cut_a, cut_b);
  // The points whose surface the merge must keep: the corners of the triangles it clips.
  std::vector<std::uint32_t> check_a, check_b;
  for (const auto* side : {&a, &b}) {
    const PartCut& c = side == &a ? cut_a : cut_b;
    std::vector<char> in(side->size(), 0);
    for (std::size_t t = 0; t < side->tris.size(); ++t)
      if (c.near[t])
        for (auto v : side->tris[t]) in[v] = 1;
    auto& list = side == &a ? check_a : check_b;
    for (std::uint32_t v = 0; v < in.size(); ++v)
      if (in[v]) list.push_back(v);
  }
  // Parts that the fit laid on each other are cut by the overlap cut first; parts bent onto
  // each other (they keep a gap), by the region cut first. The region cut is made only when
  // it is tried.
  PartCut region_a, region_b;
  if (!overlap_first) region_cut(a, za, b, zb, region_a, region_b);
  // Parts that share their overlap exactly are joined on what they share.
  if (overlap_first) {
    // Which points Soft-ICP moved other than rigidly (their part's transform beyond the zone).
    auto bent_points = [h](const Part& p, const Zone& z) {
      std::vector<char> bent(p.size(), 0);
      for (auto v : z.vertex) bent[v] = dist(p.pos[v], z.global(p.rest[v])) > 1e-9 * h;
      return bent;
    };
    const std::vector<char> bent_a = bent_points(a, za), bent_b = bent_points(b, zb);
    SurfaceMesh joined;
    SnapResult s = r;
    if (merge_shared(a, b, check_a, check_b, refined, joined, s, &bent_a, &bent_b)) {
      const MergeFlaws shared_flaws = merge_flaws(joined, a, b, target, check_a, check_b, s);
      if (!shared_flaws.flawed) {
        out = std::move(joined);
        r = std::move(s);
        return shared_flaws;
      }
    }
  }
  const PartCut* first_a = overlap_first ? &cut_a : &region_a;
  const PartCut* first_b = overlap_first ? &cut_b : &region_b;
  merge_cut(a, za, b, zb, opt, *first_a, *first_b, out, r);
  MergeFlaws flaws = merge_flaws(out, a, b, target, check_a, check_b, r);
  if (!flaws.flawed) return flaws;
  if (overlap_first) region_cut(a, za, b, zb, region_a, region_b);
  SurfaceMesh other;
  SnapResult s = r;
  merge_cut(a, za, b, zb, opt, overlap_first ? region_a : cut_a, overlap_first ? region_b : cut_b, other, s);
  const MergeFlaws other_flaws = merge_flaws(other, a, b, target, check_a, check_b, s);
  if (other_flaws.score < flaws.score) {
    out = std::move(other);
    r = std::move(s);
    flaws = other_flaws;
  }
  return flaws;
}

}  // namespace snapping
}  // namespace internal
}  // namespace graft
