// SPDX-License-Identifier: GPL-3.0-or-later
// Holes closed with a placed model's surface, zipped at their rims (rim_patch.h).
#include <graft/applications/rim_patch.h>
#include <graft/composition/stitch.h>
#include <graft/core/error.h>
#include <graft/core/internal/new_crossings.h>
#include <graft/core/internal/soup_mesh.h>
#include <graft/registration/kd_tree.h>

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace graft {
namespace {

using V = SurfaceMesh::Vertex_index;
using F = SurfaceMesh::Face_index;
using H = SurfaceMesh::Halfedge_index;

bool inside(const Point_3& p, const std::array<double, 6>& b) {
  return p.x() >= b[0] && p.x() <= b[3] && p.y() >= b[1] && p.y() <= b[4] && p.z() >= b[2] && p.z() <= b[5];
}

Point_3 centroid(const SurfaceMesh& m, F f) {
  double c[3] = {0, 0, 0};
  int n = 0;
  for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) {
    for (int k = 0; k < 3; ++k) c[k] += m.point(v)[k];
    ++n;
  }
  n = std::max(n, 1);
  return {c[0] / n, c[1] / n, c[2] / n};
}

// The border loops of `m` with every vertex in `box`, as vertex cycles.
std::vector<std::vector<V>> rims_in(const SurfaceMesh& m, const std::array<double, 6>& box) {
  std::vector<char> seen(m.num_halfedges() + m.number_of_removed_halfedges(), 0);
  std::vector<std::vector<V>> rims;
  for (auto h : m.halfedges()) {
    if (!m.is_border(h) || seen[h.idx()]) continue;
    std::vector<V> loop;
    bool all_in = true;
    for (H x = h; !seen[x.idx()]; x = m.next(x)) {
      seen[x.idx()] = 1;
      all_in = all_in && inside(m.point(m.target(x)), box);
      loop.push_back(m.target(x));
    }
    if (all_in) rims.push_back(std::move(loop));
  }
  return rims;
}

}  // namespace

namespace internal {
void append_faces(const SurfaceMesh& m, const std::function<bool(SurfaceMesh::Face_index)>& keep,
                  std::vector<std::uint32_t>& number, std::vector<std::array<double, 3>>& points,
                  std::vector<std::array<std::uint32_t, 3>>& triangles, std::vector<std::size_t>& from) {
  for (auto f : m.faces()) {
    if (!keep(f)) continue;
    std::array<std::uint32_t, 3> t{};
    int k = 0;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) {
      if (k == 3) break;
      auto& n = number[v.idx()];
      if (n == std::numeric_limits<std::uint32_t>::max()) {
        n = static_cast<std::uint32_t>(points.size());
        const Point_3& p = m.point(v);
        points.push_back({p.x(), p.y(), p.z()});
      }
      t[k++] = n;
    }
    triangles.push_back(t);
    from.push_back(f.idx());
  }
}
}  // namespace internal

