// SPDX-License-Identifier: GPL-3.0-or-later
// Definitions for mesh_graph.h. Compiled once into graft::instances (src/instances/geodesics.cpp).
#pragma once

#include <graft/core/error.h>
#include <graft/geodesics/mesh_graph.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <tuple>

namespace graft {

namespace internal {

// The graph of points and faces (a range of polygons: vectors or arrays of vertex ids).
template <class Faces>
MeshGraph mesh_graph_of(std::vector<std::array<double, 3>> points, const Faces& faces) {
  const std::size_t n = points.size();
  if (n == 0) throw Error(ErrorCategory::invalid_mesh, "mesh graph: the mesh has no vertices", "give a non-empty mesh");
  if (n >= std::numeric_limits<std::uint32_t>::max())
    throw Error(ErrorCategory::resource_limit, "mesh graph: more than 2^32 - 1 vertices");
  for (const auto& p : points)
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      throw Error(ErrorCategory::invalid_mesh, "mesh graph: a vertex has a NaN or infinite coordinate",
                  "repair the mesh (graft info reports such vertices)");
  MeshGraph g;
  g.points = std::move(points);
  g.normals.assign(n, {0.0, 0.0, 0.0});
  g.areas.assign(n, 0.0);
  auto sub = [](const std::array<double, 3>& a, const std::array<double, 3>& b) {
    return std::array<double, 3>{a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  };
  auto dot = [](const std::array<double, 3>& a, const std::array<double, 3>& b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  };
  std::vector<std::tuple<std::uint32_t, std::uint32_t, double>> arcs;  // (from, to, length)
  {
    std::size_t corners = 0;
    for (const auto& f : faces) corners += f.size();
    arcs.reserve(2 * corners);
  }
  for (const auto& f : faces) {
    for (auto v : f)
      if (v >= n) throw Error(ErrorCategory::invalid_mesh, "mesh graph: a face refers to a vertex that does not exist");
    if (f.size() < 2) continue;
    // Newell's normal: twice the area times the unit normal, for any simple polygon.
    std::array<double, 3> nn{0.0, 0.0, 0.0};
    for (std::size_t i = 0; i < f.size(); ++i) {
      const auto& a = g.points[f[i]];
      const auto& b = g.points[f[(i + 1) % f.size()]];
      nn[0] += (a[1] - b[1]) * (a[2] + b[2]);
      nn[1] += (a[2] - b[2]) * (a[0] + b[0]);
      nn[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    const double area = 0.5 * std::sqrt(dot(nn, nn));
    for (auto v : f) {
      for (int k = 0; k < 3; ++k) g.normals[v][k] += nn[k];
      g.areas[v] += area / static_cast<double>(f.size());
    }
    for (std::size_t i = 0; i < f.size(); ++i) {
      const std::uint32_t a = f[i], b = f[(i + 1) % f.size()];
      if (a == b) continue;
      const auto d = sub(g.points[a], g.points[b]);
      const double len = std::sqrt(dot(d, d));
      arcs.emplace_back(a, b, len);
      arcs.emplace_back(b, a, len);
    }
  }
  for (const auto& f : faces)
    if (f.size() == 3 && f[0] != f[1] && f[1] != f[2] && f[0] != f[2]) g.triangles.push_back({f[0], f[1], f[2]});
  g.triangle_offsets.assign(n + 1, 0);
  for (const auto& t : g.triangles)
    for (auto v : t) ++g.triangle_offsets[v + 1];
  for (std::size_t i = 0; i < n; ++i) g.triangle_offsets[i + 1] += g.triangle_offsets[i];
  g.vertex_triangles.resize(g.triangle_offsets[n]);
  {
    std::vector<std::uint32_t> fill(g.triangle_offsets.begin(), g.triangle_offsets.end() - 1);
    for (std::uint32_t t = 0; t < g.triangles.size(); ++t)
      for (auto v : g.triangles[t]) g.vertex_triangles[fill[v]++] = t;
  }
  for (auto& nv : g.normals) {
    const double l = std::sqrt(dot(nv, nv));
    if (l > 0)
      for (auto& c : nv) c /= l;
  }
  // Arcs bucketed by their tail, each bucket sorted by (head, length): the shortest arc of a
  // pair first (a counting sort, then small sorts: no O(E log E) sort of all arcs).
  std::vector<std::uint32_t> start(n + 1, 0);
  for (const auto& arc : arcs) ++start[std::get<0>(arc) + 1];
  for (std::size_t i = 0; i < n; ++i) start[i + 1] += start[i];
  std::vector<std::pair<std::uint32_t, double>> bucket(arcs.size());
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (const auto& [a, b, l] : arcs) bucket[fill[a]++] = {b, l};
  }
  g.offsets.assign(n + 1, 0);
  g.targets.reserve(arcs.size() / 2 + n);
  g.lengths.reserve(arcs.size() / 2 + n);
  for (std::size_t a = 0; a < n; ++a) {
    std::sort(bucket.begin() + start[a], bucket.begin() + start[a + 1]);
    for (std::uint32_t i = start[a]; i < start[a + 1]; ++i) {
      if (i > start[a] && bucket[i - 1].first == bucket[i].first) continue;
      g.targets.push_back(bucket[i].first);
      g.lengths.push_back(bucket[i].second);
      ++g.offsets[a + 1];
    }
  }
  for (std::size_t i = 0; i < n; ++i) g.offsets[i + 1] += g.offsets[i];
  return g;
}

}  // namespace internal

MeshGraph mesh_graph(const internal::Mesh_arrays& mesh) { return internal::mesh_graph_of(mesh.points, mesh.faces); }

MeshGraph mesh_graph(std::vector<std::array<double, 3>> points,
                     const std::vector<std::array<std::uint32_t, 3>>& triangles) {
  return internal::mesh_graph_of(std::move(points), triangles);
}

BoundedDijkstra::BoundedDijkstra(const MeshGraph& graph, bool unfold)
    : graph_(&graph), unfold_(unfold), dist_(graph.size(), infinity), settled_(graph.size(), 0) {}

void BoundedDijkstra::offer(std::uint32_t w, double nd, double radius) {
  if (settled_[w] || !(nd < dist_[w]) || nd > radius) return;
  if (dist_[w] == infinity) touched_.push_back(w);
  dist_[w] = nd;
  heap_.emplace_back(nd, w);
  std::push_heap(heap_.begin(), heap_.end(), std::greater<std::pair<double, std::uint32_t>>());
}

std::size_t BoundedDijkstra::run(const std::vector<std::pair<std::uint32_t, double>>& sources, double radius,
                                 const std::function<bool(std::uint32_t, double)>& visit) {
  for (auto v : touched_) dist_[v] = infinity, settled_[v] = 0;
  touched_.clear();
  order_.clear();
  heap_.clear();
  const auto cmp = std::greater<std::pair<double, std::uint32_t>>();
  for (const auto& [v, d] : sources) {
    if (v >= graph_->size()) throw Error(ErrorCategory::invalid_argument, "Dijkstra: a source vertex is out of range");
    if (!(d <= radius) || !(d < dist_[v])) continue;
    if (dist_[v] == infinity) touched_.push_back(v);
    dist_[v] = d;
    heap_.emplace_back(d, v);
    std::push_heap(heap_.begin(), heap_.end(), cmp);
  }
  const auto& off = graph_->offsets;
  const auto& tgt = graph_->targets;
  const auto& len = graph_->lengths;
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), cmp);
    const auto [d, v] = heap_.back();
    heap_.pop_back();
    if (settled_[v] || d > dist_[v]) continue;
    settled_[v] = 1;
    order_.push_back(v);
    if (visit && !visit(v, d)) break;
    for (std::uint32_t a = off[v]; a < off[v + 1]; ++a) offer(tgt[a], d + len[a], radius);
    if (!unfold_) continue;
    // Across each triangle (v, a, b) with a settled: update b from the virtual source that the
    // distances of v and a place in the plane of the triangle.
    const auto& P = graph_->points;
    for (std::uint32_t i = graph_->triangle_offsets[v]; i < graph_->triangle_offsets[v + 1]; ++i) {
      const auto& t = graph_->triangles[graph_->vertex_triangles[i]];
      for (int c = 0; c < 3; ++c) {
        const std::uint32_t a = t[c], b = t[(c + 1) % 3];
        if (a == v || b == v) continue;
        for (int swap = 0; swap < 2; ++swap) {
          const std::uint32_t s = swap ? b : a, w = swap ? a : b;  // s settled, w to update
          if (!settled_[s] || settled_[w]) continue;
          const double ds = dist_[s];
          const double ab =
              std::sqrt((P[s][0] - P[v][0]) * (P[s][0] - P[v][0]) + (P[s][1] - P[v][1]) * (P[s][1] - P[v][1]) +
                        (P[s][2] - P[v][2]) * (P[s][2] - P[v][2]));
          const double ac =
              std::sqrt((P[w][0] - P[v][0]) * (P[w][0] - P[v][0]) + (P[w][1] - P[v][1]) * (P[w][1] - P[v][1]) +
                        (P[w][2] - P[v][2]) * (P[w][2] - P[v][2]));
          const double bc =
              std::sqrt((P[w][0] - P[s][0]) * (P[w][0] - P[s][0]) + (P[w][1] - P[s][1]) * (P[w][1] - P[s][1]) +
                        (P[w][2] - P[s][2]) * (P[w][2] - P[s][2]));
          const double du = internal::unfold_distance(d, ds, ab, ac, bc);
          // Never below the distance being settled: vertices stay settled in order of distance.
          if (du < infinity) offer(w, std::max(du, d), radius);
        }
      }
    }
  }
  return order_.size();
}

}  // namespace graft
