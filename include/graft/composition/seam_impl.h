// SPDX-License-Identifier: GPL-3.0-or-later
// Definitions for seam.h (compiled into graft::instances).
#pragma once

#include <graft/composition/internal/corefine_visitor.h>
#include <graft/composition/min_cut.h>
#include <graft/composition/seam.h>
#include <graft/core/internal/soup_mesh.h>

#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <type_traits>
#include <memory>
#include <unordered_map>

namespace graft {
namespace internal {

// Freudenthal's six tetrahedra of a cube, as paths from corner 0 to corner 7 (corner c is
// (c & 1, c >> 1 & 1, c >> 2 & 1)); the same split in every cube, so the level set is watertight.
inline constexpr int kTets[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7}, {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};

struct DualGrid {
  const VoxelGrid& g;
  std::array<long, 3> cubes;  // cubes of voxel centres along each axis (dims - 1)
  explicit DualGrid(const VoxelGrid& grid) : g(grid) {
    for (int k = 0; k < 3; ++k) cubes[k] = std::max<long>(0, static_cast<long>(g.dims[k]) - 1);
  }
  std::size_t size() const { return std::size_t(cubes[0]) * cubes[1] * cubes[2]; }
  std::size_t index(long x, long y, long z) const { return x + std::size_t(cubes[0]) * (y + std::size_t(cubes[1]) * z); }
  std::size_t corner_voxel(long x, long y, long z, int c) const {
    return g.index(static_cast<std::uint32_t>(x + (c & 1)), static_cast<std::uint32_t>(y + (c >> 1 & 1)),
                   static_cast<std::uint32_t>(z + (c >> 2 & 1)));
  }
  std::array<double, 3> centre(std::size_t voxel) const {
    const auto c = g.coords(voxel);
    const auto lo = g.low_corner(c[0], c[1], c[2]);
    return {lo[0] + 0.5 * g.h, lo[1] + 0.5 * g.h, lo[2] + 0.5 * g.h};
  }
  // The cube holding coordinate v along `axis` and the local coordinate in it, clamped.
  long cube_of(int axis, double v, double& local) const {
    const double u = (v - g.origin[axis]) / g.h - 0.5;
    long c = static_cast<long>(std::floor(u));
    c = std::clamp(c, 0L, std::max(0L, cubes[axis] - 1));
    local = std::clamp(u - static_cast<double>(c), 0.0, 1.0);
    return c;
  }
};

template <class M>
struct MeshTag {
  using type = M;
};
using ExactSurfaceMesh = CGAL::Surface_mesh<CGAL::Exact_predicates_exact_constructions_kernel::Point_3>;

template <class P>
std::array<double, 3> as_array(const P& p) {
  return {CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())};
}

// Grows a set of faces of a manifold mesh until none of its vertices is a pinch (its faces in
// the set forming two or more fans around it): a pinch takes every face around it. A sub-mesh
// with a pinch has to duplicate the vertex, and CGAL's corefinement takes the faces that then
// touch for a surface crossing itself.
inline void close_pinches(const SurfaceMesh& m, std::vector<char>& in) {
  std::vector<SurfaceMesh::Vertex_index> todo;
  for (auto v : m.vertices()) todo.push_back(v);
  while (!todo.empty()) {
    std::vector<SurfaceMesh::Vertex_index> next;
    for (auto v : todo) {
      if (m.is_isolated(v)) continue;
      int runs = 0, in_count = 0, total = 0;
      bool previous = false, first = false;
      for (auto h : CGAL::halfedges_around_target(m.halfedge(v), m)) {
        const auto f = m.face(h);
        const bool x = f != SurfaceMesh::null_face() && in[f.idx()];
        if (total == 0) first = x;
        else if (x && !previous) ++runs;
        previous = x;
        in_count += x;
        ++total;
      }
      if (first && !previous) ++runs;  // the run that starts the walk
      if (first && previous && runs == 0) runs = 1;
      if (runs < 2 || in_count == total) continue;
      for (auto h : CGAL::halfedges_around_target(m.halfedge(v), m)) {
        const auto f = m.face(h);
        if (f == SurfaceMesh::null_face() || in[f.idx()]) continue;
        in[f.idx()] = 1;
        for (auto u : CGAL::vertices_around_face(m.halfedge(f), m)) next.push_back(u);
      }
    }
    std::sort(next.begin(), next.end());
    next.erase(std::unique(next.begin(), next.end()), next.end());
    todo.swap(next);
  }
}

// Border vertices lying on a border edge (within eps of it, strictly between its ends) split
// the edge's triangle into a fan over them. `cell` sizes the hash of the border vertices.
inline void close_t_junctions(StitchedMesh& m, std::vector<std::uint8_t>& fixed, double eps, double cell) {
  using P3 = std::array<double, 3>;
  std::vector<std::uint64_t> directed;
  directed.reserve(3 * m.triangles.size());
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) directed.push_back((std::uint64_t(t[k]) << 32) | t[(k + 1) % 3]);
  std::sort(directed.begin(), directed.end());
  auto has = [&](std::uint32_t u, std::uint32_t v) {
    return std::binary_search(directed.begin(), directed.end(), (std::uint64_t(u) << 32) | v);
  };
  struct Border {
    std::uint32_t tri;
    int k;
  };
  std::vector<Border> border;
  std::vector<char> on_border(m.points.size(), 0);
  for (std::uint32_t t = 0; t < m.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const auto u = m.triangles[t][k], v = m.triangles[t][(k + 1) % 3];
      if (!has(v, u)) border.push_back({t, k}), on_border[u] = on_border[v] = 1;
    }
  if (border.empty()) return;
  auto key = [&](long x, long y, long z) {
    return (std::uint64_t(x & 0x1fffff) << 42) | (std::uint64_t(y & 0x1fffff) << 21) | std::uint64_t(z & 0x1fffff);
  };
  auto cell_of = [&](double v) { return static_cast<long>(std::floor(v / cell)); };
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid;
  for (std::uint32_t v = 0; v < m.points.size(); ++v)
    if (on_border[v]) grid[key(cell_of(m.points[v][0]), cell_of(m.points[v][1]), cell_of(m.points[v][2]))].push_back(v);
  std::map<std::uint32_t, std::array<std::vector<std::uint32_t>, 3>> runs;  // triangle -> points per edge
  for (const auto& [t, k] : border) {
    const auto u = m.triangles[t][k], w = m.triangles[t][(k + 1) % 3];
    const P3 &p = m.points[u], &q = m.points[w];
    const P3 d{q[0] - p[0], q[1] - p[1], q[2] - p[2]};
    const double len2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    if (!(len2 > 0)) continue;
    std::vector<std::pair<double, std::uint32_t>> found;
    long lo[3], hi[3];
    for (int i = 0; i < 3; ++i) lo[i] = cell_of(std::min(p[i], q[i]) - eps), hi[i] = cell_of(std::max(p[i], q[i]) + eps);
    if ((hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1) * (hi[2] - lo[2] + 1) > 4096) continue;  // a huge face: skip
    for (long x = lo[0]; x <= hi[0]; ++x)
      for (long y = lo[1]; y <= hi[1]; ++y)
        for (long z = lo[2]; z <= hi[2]; ++z) {
          const auto it = grid.find(key(x, y, z));
          if (it == grid.end()) continue;
          for (auto v : it->second) {
            if (v == u || v == w) continue;
            const P3& r = m.points[v];
            const double s = ((r[0] - p[0]) * d[0] + (r[1] - p[1]) * d[1] + (r[2] - p[2]) * d[2]) / len2;
            if (!(s > 0 && s < 1)) continue;
            double e2 = 0;
            for (int i = 0; i < 3; ++i) e2 += (p[i] + s * d[i] - r[i]) * (p[i] + s * d[i] - r[i]);
            if (e2 <= eps * eps) found.push_back({s, v});
          }
        }
    if (found.empty()) continue;
    std::sort(found.begin(), found.end());
    auto& run = runs[t][k];
    for (const auto& f : found) run.push_back(f.second);
  }
  if (runs.empty()) return;
  std::vector<std::array<std::uint32_t, 3>> tris;
  std::vector<FaceOrigin> origin;
  std::vector<std::uint8_t> fx;
  for (std::uint32_t t = 0; t < m.triangles.size(); ++t) {
    const auto it = runs.find(t);
    if (it == runs.end()) {
      tris.push_back(m.triangles[t]), origin.push_back(m.origin[t]), fx.push_back(t < fixed.size() ? fixed[t] : 0);
      continue;
    }
    // The triangle's corners with the points on its edges, in order around it; a fan from a
    // corner that has no split edge at its far side, else from the centroid.
    const auto& tri = m.triangles[t];
    std::vector<std::uint32_t> ring;
    for (int k = 0; k < 3; ++k) {
      ring.push_back(tri[k]);
      for (auto v : it->second[k]) ring.push_back(v);
    }
    int apex = -1;
    for (int k = 0; k < 3 && apex < 0; ++k)  // corner k, when neither of its edges was split
      if (it->second[k].empty() && it->second[(k + 2) % 3].empty()) apex = k;
    auto emit = [&](std::array<std::uint32_t, 3> x) {
      tris.push_back(x), origin.push_back(m.origin[t]), fx.push_back(0);
    };
    if (apex >= 0) {
      // Rotate the ring to start at the apex; fan over the rest.
      std::size_t start = 0;
      while (ring[start] != tri[apex]) ++start;
      std::rotate(ring.begin(), ring.begin() + static_cast<long>(start), ring.end());
      for (std::size_t i = 1; i + 1 < ring.size(); ++i) emit({ring[0], ring[i], ring[i + 1]});
    } else {
      const std::uint32_t c = static_cast<std::uint32_t>(m.points.size());
      P3 g{0, 0, 0};
      for (auto v : tri)
        for (int i = 0; i < 3; ++i) g[i] += m.points[v][i] / 3;
      m.points.push_back(g);
      for (std::size_t i = 0; i < ring.size(); ++i) emit({ring[i], ring[(i + 1) % ring.size()], c});
    }
  }
  m.triangles.swap(tris), m.origin.swap(origin), fixed.swap(fx);
}

}  // namespace internal