bool close_face_set(const SurfaceMesh& m, const std::vector<char>& allowed, std::vector<char>& keep) {
  const std::size_t nf = m.number_of_faces() + m.number_of_removed_faces();
  const std::size_t nv = m.number_of_vertices() + m.number_of_removed_vertices();
  auto neighbours = [&](F f, auto&& visit) {
    for (auto h : CGAL::halfedges_around_face(m.halfedge(f), m)) {
      const H o = m.opposite(h);
      visit(m.is_border(o) ? F() : m.face(o));
    }
  };
  // Gaps: pieces of allowed faces not in the set, meeting neither a border of the mesh nor a
  // face that is not allowed.
  {
    std::vector<char> done(nf, 0);
    for (auto f0 : m.faces()) {
      if (keep[f0.idx()] || done[f0.idx()] || !allowed[f0.idx()]) continue;
      std::vector<F> piece{f0}, stack{f0};
      done[f0.idx()] = 1;
      bool open = false;
      while (!stack.empty()) {
        const F f = stack.back();
        stack.pop_back();
        neighbours(f, [&](F g) {
          if (g == F() || !allowed[g.idx()]) {
            open = true;
          } else if (!keep[g.idx()] && !done[g.idx()]) {
            done[g.idx()] = 1, piece.push_back(g), stack.push_back(g);
          }
        });
      }
      if (!open)
        for (F f : piece) keep[f.idx()] = 1;
    }
  }
  // Pinches: vertices where the set's faces form two fans or more (and whose faces are all
  // allowed) take all their faces.
  for (int round = 0; round <= 20; ++round) {
    std::vector<F> add;
    std::vector<char> seen_v(nv, 0);
    for (auto f : m.faces()) {
      if (!keep[f.idx()]) continue;
      for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) {
        if (seen_v[v.idx()]) continue;
        seen_v[v.idx()] = 1;
        std::vector<char> ring;  // around v: is each face in the set
        bool all_allowed = true;
        for (auto h : CGAL::halfedges_around_target(m.halfedge(v), m)) {
          const bool border = m.is_border(h);
          if (border || !allowed[m.face(h).idx()]) all_allowed = false;
          ring.push_back(!border && keep[m.face(h).idx()]);
        }
        int runs = 0;
        for (std::size_t i = 0; i < ring.size(); ++i) runs += ring[i] && !ring[(i + ring.size() - 1) % ring.size()];
        if (runs > 1 && all_allowed)
          for (auto h : CGAL::halfedges_around_target(m.halfedge(v), m))
            if (!keep[m.face(h).idx()]) add.push_back(m.face(h));
      }
    }
    if (add.empty()) return true;
    for (F f : add) keep[f.idx()] = 1;
  }
  return false;
}

