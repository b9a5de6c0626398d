// SPDX-License-Identifier: GPL-3.0-or-later
// A triangle soup (points and index triples) into a Surface_mesh (internal).
#pragma once

#include <graft/core/error.h>
#include <graft/core/internal/parallel.h>
#include <graft/core/internal/union_find.h>
#include <graft/core/types.h>

#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>

#include <array>
#include <atomic>
#include <limits>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <unordered_map>
#include <vector>

namespace graft::internal {

// A hash of a point's exact coordinates (their bits), for merging a soup's points that are
// the same: std::unordered_map<std::array<double, 3>, index, PointKey>.
struct PointKey {
  std::size_t operator()(const std::array<double, 3>& p) const {
    std::uint64_t h = 1469598103934665603ull;
    for (double d : p) {
      std::uint64_t u;
      std::memcpy(&u, &d, sizeof u);
      h = (h ^ u) * 1099511628211ull;
      h ^= h >> 29;
    }
    return static_cast<std::size_t>(h);
  }
};

// Numbers the points of meshes put together into one soup: points at the same place are one,
// except two vertices of one mesh there (two sheets of a clean surface touching: merged, they
// would pinch it). The first vertex of a mesh at a place takes the place's point (shared with
// other meshes' vertices and with points asked for by place); another vertex of that mesh
// there gets a point of its own. Meshes are told apart by a number below 64, their vertices by
// index (each answer is kept: asking again for a vertex gives its point). `points` grows as
// points are made.
class PointWelder {
 public:
  explicit PointWelder(std::vector<std::array<double, 3>>& points) : points_(points) {}
  // The point at `p` (the first one made there).
  std::uint32_t place(const std::array<double, 3>& p) {
    auto [it, fresh] = number_.try_emplace(p, static_cast<std::uint32_t>(points_.size()));
    if (fresh) points_.push_back(p);
    return it->second;
  }
  // The point of vertex `v` of mesh `mesh` (< 64), at `p`.
  std::uint32_t vertex(std::uint32_t mesh, std::size_t v, const std::array<double, 3>& p) {
    std::uint32_t& at = cached(mesh, v);
    if (at != none) return at;
    at = place(p);
    claimed_.resize(points_.size(), 0);
    const std::uint64_t bit = std::uint64_t{1} << mesh;
    if (claimed_[at] & bit) {  // another vertex of this mesh is here
      at = static_cast<std::uint32_t>(points_.size());
      points_.push_back(p);
      claimed_.push_back(0);
    }
    claimed_[at] |= bit;
    return at;
  }
  // As vertex(), but onto mesh `onto`: the point a vertex of `onto` took at `p`, if one did (a
  // weld onto that mesh, however many of this mesh's vertices are there).
  std::uint32_t vertex_onto(std::uint32_t onto, std::uint32_t mesh, std::size_t v, const std::array<double, 3>& p) {
    std::uint32_t& at = cached(mesh, v);
    if (at != none) return at;
    const auto it = number_.find(p);
    if (it != number_.end() && it->second < claimed_.size() && (claimed_[it->second] >> onto & 1))
      return at = it->second;
    return vertex(mesh, v, p);
  }