double transition_value(const VoxelGrid& g, const std::vector<std::uint8_t>& labels, const std::array<double, 3>& p) {
  const internal::DualGrid d(g);
  if (d.size() == 0) return labels.empty() ? 0.0 : labels[0];
  std::array<double, 3> f;
  std::array<long, 3> c;
  for (int k = 0; k < 3; ++k) c[k] = d.cube_of(k, p[k], f[k]);
  // The tetrahedron holding p: the path from corner 0 along the axes in decreasing local coordinate.
  std::array<int, 3> order{0, 1, 2};
  std::sort(order.begin(), order.end(), [&](int i, int j) { return f[i] > f[j] || (f[i] == f[j] && i < j); });
  int corner = 0;
  double value = 0, previous = 1;
  for (int s = 0; s < 3; ++s) {
    const double fs = f[order[s]];
    value += (previous - fs) * labels[d.corner_voxel(c[0], c[1], c[2], corner)];
    corner |= 1 << order[s];
    previous = fs;
  }
  value += previous * labels[d.corner_voxel(c[0], c[1], c[2], corner)];
  return value;
}

JoinedModels join_on_transition_surface(const SurfaceMesh& a, const SurfaceMesh& b, const VoxelRaster& raster,
                                        const std::vector<std::uint8_t>& labels, const std::vector<char>& fixed_a,
                                        const std::vector<char>& fixed_b,
                                        const std::vector<std::uint8_t>* outside_given) {
  namespace PMP = CGAL::Polygon_mesh_processing;
  using internal::as_array;
  using P3 = std::array<double, 3>;
  JoinedModels J;
  const VoxelGrid& g = raster.grid;
  const internal::DualGrid d(g);
  const double t = transition_level;
  constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();

  // 1. The cubes the surface passes through; "near" ones also hold a model's surface.
  std::vector<std::uint8_t> cube_kind(d.size(), 0);  // 0 none, 1 far, 2 near
  for (long z = 0; z < d.cubes[2]; ++z)
    for (long y = 0; y < d.cubes[1]; ++y)
      for (long x = 0; x < d.cubes[0]; ++x) {
        int ones = 0;
        bool surface = false;
        for (int c = 0; c < 8; ++c) {
          const std::size_t v = d.corner_voxel(x, y, z, c);
          ones += labels[v];
          surface = surface || (raster.bits[v] & (voxel_a | voxel_b));
        }
        if (ones != 0 && ones != 8) cube_kind[d.index(x, y, z)] = surface ? 2 : 1;
      }
  std::vector<std::uint8_t> own_outside;  // bit 0: outside A, bit 1: outside B
  if (!outside_given || outside_given->size() != g.size()) own_outside = outside_flags(raster), outside_given = &own_outside;
  const std::vector<std::uint8_t>& outside = *outside_given;

  // 2. The transition surface by marching tetrahedra: vertices on the centre-to-centre edges
  // whose labels differ (at level t from the A end), triangles facing from A's side to B's.
  std::unordered_map<std::uint64_t, std::uint32_t> vertex_of_edge;
  std::vector<P3> s_points;
  // The whole surface, each triangle facing from A's side to B's, with its role: 0 in a near
  // cube, 1 far and inside both solids or neither, 2 far inside A only, 3 far inside B only.
  std::vector<std::array<std::uint32_t, 3>> s_tris;
  std::vector<std::uint8_t> s_role;
  auto edge_vertex = [&](std::size_t v0, std::size_t v1) {  // v0 labelled 0, v1 labelled 1
    const std::uint64_t key = (std::uint64_t(v0) << 32) | v1;
    auto [it, fresh] = vertex_of_edge.try_emplace(key, static_cast<std::uint32_t>(s_points.size()));
    if (fresh) {
      const P3 p = d.centre(v0), q = d.centre(v1);
      s_points.push_back({p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1]), p[2] + t * (q[2] - p[2])});
    }
    return it->second;
  };
  for (long z = 0; z < d.cubes[2]; ++z)
    for (long y = 0; y < d.cubes[1]; ++y)
      for (long x = 0; x < d.cubes[0]; ++x) {
        const std::uint8_t kind = cube_kind[d.index(x, y, z)];
        if (!kind) continue;
        bool in_a = false, in_b = false, flip = false;
        if (kind == 1) {  // no surface here: every corner is inside or outside both solids alike
          const std::size_t v = d.corner_voxel(x, y, z, 0);
          in_a = !(outside[v] & 1), in_b = !(outside[v] & 2);
          flip = in_b && !in_a;  // a cap of B: faces from B's side to A's when it is emitted
        }
        std::size_t vox[8];
        for (int c = 0; c < 8; ++c) vox[c] = d.corner_voxel(x, y, z, c);
        for (const auto& tet : internal::kTets) {
          std::size_t zero[4], one[4];
          int n0 = 0, n1 = 0;
          for (int c : tet) (labels[vox[c]] ? one[n1++] : zero[n0++]) = vox[c];
          if (n0 == 0 || n1 == 0) continue;
          std::uint32_t poly[4];
          int n = 0;
          if (n1 == 1) {
            for (int i = 0; i < 3; ++i) poly[n++] = edge_vertex(zero[i], one[0]);
          } else if (n0 == 1) {
            for (int i = 0; i < 3; ++i) poly[n++] = edge_vertex(zero[0], one[i]);
          } else {  // a quad around the tetrahedron: (z0,o0), (z0,o1), (z1,o1), (z1,o0)
            poly[0] = edge_vertex(zero[0], one[0]), poly[1] = edge_vertex(zero[0], one[1]);
            poly[2] = edge_vertex(zero[1], one[1]), poly[3] = edge_vertex(zero[1], one[0]);
            n = 4;
          }
          // Orientation: the normal points from the label-0 corners to the label-1 corners.
          P3 c0{0, 0, 0}, c1{0, 0, 0};
          for (int i = 0; i < n0; ++i)
            for (int k = 0; k < 3; ++k) c0[k] += d.centre(zero[i])[k] / n0;
          for (int i = 0; i < n1; ++i)
            for (int k = 0; k < 3; ++k) c1[k] += d.centre(one[i])[k] / n1;
          const P3 &p0 = s_points[poly[0]], &p1 = s_points[poly[1]], &p2 = s_points[poly[2]];
          const P3 u{p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]}, w{p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
          const P3 nrm{u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
          const double dir = nrm[0] * (c1[0] - c0[0]) + nrm[1] * (c1[1] - c0[1]) + nrm[2] * (c1[2] - c0[2]);
          if (dir < 0) std::reverse(poly, poly + n);
          const std::uint8_t role = kind == 2 ? 0 : (in_a == in_b ? 1 : (flip ? 3 : 2));
          s_tris.push_back({poly[0], poly[1], poly[2]}), s_role.push_back(role);
          if (n == 4) s_tris.push_back({poly[0], poly[2], poly[3]}), s_role.push_back(role);
        }
      }

  // The part of the surface to corefine: the near cubes' triangles, grown so that it has no
  // pinch (close_pinches); the far triangles left out are caps (roles 2, 3) or unused.
  std::vector<std::array<std::uint32_t, 3>> near_tris, cap_tris;
  {
    std::vector<char> in(s_tris.size(), 0);
    for (std::size_t i = 0; i < s_tris.size(); ++i) in[i] = s_role[i] == 0;
    std::vector<Point_3> pts;
    pts.reserve(s_points.size());
    for (const auto& p : s_points) pts.emplace_back(p[0], p[1], p[2]);
    SurfaceMesh whole;
    if (internal::build_oriented_manifold(pts, s_tris, whole)) internal::close_pinches(whole, in);
    for (std::size_t i = 0; i < s_tris.size(); ++i) {
      if (in[i])
        near_tris.push_back(s_tris[i]);
      else if (s_role[i] == 2)
        cap_tris.push_back(s_tris[i]);
      else if (s_role[i] == 3)
        cap_tris.push_back({s_tris[i][0], s_tris[i][2], s_tris[i][1]});
    }
  }
  // Steps 3 to 7 on a mesh type: Epick first; when its rounded points make the refined surface
  // cross itself (the second corefinement then refuses it), again with exact constructions.
  auto refine_and_join = [&](auto mesh_tag) -> bool {
    using Mesh = typename decltype(mesh_tag)::type;
    auto to_mesh_point = [](const Point_3& q) { return typename Mesh::Point(q.x(), q.y(), q.z()); };
    // A soup into a mesh: directly when it is an oriented manifold (Epick meshes), else through
    // CGAL's soup functions (`orient`: splitting pinches first; without, faces keep their order).
    auto mesh_of_soup = [](std::vector<typename Mesh::Point>& pts, const std::vector<std::array<std::uint32_t, 3>>& tris,
                           Mesh& m, bool orient) {
      if constexpr (std::is_same_v<Mesh, SurfaceMesh>)
        if (internal::build_oriented_manifold(pts, tris, m)) return;
      m.clear();
      std::vector<std::array<std::size_t, 3>> polys;
      for (const auto& tr : tris) polys.push_back({tr[0], tr[1], tr[2]});
      if (orient) CGAL::Polygon_mesh_processing::orient_polygon_soup(pts, polys);
      CGAL::Polygon_mesh_processing::polygon_soup_to_polygon_mesh(pts, polys, m);
    };
  // 3. The near part of the surface as a mesh of its own.
  Mesh sn;
  {
    std::vector<std::uint32_t> local(s_points.size(), none);
    std::vector<typename Mesh::Point> pts;
    std::vector<std::array<std::uint32_t, 3>> tris = near_tris;
    for (auto& tr : tris)
      for (auto& v : tr) {
        if (local[v] == none) local[v] = static_cast<std::uint32_t>(pts.size()), pts.emplace_back(s_points[v][0], s_points[v][1], s_points[v][2]);
        v = local[v];
      }
    mesh_of_soup(pts, tris, sn, true);
  }

  // 4. The faces of each model that reach a near cube, as meshes of their own (faces carry
  // their source face); the others stay as they are, each wholly on one side.
  struct Part {
    Mesh near;
    std::vector<std::uint32_t> far;  // faces not in `near`
    bool complete = true;            // every near face made it into the mesh
  };
  auto split_part = [&](const SurfaceMesh& m) {
    Part p;
    std::vector<std::uint32_t> to_near(m.number_of_vertices() + m.number_of_removed_vertices(), none);
    std::vector<typename Mesh::Point> pts;
    std::vector<std::array<std::uint32_t, 3>> tris;
    std::vector<std::uint32_t> source;
    std::vector<char> near(m.number_of_faces() + m.number_of_removed_faces(), 0);
    for (auto f : m.faces()) {
      double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
      for (auto x : CGAL::vertices_around_face(m.halfedge(f), m)) {
        const auto& q = m.point(x);
        for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], q[k]), hi[k] = std::max(hi[k], q[k]);
      }
      long c0[3], c1[3];
      double dummy;
      for (int k = 0; k < 3; ++k) c0[k] = d.cube_of(k, lo[k], dummy), c1[k] = d.cube_of(k, hi[k], dummy);
      bool n = false;
      for (long z = c0[2]; z <= c1[2] && !n; ++z)
        for (long y = c0[1]; y <= c1[1] && !n; ++y)
          for (long x = c0[0]; x <= c1[0] && !n; ++x) n = cube_kind[d.index(x, y, z)] == 2;
      near[f.idx()] = n;
    }
    internal::close_pinches(m, near);
    for (auto f : m.faces()) {
      if (!near[f.idx()]) {
        p.far.push_back(static_cast<std::uint32_t>(f.idx()));
        continue;
      }
      std::array<std::uint32_t, 3> v;
      int i = 0;
      for (auto x : CGAL::vertices_around_face(m.halfedge(f), m)) v[i++] = static_cast<std::uint32_t>(x.idx());
      for (auto& x : v) {
        if (to_near[x] == none)
          to_near[x] = static_cast<std::uint32_t>(pts.size()), pts.push_back(to_mesh_point(m.point(SurfaceMesh::Vertex_index(x))));
        x = to_near[x];
      }
      tris.push_back(v);
      source.push_back(static_cast<std::uint32_t>(f.idx()));
    }
    mesh_of_soup(pts, tris, p.near, false);  // faces in order
    auto src = p.near.template add_property_map<typename Mesh::Face_index, std::uint32_t>("f:graft_src", none).first;
    std::size_t i = 0;
    for (auto f : p.near.faces()) src[f] = i < source.size() ? source[i++] : none;
    p.complete = p.near.number_of_faces() == tris.size();
    return p;
  };
  Part pa = split_part(a), pb = split_part(b);
  if (!pa.complete || !pb.complete) {
    J.failure = "a model is not manifold where the transition surface cuts it";
    return false;
  }

  // 5. Corefinement: A's near faces with the surface, then B's with the refined surface.
  typename internal::SeamVisitor<Mesh>::State state;
  auto ecm_a = pa.near.template add_property_map<typename Mesh::Edge_index, bool>("e:graft_cut", false).first;
  auto ecm_b = pb.near.template add_property_map<typename Mesh::Edge_index, bool>("e:graft_cut", false).first;
  auto ecm_sa = sn.template add_property_map<typename Mesh::Edge_index, bool>("e:graft_cut_a", false).first;
  auto ecm_sb = sn.template add_property_map<typename Mesh::Edge_index, bool>("e:graft_cut_b", false).first;
  try {
    state.model = &pa.near;
    state.src = pa.near.template property_map<typename Mesh::Face_index, std::uint32_t>("f:graft_src").first;
    state.surface = &sn;
    PMP::corefine(pa.near, sn,
                  CGAL::parameters::throw_on_self_intersection(true).edge_is_constrained_map(ecm_a).visitor(
                      internal::SeamVisitor<Mesh>(&state)),
                  CGAL::parameters::edge_is_constrained_map(ecm_sa));
    state.model = &pb.near;
    state.src = pb.near.template property_map<typename Mesh::Face_index, std::uint32_t>("f:graft_src").first;
    state.first_curve = ecm_sa;
    state.track_first = true;
    PMP::corefine(pb.near, sn,
                  CGAL::parameters::throw_on_self_intersection(true).edge_is_constrained_map(ecm_b).visitor(
                      internal::SeamVisitor<Mesh>(&state)),
                  CGAL::parameters::edge_is_constrained_map(ecm_sb));
  } catch (const std::exception& e) {
    J.failure = std::string("a model crosses itself where the transition surface cuts it (") + e.what() + ")";
    J.input_crosses = true;
    return false;
  }

  // 6. Which side each piece of a model is on: pieces of its near mesh are bounded by its cut
  // edges; a piece's side is that of its point farthest from the surface's level.
  auto side_of = [&](const P3& p) { return transition_value(g, labels, p) - t; };
  auto classify_near = [&](const Mesh& m, const typename Mesh::template Property_map<typename Mesh::Edge_index, bool>& cut,
                           std::size_t& curves) {
    std::vector<int> piece(m.number_of_faces() + m.number_of_removed_faces(), -1);
    std::vector<double> best;  // per piece: the signed value of largest magnitude
    std::vector<double> own(piece.size(), 0);  // per face: the value at its centroid
    for (auto f0 : m.faces()) {
      if (piece[f0.idx()] >= 0) continue;
      const int id = static_cast<int>(best.size());
      best.push_back(0);
      std::vector<typename Mesh::Face_index> stack{f0};
      piece[f0.idx()] = id;
      while (!stack.empty()) {
        const auto f = stack.back();
        stack.pop_back();
        P3 centroid{0, 0, 0};
        for (auto h : CGAL::halfedges_around_face(m.halfedge(f), m)) {
          const P3 q = as_array(m.point(m.target(h)));
          for (int k = 0; k < 3; ++k) centroid[k] += q[k] / 3;
          const double sv = side_of(q);
          if (std::abs(sv) > std::abs(best[id])) best[id] = sv;
          if (cut[m.edge(h)]) continue;
          const auto g2 = m.face(m.opposite(h));
          if (g2 != Mesh::null_face() && piece[g2.idx()] < 0) piece[g2.idx()] = id, stack.push_back(g2);
        }
        const double sc = side_of(centroid);
        own[f.idx()] = sc;
        if (std::abs(sc) > std::abs(best[id])) best[id] = sc;
      }
    }
    // Loops of cut edges (components of the cut edges' graph).
    std::vector<std::uint32_t> parent(m.number_of_vertices() + m.number_of_removed_vertices());
    for (std::uint32_t i = 0; i < parent.size(); ++i) parent[i] = i;
    auto find = [&](std::uint32_t x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    std::vector<char> on(parent.size(), 0);
    for (auto e : m.edges())
      if (cut[e]) {
        const auto u = m.vertex(e, 0).idx(), v = m.vertex(e, 1).idx();
        on[u] = on[v] = 1;
        parent[find(u)] = find(v);
      }
    curves = 0;
    for (std::uint32_t i = 0; i < parent.size(); ++i) curves += on[i] && find(i) == i;
    std::vector<std::uint8_t> side(piece.size(), 0);
    // Each face lies on one side (the corefinement cut them all at the surface): its centroid
    // says which, unless it is too close to tell; then its piece does (a model with holes or
    // crossing itself is not split into pieces by the surface, its faces are).
    for (auto f : m.faces())
      side[f.idx()] = std::abs(own[f.idx()]) > 1e-6 ? own[f.idx()] > 0 : best[piece[f.idx()]] > 0;
    return side;
  };
  const std::vector<std::uint8_t> side_a = classify_near(pa.near, ecm_a, J.curves_a);
  const std::vector<std::uint8_t> side_b = classify_near(pb.near, ecm_b, J.curves_b);

  // 7. The result as a soup, points merged by their exact coordinates (but for two vertices of
  //    one model at one place, see internal::PointWelder).
  StitchedMesh& out = J.mesh;
  internal::PointWelder welder(out.points);
  auto point = [&](const P3& p, bool cut_point) {
    const std::uint32_t at = welder.place(p);
    J.on_cut.resize(out.points.size(), 0);
    if (cut_point) J.on_cut[at] = 1;
    return at;
  };
  // Per triangle: 1 when it comes out of a corefined mesh (a model's near part, the surface),
  // whose faces CGAL creates in an order that changes from run to run (see 8.).
  std::vector<std::uint8_t> corefined;
  std::uint8_t from_corefinement = 0;
  auto add = [&](std::array<std::uint32_t, 3> tri, FaceOrigin o, bool fixed) {
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) return;
    out.triangles.push_back(tri);
    out.origin.push_back(o);
    J.fixed.push_back(fixed);
    corefined.push_back(from_corefinement);
  };
  // A model's own vertices keep apart where the model has two at one place (two sheets of a
  // clean surface touching there); the corefined faces join the first (internal::PointWelder).
  for (const auto* side : {&a, &b}) {
    const bool is_a = side == &a;
    const SurfaceMesh& m = *side;
    const Part& p = is_a ? pa : pb;
    const auto& fixed = is_a ? fixed_a : fixed_b;
    const FaceOrigin o = is_a ? FaceOrigin::a : FaceOrigin::b;
    const std::uint8_t ours = is_a ? 0 : 1;
    auto model_point = [&](SurfaceMesh::Vertex_index v) {
      const std::uint32_t at = welder.vertex(ours, v.idx(), as_array(m.point(v)));
      J.on_cut.resize(out.points.size(), 0);
      return at;
    };
    for (auto fi : p.far) {
      const SurfaceMesh::Face_index f(static_cast<SurfaceMesh::size_type>(fi));
      const auto h = m.halfedge(f);
      if ((side_of(as_array(m.point(m.target(h)))) > 0) != (ours == 1)) continue;
      add({model_point(m.target(h)), model_point(m.target(m.next(h))), model_point(m.source(h))}, o,
          fi < fixed.size() && fixed[fi]);
    }
    from_corefinement = 1;
    const auto& sides = is_a ? side_a : side_b;
    const auto src = p.near.template property_map<typename Mesh::Face_index, std::uint32_t>("f:graft_src").first;
    const auto& cut = is_a ? ecm_a : ecm_b;
    for (auto f : p.near.faces()) {
      if (sides[f.idx()] != ours) continue;
      std::array<P3, 3> q;
      std::array<bool, 3> on_curve{};
      int i = 0;
      for (auto h : CGAL::halfedges_around_face(p.near.halfedge(f), p.near)) {
        q[i] = as_array(p.near.point(p.near.target(h)));
        bool c = false;
        for (auto h2 : CGAL::halfedges_around_target(h, p.near)) c = c || cut[p.near.edge(h2)];
        on_curve[i++] = c;
      }
      const std::uint32_t sf = src[f];
      const bool fixed_face = sf < fixed.size() && fixed[sf];
      add({point(q[0], on_curve[0]), point(q[1], on_curve[1]), point(q[2], on_curve[2])}, o, fixed_face);
    }
    from_corefinement = 0;
  }
  // The surface: near faces inside exactly one solid (found by walking the refined surface
  // from its far parts or by crossing the two curves), then the far caps.
  {
    const std::size_t nf = sn.number_of_faces() + sn.number_of_removed_faces();
    std::vector<int> in_a(nf, -1), in_b(nf, -1);
    // Seeds: a face next to a far cap or a far non-cap cube takes that cube's status; with
    // none, the status at its centroid from the voxels' floods where they are unambiguous.
    auto status_at = [&](const P3& p, int& ia, int& ib) {
      const std::size_t v = g.index(static_cast<std::uint32_t>(g.clamped_cell(0, p[0])),
                                    static_cast<std::uint32_t>(g.clamped_cell(1, p[1])),
                                    static_cast<std::uint32_t>(g.clamped_cell(2, p[2])));
      if (raster.bits[v] & (voxel_a | voxel_b)) return false;  // a surface may pass between
      ia = !(outside[v] & 1), ib = !(outside[v] & 2);
      return true;
    };
    // Per component of the refined surface: a seed face with a known status, then a walk that
    // flips the status on crossing a curve. A component wholly among surface voxels is seeded
    // by CGAL's ray-cast inside test at a face's centroid.
    std::unique_ptr<CGAL::Side_of_triangle_mesh<SurfaceMesh, Kernel>> inside_a, inside_b;
    std::vector<typename Mesh::Face_index> order;
    for (auto f : sn.faces()) order.push_back(f);
    for (auto f0 : order) {
      if (in_a[f0.idx()] >= 0) continue;
      // Find a seed in f0's component: breadth-first over the component, first face with a status.
      std::vector<typename Mesh::Face_index> comp{f0};
      in_a[f0.idx()] = -2;
      for (std::size_t i = 0; i < comp.size(); ++i)
        for (auto h : CGAL::halfedges_around_face(sn.halfedge(comp[i]), sn)) {
          const auto g2 = sn.face(sn.opposite(h));
          if (g2 != Mesh::null_face() && in_a[g2.idx()] == -1) in_a[g2.idx()] = -2, comp.push_back(g2);
        }
      typename Mesh::Face_index seed = Mesh::null_face();
      int sa = 0, sb = 0;
      for (auto f : comp) {
        P3 c{0, 0, 0};
        bool known = false;
        for (auto v : CGAL::vertices_around_face(sn.halfedge(f), sn)) {
          const P3 q = as_array(sn.point(v));
          for (int k = 0; k < 3; ++k) c[k] += q[k] / 3;
          known = known || status_at(q, sa, sb);
        }
        if (known || status_at(c, sa, sb)) {
          seed = f;
          break;
        }
      }
      if (seed == Mesh::null_face()) {
        seed = comp.front();
        if (!inside_a) {
          inside_a = std::make_unique<CGAL::Side_of_triangle_mesh<SurfaceMesh, Kernel>>(a);
          inside_b = std::make_unique<CGAL::Side_of_triangle_mesh<SurfaceMesh, Kernel>>(b);
        }
        P3 c{0, 0, 0};
        for (auto v : CGAL::vertices_around_face(sn.halfedge(seed), sn))
          for (int k = 0; k < 3; ++k) c[k] += as_array(sn.point(v))[k] / 3;
        const Point_3 q(c[0], c[1], c[2]);
        sa = CGAL::is_closed(a) && (*inside_a)(q) == CGAL::ON_BOUNDED_SIDE;
        sb = CGAL::is_closed(b) && (*inside_b)(q) == CGAL::ON_BOUNDED_SIDE;
      }
      for (auto f : comp) in_a[f.idx()] = -1;
      in_a[seed.idx()] = sa, in_b[seed.idx()] = sb;
      std::vector<typename Mesh::Face_index> stack{seed};
      while (!stack.empty()) {
        const auto f = stack.back();
        stack.pop_back();
        for (auto h : CGAL::halfedges_around_face(sn.halfedge(f), sn)) {
          const auto g2 = sn.face(sn.opposite(h));
          if (g2 == Mesh::null_face() || in_a[g2.idx()] >= 0) continue;
          const auto e = sn.edge(h);
          in_a[g2.idx()] = in_a[f.idx()] ^ (ecm_sa[e] ? 1 : 0);
          in_b[g2.idx()] = in_b[f.idx()] ^ (ecm_sb[e] ? 1 : 0);
          stack.push_back(g2);
        }
      }
    }
    from_corefinement = 1;
    for (auto f : sn.faces()) {
      if (in_a[f.idx()] == in_b[f.idx()]) continue;
      std::array<std::uint32_t, 3> idx;
      int i = 0;
      for (auto v : CGAL::vertices_around_face(sn.halfedge(f), sn)) idx[i++] = point(as_array(sn.point(v)), true);
      if (in_b[f.idx()]) std::swap(idx[1], idx[2]);  // a cap of B faces towards A's side
      add(idx, FaceOrigin::seam, false);
      ++J.seam_faces;
    }
    from_corefinement = 0;
    for (const auto& tr : cap_tris) {
      add({point(s_points[tr[0]], true), point(s_points[tr[1]], true), point(s_points[tr[2]], true)}, FaceOrigin::seam,
          false);
      ++J.seam_faces;
    }
  }
  // The corefinements round a curve's points once per mesh they are put in, and the two can
  // differ in the last bits: points on the surface closer than a billionth of a voxel are one.
  {
    const double eps = 1e-9 * g.h;
    std::vector<std::uint32_t> cut;
    for (std::uint32_t i = 0; i < out.points.size(); ++i)
      if (J.on_cut[i]) cut.push_back(i);
    std::sort(cut.begin(), cut.end(), [&](std::uint32_t x, std::uint32_t y) {
      return out.points[x][0] != out.points[y][0] ? out.points[x][0] < out.points[y][0] : x < y;
    });
    std::vector<std::uint32_t> rep(out.points.size());
    for (std::uint32_t i = 0; i < rep.size(); ++i) rep[i] = i;
    bool merged = false;
    for (std::size_t i = 0; i < cut.size(); ++i)
      for (std::size_t j = i + 1; j < cut.size() && out.points[cut[j]][0] - out.points[cut[i]][0] <= eps; ++j) {
        const P3 &p = out.points[cut[i]], &q = out.points[cut[j]];
        if (std::abs(p[1] - q[1]) <= eps && std::abs(p[2] - q[2]) <= eps && rep[cut[j]] == cut[j]) {
          rep[cut[j]] = rep[cut[i]];
          merged = true;
        }
      }
    if (merged) {
      const std::size_t k = internal::remap_triangles(out.triangles, rep, [&](std::size_t i, std::size_t into) {
        out.origin[into] = out.origin[i], J.fixed[into] = J.fixed[i], corefined[into] = corefined[i];
      });
      out.origin.resize(k), J.fixed.resize(k), corefined.resize(k);
      // (the points no triangle uses any more go with the renumbering of 8.)
    }
  }
  // 8. One order whatever the run. CGAL 5.5's corefinement ranks boxes by their addresses
  // (Box_intersection_d::ID_FROM_BOX_ADDRESS), so the order in which it creates faces and
  // points changes with the heap from one run to the next, though the faces do not. The
  // triangles that come out of it follow the others, sorted by their corners (each rotated to
  // start at its smallest), and the points in use are numbered in the order the triangles use
  // them.
  {
    const std::size_t nt = out.triangles.size();
    std::vector<std::array<double, 9>> key(nt);
    for (std::size_t t = 0; t < nt; ++t) {
      if (!corefined[t]) continue;
      auto& tri = out.triangles[t];
      int first = 0;
      for (int k = 1; k < 3; ++k)
        if (out.points[tri[k]] < out.points[tri[first]]) first = k;
      std::rotate(tri.begin(), tri.begin() + first, tri.end());
      for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 3; ++c) key[t][3 * k + c] = out.points[tri[k]][c];
    }
    std::vector<std::uint32_t> order(nt);
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) {
      if (corefined[x] != corefined[y]) return corefined[x] < corefined[y];
      if (!corefined[x]) return false;  // the others keep their order
      if (key[x] != key[y]) return key[x] < key[y];
      if (out.origin[x] != out.origin[y]) return out.origin[x] < out.origin[y];
      return J.fixed[x] < J.fixed[y];
    });
    std::vector<std::array<std::uint32_t, 3>> tris(nt);
    std::vector<FaceOrigin> origin(nt);
    std::vector<std::uint8_t> fixed(nt);
    for (std::size_t i = 0; i < nt; ++i)
      tris[i] = out.triangles[order[i]], origin[i] = out.origin[order[i]], fixed[i] = J.fixed[order[i]];
    std::vector<std::uint32_t> number(out.points.size(), none);
    std::vector<P3> pts;
    std::vector<std::uint8_t> on;
    pts.reserve(out.points.size()), on.reserve(out.points.size());
    for (auto& tri : tris)
      for (auto& v : tri) {
        if (number[v] == none) number[v] = static_cast<std::uint32_t>(pts.size()), pts.push_back(out.points[v]), on.push_back(J.on_cut[v]);
        v = number[v];
      }
    out.triangles.swap(tris), out.origin.swap(origin), J.fixed.swap(fixed);
    out.points.swap(pts), J.on_cut.swap(on);
  }
  // Where the second curve crosses the first, the surface has a point on the first model's cut
  // edge that the model does not: split the model's triangle there (a fan over the points).
  internal::close_t_junctions(out, J.fixed, 1e-7 * g.h, g.h);
  out.smoothable.assign(out.points.size(), 0);
  J.ok = true;
  return true;
  };
  if (!refine_and_join(internal::MeshTag<SurfaceMesh>{})) {
    const std::string first = J.failure;
    const bool crosses = J.input_crosses;
    J = JoinedModels();
    if (!refine_and_join(internal::MeshTag<internal::ExactSurfaceMesh>{}))
      J.failure = first + "; exactly: " + J.failure, J.input_crosses = J.input_crosses || crosses;
  }
  return J;
}