RimPatchResult patch_holes(const SurfaceMesh& mesh, const SurfaceMesh& model, const std::array<double, 6>& box,
                           const std::array<double, 6>& region, const RimPatchOptions& opt, SurfaceMesh& out) {
  out.clear();
  if (!(opt.gap > 0) || !(opt.offset > 0) || !(opt.follow > 0) || !std::isfinite(opt.gap) ||
      !std::isfinite(opt.offset) || !std::isfinite(opt.follow))
    throw Error(ErrorCategory::invalid_argument, "patch_holes: gap, offset and follow must be finite and above 0");
  RimPatchResult r;
  const std::vector<std::vector<V>> rims = rims_in(mesh, box);
  r.rims = rims.size();
  if (rims.empty()) {
    r.failure = "the mesh has no hole's rim in the box";
    return r;
  }

  // The rims, sampled a quarter of the offset apart, for the distance to the nearest rim.
  std::vector<KdTree::Point> samples;
  const double step = opt.offset / 4;
  for (const auto& loop : rims)
    for (std::size_t i = 0; i < loop.size(); ++i) {
      const Point_3 &p = mesh.point(loop[i]), &q = mesh.point(loop[(i + 1) % loop.size()]);
      const int n = std::max(1, static_cast<int>(std::ceil(std::sqrt(CGAL::squared_distance(p, q)) / step)));
      for (int k = 0; k < n; ++k) {
        const double t = static_cast<double>(k) / n;
        samples.push_back({p.x() + t * (q.x() - p.x()), p.y() + t * (q.y() - p.y()), p.z() + t * (q.z() - p.z())});
      }
    }
  const KdTree rim_tree(samples, false);
  auto rim_distance = [&](const Point_3& p, double reach) {
    double d2 = 0;
    return rim_tree.nearest({p.x(), p.y(), p.z()}, reach * reach, d2) == KdTree::none ? reach : std::sqrt(d2);
  };

  // The mesh's faces near the region, for the distance from the model to the mesh.
  std::array<double, 6> near = region;
  for (int k = 0; k < 3; ++k) {
    const double grow = 0.1 * (region[k + 3] - region[k]) + opt.gap;
    near[k] -= grow, near[k + 3] += grow;
  }
  std::vector<F> near_faces;
  for (auto f : mesh.faces())
    if (inside(centroid(mesh, f), near)) near_faces.push_back(f);
  using Primitive = CGAL::AABB_face_graph_triangle_primitive<SurfaceMesh>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
  Tree tree(near_faces.begin(), near_faces.end(), mesh);
  tree.accelerate_distance_queries();

  // Model vertices over a hole: farther than gap from the mesh and than offset from the rims.
  const std::size_t nv = model.number_of_vertices() + model.number_of_removed_vertices();
  const std::size_t nf = model.number_of_faces() + model.number_of_removed_faces();
  std::vector<signed char> over(nv, -1);
  auto is_over = [&](V v) {
    signed char& o = over[v.idx()];
    if (o < 0) {
      const Point_3& p = model.point(v);
      o = rim_distance(p, opt.offset) >= opt.offset &&
          (near_faces.empty() || tree.squared_distance(p) > opt.gap * opt.gap);
    }
    return o == 1;
  };
  std::vector<char> in_region(nf, 0), chosen(nf, 0);
  for (auto f : model.faces()) {
    in_region[f.idx()] = inside(centroid(model, f), region);
    if (!in_region[f.idx()]) continue;
    bool all = true;
    for (auto v : CGAL::vertices_around_face(model.halfedge(f), model)) all = all && is_over(v);
    chosen[f.idx()] = all;
  }
  auto neighbours = [&](F f, auto&& visit) {
    for (auto h : CGAL::halfedges_around_face(model.halfedge(f), model)) {
      const H o = model.opposite(h);
      visit(model.is_border(o) ? F() : model.face(o));
    }
  };
  // Pieces of the chosen faces (through edges); a piece that comes no nearer a rim than the
  // offset and three of its edges is not over one of these holes.
  std::vector<char> keep(nf, 0);
  {
    std::vector<char> done(nf, 0);
    for (auto f0 : model.faces()) {
      if (!chosen[f0.idx()] || done[f0.idx()]) continue;
      std::vector<F> piece{f0}, stack{f0};
      done[f0.idx()] = 1;
      double edges = 0, closest = std::numeric_limits<double>::infinity();
      std::size_t count = 0;
      while (!stack.empty()) {
        const F f = stack.back();
        stack.pop_back();
        for (auto h : CGAL::halfedges_around_face(model.halfedge(f), model)) {
          const Point_3 &p = model.point(model.source(h)), &q = model.point(model.target(h));
          edges += std::sqrt(CGAL::squared_distance(p, q)), ++count;
          closest = std::min(closest, rim_distance(p, 1e30));
        }
        neighbours(f, [&](F g) {
          if (g != F() && chosen[g.idx()] && !done[g.idx()]) done[g.idx()] = 1, piece.push_back(g), stack.push_back(g);
        });
      }
      const double mean_edge = edges / std::max<std::size_t>(count, 1);
      if (closest <= opt.offset + 3 * mean_edge)
        for (F f : piece) keep[f.idx()] = 1;
    }
  }
  // Gaps inside the patch are filled (the model's surface there lies near the mesh's other
  // side, not over its surface), and pinches made whole.
  if (!close_face_set(model, in_region, keep)) {
    r.failure = "the model's patch over the holes stays pinched at a vertex";
    return r;
  }

  // The mesh's faces (unchanged), then the patch's, zipped at the rims.
  ClippedPart a, b;
  auto add_faces = [](const SurfaceMesh& m, const std::vector<char>* take, ClippedPart& part) {
    std::vector<std::uint32_t> number(m.number_of_vertices() + m.number_of_removed_vertices(),
                                      std::numeric_limits<std::uint32_t>::max());
    internal::append_faces(
        m, [&](F f) { return !take || (*take)[f.idx()]; }, number, part.points, part.triangles, part.face_origin);
    part.on_cut.assign(part.points.size(), 0);
  };
  add_faces(mesh, nullptr, a);
  add_faces(model, &keep, b);
  r.patch_faces = b.triangles.size();
  if (b.triangles.empty()) {
    r.failure = "the model has no surface over the holes (farther than the gap from the mesh)";
    return r;
  }
  // Which loops are to be zipped: each rim and each loop of the patch must be paired.
  double longest = 0;
  for (const auto& t : b.triangles)
    for (int k = 0; k < 3; ++k) {
      const auto &p = b.points[t[k]], &q = b.points[t[(k + 1) % 3]];
      longest = std::max(longest, std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                                            (p[2] - q[2]) * (p[2] - q[2])));
    }
  // The strip, zipped with a penalty on folds first and then, if that one is not clean, by the
  // shortest edges across alone.
  std::vector<F> region_faces;
  for (auto f : model.faces())
    if (in_region[f.idx()]) region_faces.push_back(f);
  Tree model_tree(region_faces.begin(), region_faces.end(), model);
  model_tree.accelerate_distance_queries();
  for (const double fold : {4.0, 0.0}) {
    StitchOptions so;
    so.pair_distance = 2 * opt.offset + 2 * longest;
    so.fill_perimeter = 0;
    so.smooth_iterations = 0;
    so.optimal_zip = true;
    so.fold_weight = fold;
    const StitchedMesh s = stitch(a, b, so);
    r.strip_faces = s.triangles.size() - a.triangles.size() - b.triangles.size();
    r.new_crossings = 0;
    r.strip_deviation = 0;
    out.clear();
    std::vector<Point_3> points;
    points.reserve(s.points.size());
    for (const auto& p : s.points) points.emplace_back(p[0], p[1], p[2]);
    if (!internal::build_oriented_manifold(points, s.triangles, out)) {
      out.clear();
      internal::soup_to_mesh(s.points, s.triangles, out);
      r.failure = "the strip between the rims and the model's patch is not manifold";
      continue;
    }
    // Every rim and every loop of the patch zipped: no border vertex of the patch left, none
    // of the mesh's in the box (the patch's points follow the mesh's in `out`).
    const std::uint32_t patch_start = static_cast<std::uint32_t>(a.points.size());
    std::size_t open_patch = 0, open_rim = 0;
    for (auto h : out.halfedges()) {
      if (!out.is_border(h)) continue;
      if (out.target(h).idx() >= patch_start)
        ++open_patch;
      else if (inside(out.point(out.target(h)), box))
        ++open_rim;
    }
    if (open_patch || open_rim) {
      r.failure = "the zip left " + std::to_string(open_rim) + " rim edges and " + std::to_string(open_patch) +
                  " patch edges open (a loop without a partner)";
      return r;  // the same loops are paired whatever the path
    }
    // The strip must follow the model: its triangles' centres and edges' midpoints within
    // options.follow of the model's surface (a strip across a narrow part of a hole, where no
    // model point was over it, would cut the corner).
    double worst = 0;
    for (std::size_t t = a.triangles.size() + b.triangles.size(); t < s.triangles.size(); ++t) {
      const auto& tri = s.triangles[t];
      const auto &p = s.points[tri[0]], &q = s.points[tri[1]], &u = s.points[tri[2]];
      const Point_3 probes[4] = {{(p[0] + q[0] + u[0]) / 3, (p[1] + q[1] + u[1]) / 3, (p[2] + q[2] + u[2]) / 3},
                                 {(p[0] + q[0]) / 2, (p[1] + q[1]) / 2, (p[2] + q[2]) / 2},
                                 {(q[0] + u[0]) / 2, (q[1] + u[1]) / 2, (q[2] + u[2]) / 2},
                                 {(u[0] + p[0]) / 2, (u[1] + p[1]) / 2, (u[2] + p[2]) / 2}};
      for (const auto& x : probes) worst = std::max(worst, model_tree.squared_distance(x));
    }
    r.strip_deviation = std::sqrt(worst);
    if (r.strip_deviation > opt.follow) {
      r.failure = "the strip between the rims and the model's patch strays " + std::to_string(r.strip_deviation) +
                  " from the model (more than " + std::to_string(opt.follow) + ")";
      continue;
    }
    std::vector<std::uint8_t> source(out.number_of_faces(), internal::kUnknownSource);
    std::vector<char> unchanged(out.number_of_faces(), 0);
    for (std::size_t t = 0; t < s.origin.size() && t < source.size(); ++t)
      if (s.origin[t] != FaceOrigin::seam) source[t] = static_cast<std::uint8_t>(s.origin[t]), unchanged[t] = 1;
    r.new_crossings = internal::count_new_crossings(out, source, unchanged, true);
    if (r.new_crossings > 0) {
      r.failure = std::to_string(r.new_crossings) + " pairs of faces cross where the patch meets the mesh";
      continue;
    }
    r.ok = true;
    r.failure.clear();
    return r;
  }
  return r;
}

}  // namespace graft
