// SPDX-License-Identifier: GPL-3.0-or-later
// Definitions for clip.h (compiled into graft::instances).
#pragma once

#include <graft/composition/clip.h>
#include <graft/core/error.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace graft {
namespace internal {

inline std::array<long, 3> voxel_of(const VoxelGrid& g, const std::array<double, 3>& p) {
  return {g.clamped_cell(0, p[0]), g.clamped_cell(1, p[1]), g.clamped_cell(2, p[2])};
}

// Where the segment p -> q first enters a voxel not labelled `ours` (3D DDA from p's voxel).
// If it leaves the grid first, where it leaves; if it never changes label, q.
inline std::array<double, 3> first_crossing(const VoxelGrid& g, const std::vector<std::uint8_t>& labels,
                                            std::uint8_t ours, const std::array<double, 3>& p,
                                            const std::array<double, 3>& q) {
  std::array<long, 3> c = voxel_of(g, p);
  const std::array<double, 3> d{q[0] - p[0], q[1] - p[1], q[2] - p[2]};
  std::array<long, 3> step{};
  std::array<double, 3> t_max{}, t_delta{};
  const double inf = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (d[k] > 0) {
      step[k] = 1;
      t_max[k] = (g.origin[k] + (c[k] + 1) * g.h - p[k]) / d[k];
      t_delta[k] = g.h / d[k];
    } else if (d[k] < 0) {
      step[k] = -1;
      t_max[k] = (g.origin[k] + c[k] * g.h - p[k]) / d[k];
      t_delta[k] = -g.h / d[k];
    } else {
      t_max[k] = inf, t_delta[k] = inf;
    }
    t_max[k] = std::max(t_max[k], 0.0);
  }
  auto at = [&](double t) {
    t = std::clamp(t, 0.0, 1.0);
    return std::array<double, 3>{p[0] + t * d[0], p[1] + t * d[1], p[2] + t * d[2]};
  };
  for (;;) {
    const int k = t_max[0] <= t_max[1] ? (t_max[0] <= t_max[2] ? 0 : 2) : (t_max[1] <= t_max[2] ? 1 : 2);
    const double t = t_max[k];
    if (!(t <= 1.0)) return q;  // reached q without a change (q's voxel is ours after all)
    c[k] += step[k];
    if (c[k] < 0 || c[k] >= static_cast<long>(g.dims[k])) return at(t);
    if (labels[g.index(c[0], c[1], c[2])] != ours) return at(t);
    t_max[k] += t_delta[k];
  }
}

inline double dist2(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  const double x = a[0] - b[0], y = a[1] - b[1], z = a[2] - b[2];
  return x * x + y * y + z * z;
}

}  // namespace internal

std::uint8_t label_at(const VoxelGrid& g, const std::vector<std::uint8_t>& labels, const std::array<double, 3>& p) {
  const auto c = internal::voxel_of(g, p);
  return labels[g.index(c[0], c[1], c[2])];
}

std::vector<std::uint8_t> intersection_voxels(const VoxelRaster& raster) {
  std::vector<std::uint8_t> zone(raster.bits.size(), 0);
  for (std::size_t v = 0; v < zone.size(); ++v) zone[v] = voxel_kind(raster.bits[v]) == VoxelKind::intersection;
  return zone;
}