struct FarFromModels::Trees {
  using Primitive = CGAL::AABB_face_graph_triangle_primitive<SurfaceMesh>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
  Tree a, b;
  Trees(const SurfaceMesh& ma, const SurfaceMesh& mb) : a(faces(ma).first, faces(ma).second, ma), b(faces(mb).first, faces(mb).second, mb) {
    a.accelerate_distance_queries();
    b.accelerate_distance_queries();
  }
};

FarFromModels::FarFromModels(const VoxelRaster& raster, const SurfaceMesh& a, const SurfaceMesh& b)
    : raster_(raster), a_(a), b_(b) {}
FarFromModels::~FarFromModels() = default;

bool FarFromModels::may_be_far(const Point_3& p) const {
  const VoxelGrid& g = raster_.grid;
  const long c[3] = {g.clamped_cell(0, p.x()), g.clamped_cell(1, p.y()), g.clamped_cell(2, p.z())};
  for (long z = std::max(0L, c[2] - 1); z <= std::min<long>(g.dims[2] - 1, c[2] + 1); ++z)
    for (long y = std::max(0L, c[1] - 1); y <= std::min<long>(g.dims[1] - 1, c[1] + 1); ++y)
      for (long x = std::max(0L, c[0] - 1); x <= std::min<long>(g.dims[0] - 1, c[0] + 1); ++x)
        if (!(raster_.bits[g.index(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y), static_cast<std::uint32_t>(z))] &
              (voxel_a | voxel_b)))
          return true;
  return false;
}

bool FarFromModels::operator()(const Point_3& p) const {
  if (!may_be_far(p)) return false;
  if (!trees_) trees_ = std::make_unique<Trees>(a_, b_);
  const double h2 = raster_.grid.h * raster_.grid.h;
  return trees_->a.squared_distance(p) > h2 && trees_->b.squared_distance(p) > h2;
}

std::size_t far_seam_points(const SurfaceMesh& m, const std::vector<FaceOrigin>& origin, const VoxelRaster& raster,
                            const SurfaceMesh& a, const SurfaceMesh& b) {
  const FarFromModels far(raster, a, b);
  return far_seam_points(m, origin, far);
}

std::size_t far_seam_points(const SurfaceMesh& m, const std::vector<FaceOrigin>& origin, const FarFromModels& far) {
  std::vector<char> counted(m.number_of_vertices() + m.number_of_removed_vertices(), 0);
  std::size_t n = 0;
  for (auto f : m.faces()) {
    if (f.idx() < origin.size() && origin[f.idx()] != FaceOrigin::seam) continue;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) {
      if (counted[v.idx()]) continue;
      counted[v.idx()] = 1;
      n += far(m.point(v));
    }
  }
  return n;
}

}  // namespace graft