 private:
  static constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
  std::uint32_t& cached(std::uint32_t mesh, std::size_t v) {
    if (cache_.size() <= mesh) cache_.resize(mesh + 1);
    if (cache_[mesh].size() <= v) cache_[mesh].resize(v + 1, none);
    return cache_[mesh][v];
  }
  std::vector<std::array<double, 3>>& points_;
  std::unordered_map<std::array<double, 3>, std::uint32_t, PointKey> number_;
  std::vector<std::uint64_t> claimed_;              // per point: the meshes one of whose vertices took it
  std::vector<std::vector<std::uint32_t>> cache_;  // per mesh, per vertex: its point
};

// Builds `out` from a soup that is an oriented manifold with every point used (vertex i is
// point i, face j is triangle j), setting the halfedges directly: twins from each vertex's
// outgoing edges, border halfedges chained around each hole. Returns false, leaving `out`
// to be cleared, for anything else (an edge used twice the same way, a vertex whose faces
// form two fans, an unused point, a degenerate triangle). O(sum of vertex degree squared).
inline bool build_oriented_manifold(const std::vector<Point_3>& points,
                                    const std::vector<std::array<std::uint32_t, 3>>& tris, SurfaceMesh& out) {
  using Index = SurfaceMesh::size_type;
  using H = SurfaceMesh::Halfedge_index;
  const std::size_t n = points.size(), nt = tris.size();
  constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
  // Directed edges 3t + k: tris[t][k] -> tris[t][k+1], bucketed by tail.
  std::vector<std::uint32_t> start(n + 1, 0);
  for (const auto& t : tris) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || t[0] >= n || t[1] >= n || t[2] >= n) return false;
    for (auto v : t) ++start[v + 1];
  }
  for (std::size_t v = 0; v < n; ++v) {
    if (start[v + 1] == 0) return false;  // an unused point
    start[v + 1] += start[v];
  }
  // Per tail, its directed edges as (head, edge), next to each other in memory.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> outgoing(3 * nt);
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::uint32_t t = 0; t < nt; ++t)
      for (int k = 0; k < 3; ++k) outgoing[fill[tris[t][k]]++] = {tris[t][(k + 1) % 3], 3 * t + k};
  }
  auto head = [&](std::uint32_t e) { return tris[e / 3][(e % 3 + 1) % 3]; };
  auto tail = [&](std::uint32_t e) { return tris[e / 3][e % 3]; };
  std::vector<std::uint32_t> twin(3 * nt, none);
  std::atomic<bool> twice{false};  // some u -> v used twice
  for_blocks(n, 4096, [&](std::size_t begin, std::size_t end) {
    for (std::size_t u = begin; u < end; ++u)
      for (std::uint32_t i = start[u]; i < start[u + 1]; ++i) {
        const auto [v, e] = outgoing[i];
        for (std::uint32_t j = i + 1; j < start[u + 1]; ++j)
          if (outgoing[j].first == v) twice = true;
        for (std::uint32_t j = start[v]; j < start[v + 1]; ++j)
          if (outgoing[j].first == u) twin[e] = outgoing[j].second;
      }
  });
  if (twice) return false;
  // Halfedge 2i + 0 / 2i + 1 of edge i; a directed edge and its twin share an edge.
  std::vector<H> half(3 * nt);
  std::uint32_t edges = 0;
  for (std::uint32_t e = 0; e < 3 * nt; ++e) {
    if (half[e] != H()) continue;
    half[e] = H(static_cast<Index>(2 * edges));
    if (twin[e] != none) half[twin[e]] = H(static_cast<Index>(2 * edges + 1));
    ++edges;
  }
  out.clear();
  out.resize(static_cast<Index>(n), static_cast<Index>(edges), static_cast<Index>(nt));  // no per-element push_back
  for (std::size_t v = 0; v < n; ++v) out.point(SurfaceMesh::Vertex_index(static_cast<Index>(v))) = points[v];
  std::vector<H> border_from(n, H());  // the border halfedge leaving each vertex
  for (std::uint32_t e = 0; e < 3 * nt; ++e) {
    const H h = half[e];
    out.set_target(h, SurfaceMesh::Vertex_index(static_cast<Index>(head(e))));
    if (twin[e] == none) {  // a border edge: the opposite halfedge has no face and leaves head(e)
      const H b = out.opposite(h);
      out.set_target(b, SurfaceMesh::Vertex_index(static_cast<Index>(tail(e))));
      out.set_face(b, SurfaceMesh::null_face());
      if (border_from[head(e)] != H()) return false;  // two holes meet at one vertex
      border_from[head(e)] = b;
    }
  }
  for (std::uint32_t t = 0; t < nt; ++t) {
    const SurfaceMesh::Face_index f(static_cast<Index>(t));
    for (int k = 0; k < 3; ++k) {
      const H h = half[3 * t + k];
      out.set_face(h, f);
      out.set_next(h, half[3 * t + (k + 1) % 3]);
      out.set_halfedge(out.target(h), h);
    }
    out.set_halfedge(f, half[3 * t]);
  }
  // Border halfedges: u -> v is followed by the border halfedge leaving v; a border vertex's
  // halfedge is its incoming border halfedge (Surface_mesh's convention).
  for (std::size_t v = 0; v < n; ++v) {
    const H b = border_from[v];
    if (b == H()) continue;
    const std::uint32_t w = static_cast<std::uint32_t>(out.target(b).idx());
    if (border_from[w] == H()) return false;
    out.set_next(b, border_from[w]);
    out.set_halfedge(out.target(b), b);
  }
  // One fan per vertex: the walk around it meets every face it is in.
  std::atomic<bool> pinched{false};
  for_blocks(n, 4096, [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = begin; v < end && !pinched; ++v) {
      std::uint32_t faces = 0, steps = 0;
      const SurfaceMesh::Vertex_index x(static_cast<Index>(v));
      for (auto h : CGAL::halfedges_around_target(out.halfedge(x), out)) {
        faces += !out.is_border(h);
        if (++steps > start[v + 1] - start[v] + 1) break;
      }
      if (faces != start[v + 1] - start[v]) pinched = true;
    }
  });
  return !pinched;
}