ClippedPart clip_to_label(const SurfaceMesh& mesh, const VoxelGrid& g, const std::vector<std::uint8_t>& labels,
                          std::uint8_t ours, const std::vector<std::uint8_t>* zone) {
  if (labels.size() != g.size() || g.size() == 0)
    throw Error(ErrorCategory::invalid_argument, "clip_to_label: one label per voxel of a non-empty grid is needed");
  ClippedPart out;
  const std::size_t nv = mesh.number_of_vertices() + mesh.number_of_removed_vertices();
  std::vector<std::uint32_t> number(nv, std::numeric_limits<std::uint32_t>::max());
  std::vector<std::array<double, 3>> pos(nv);
  std::vector<char> inside(nv, 0);
  for (auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    pos[v.idx()] = {p.x(), p.y(), p.z()};
    inside[v.idx()] = label_at(g, labels, pos[v.idx()]) == ours;
  }
  // Vertices outside the grid (a user transition volume): each connected part of them takes,
  // by majority, the labels of the grid vertices it is joined to by an edge (the voxels where
  // that part of the mesh enters the volume); a part that never enters keeps its clamped label.
  {
    const auto top = g.high();
    std::vector<char> off_grid(nv, 0), seen(nv, 0);
    for (auto v : mesh.vertices()) {
      const auto& p = pos[v.idx()];
      for (int k = 0; k < 3; ++k) off_grid[v.idx()] |= p[k] < g.origin[k] || p[k] > top[k];
    }
    std::vector<SurfaceMesh::Vertex_index> part, stack;
    for (auto s : mesh.vertices()) {
      if (!off_grid[s.idx()] || seen[s.idx()]) continue;
      part.clear();
      stack.assign(1, s);
      seen[s.idx()] = 1;
      long votes = 0;  // + ours, - other
      while (!stack.empty()) {
        const auto v = stack.back();
        stack.pop_back();
        part.push_back(v);
        for (auto u : CGAL::vertices_around_target(mesh.halfedge(v), mesh)) {
          if (!off_grid[u.idx()]) {
            votes += inside[u.idx()] ? 1 : -1;
          } else if (!seen[u.idx()]) {
            seen[u.idx()] = 1;
            stack.push_back(u);
          }
        }
      }
      if (votes != 0)
        for (auto v : part) inside[v.idx()] = votes > 0;
    }
  }
  if (zone) {
    if (zone->size() != g.size())
      throw Error(ErrorCategory::invalid_argument, "clip_to_label: seam zone of the wrong size");
    // Patches of outside vertices (connected by edges) wholly in the seam zone stay.
    std::vector<char> seen(nv, 0);
    std::vector<SurfaceMesh::Vertex_index> patch, stack;
    for (auto s : mesh.vertices()) {
      if (inside[s.idx()] || seen[s.idx()]) continue;
      patch.clear();
      stack.assign(1, s);
      seen[s.idx()] = 1;
      bool in_zone = true;
      while (!stack.empty()) {
        const auto v = stack.back();
        stack.pop_back();
        patch.push_back(v);
        const auto c = internal::voxel_of(g, pos[v.idx()]);
        in_zone = in_zone && (*zone)[g.index(c[0], c[1], c[2])];
        for (auto u : CGAL::vertices_around_target(mesh.halfedge(v), mesh))
          if (!inside[u.idx()] && !seen[u.idx()]) seen[u.idx()] = 1, stack.push_back(u);
      }
      if (in_zone)
        for (auto v : patch) inside[v.idx()] = 1;
    }
  }
  for (auto v : mesh.vertices())
    if (inside[v.idx()]) {
      number[v.idx()] = static_cast<std::uint32_t>(out.points.size());
      out.points.push_back(pos[v.idx()]);
      out.on_cut.push_back(0);
    }
  std::unordered_map<std::uint64_t, std::uint32_t> cut_vertex;  // edge (inside, outside) -> new vertex
  auto crossing = [&](SurfaceMesh::Vertex_index in, SurfaceMesh::Vertex_index outv) {
    const std::uint64_t key = (std::uint64_t(in.idx()) << 32) | outv.idx();
    auto [it, fresh] = cut_vertex.try_emplace(key, static_cast<std::uint32_t>(out.points.size()));
    if (fresh) {
      out.points.push_back(internal::first_crossing(g, labels, ours, pos[in.idx()], pos[outv.idx()]));
      out.on_cut.push_back(1);
    }
    return it->second;
  };
  for (auto f : mesh.faces()) {
    std::array<SurfaceMesh::Vertex_index, 3> v;
    int i = 0;
    for (auto x : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
      if (i == 3) throw Error(ErrorCategory::invalid_mesh, "clip_to_label: the mesh must be made of triangles");
      v[i++] = x;
    }
    const int n_in = inside[v[0].idx()] + inside[v[1].idx()] + inside[v[2].idx()];
    if (n_in == 0) continue;
    if (n_in == 3) {
      out.triangles.push_back({number[v[0].idx()], number[v[1].idx()], number[v[2].idx()]});
      out.face_origin.push_back(f.idx());
      continue;
    }
    // Rotate so that the lone vertex (the inside one of 1, the outside one of 2) comes first.
    int r = 0;
    for (int k = 0; k < 3; ++k)
      if ((n_in == 1) == static_cast<bool>(inside[v[k].idx()])) r = k;
    const auto a = v[r], b = v[(r + 1) % 3], c = v[(r + 2) % 3];
    if (n_in == 1) {
      out.triangles.push_back({number[a.idx()], crossing(a, b), crossing(a, c)});
      out.face_origin.push_back(f.idx());
    } else {  // a outside; b, c inside: the quad b, c, x_ca, x_ba
      const std::uint32_t xb = crossing(b, a), xc = crossing(c, a), nb = number[b.idx()], nc = number[c.idx()];
      if (internal::dist2(out.points[nb], out.points[xc]) <= internal::dist2(out.points[nc], out.points[xb])) {
        out.triangles.push_back({nb, nc, xc});
        out.triangles.push_back({nb, xc, xb});
      } else {
        out.triangles.push_back({nb, nc, xb});
        out.triangles.push_back({nc, xc, xb});
      }
      out.face_origin.push_back(f.idx());
      out.face_origin.push_back(f.idx());
    }
  }
  return out;
}

}  // namespace graft