// Renumbers the triangles' corners by `to` (one entry per point) and drops the triangles that
// then repeat a corner, keeping the others in order; keep(from, into) is called for each kept
// triangle (into <= from) so that per-triangle arrays can follow. Returns how many were kept.
template <class Keep>
std::size_t remap_triangles(std::vector<std::array<std::uint32_t, 3>>& tris, const std::vector<std::uint32_t>& to,
                            Keep&& keep) {
  std::size_t kept = 0;
  for (std::size_t t = 0; t < tris.size(); ++t) {
    std::array<std::uint32_t, 3> tri = tris[t];
    for (auto& v : tri) v = to[v];
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) continue;
    tris[kept] = tri;
    keep(t, kept);
    ++kept;
  }
  tris.resize(kept);
  return kept;
}

// Triangles keep their order, one face each; pinched vertices are split (orient_polygon_soup)
// when the soup is not already a valid polygon mesh. Throws Error(invalid_mesh) on a triangle
// with a repeated corner (weld_points' callers drop those first).
inline void soup_to_mesh(const std::vector<std::array<double, 3>>& pts,
                         const std::vector<std::array<std::uint32_t, 3>>& tris, SurfaceMesh& out) {
  namespace PMP = CGAL::Polygon_mesh_processing;
  std::vector<Point_3> points;
  points.reserve(pts.size());
  for (const auto& p : pts) points.emplace_back(p[0], p[1], p[2]);
  out.clear();
  if (build_oriented_manifold(points, tris, out)) return;
  out.clear();
  std::vector<std::array<std::size_t, 3>> polys;
  polys.reserve(tris.size());
  for (const auto& t : tris) {
    // A triangle with a repeated corner has no orientation: CGAL's orienter grew its lists
    // without end on one (a compose of a sphere with a mesh of collinear triangles: 16 GB).
    // Callers index their per-face data by the soup's triangles, so none is dropped here.
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
      throw Error(ErrorCategory::invalid_mesh, "the result would hold a triangle with a repeated corner",
                  "an input has faces of no area or coincident points: repair it first");
    polys.push_back({t[0], t[1], t[2]});
  }
  if (!PMP::is_polygon_soup_a_polygon_mesh(polys)) PMP::orient_polygon_soup(points, polys);  // splits pinches
  PMP::polygon_soup_to_polygon_mesh(points, polys, out);
}

// The number of border loops of a mesh (0: closed).
inline std::size_t border_loop_count(const SurfaceMesh& m) {
  std::vector<char> seen(m.num_halfedges() + m.number_of_removed_halfedges(), 0);
  std::size_t loops = 0;
  for (auto h : m.halfedges()) {
    if (!m.is_border(h) || seen[h.idx()]) continue;
    ++loops;
    for (auto x = h; !seen[x.idx()]; x = m.next(x)) seen[x.idx()] = 1;
  }
  return loops;
}

// Connected components of a mesh (faces joined through shared vertices).
inline std::size_t piece_count(const SurfaceMesh& m) {
  UnionFind sets(m.number_of_vertices() + m.number_of_removed_vertices());
  for (auto e : m.edges()) sets.unite(m.source(m.halfedge(e)).idx(), m.target(m.halfedge(e)).idx());
  std::size_t n = 0;
  for (auto v : m.vertices())
    if (!m.is_isolated(v) && sets.find(v.idx()) == v.idx()) ++n;
  return n;
}

}  // namespace graft::internal
