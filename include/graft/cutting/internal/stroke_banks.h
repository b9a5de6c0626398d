// SPDX-License-Identifier: GPL-3.0-or-later
// Stroke cutting stage 2a, "the stroke's banks": the faces beside the stroke, left and right of
// its drawing direction, grown over the surface with the stroke as a wall; and the corridors a
// loop may be looked for in (where the two banks meet; the section by the stroke's plane).
// Internal; included by stroke_cut_impl.h.
#pragma once

#include <graft/core/internal/stamped_array.h>
#include <graft/cutting/internal/cut_graph.h>

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <functional>
#include <limits>
#include <queue>
#include <vector>

namespace graft {
namespace internal {
namespace cutting {

/// The two banks. Per face (sparse): `side` 0 (left), 1 (right) or -1 (not reached, or on the
/// stroke); `distance` from the stroke's side along centroids. `reached` lists the faces with a
/// side, in the order they were first reached.
struct StrokeBanks {
  StampedArray<signed char> side;
  StampedArray<double> distance;
  StampedArray<std::uint32_t> origin;  ///< per face: the index in S of the stroke face it grew from
  StampedArray<char> on_stroke;
  std::vector<std::uint32_t> reached;
  double stroke_length = 0;  ///< along S's centroids
  double reach = 0;          ///< how far the banks grew
};

/// Grows the banks from the faces beside S (each joins the side of S's drawing direction it
/// lies on) by Dijkstra over centroid distances, S a wall, each face joining the nearer bank
/// (ties to the left); as far as max(6 x the stroke's length, 10 mean edges): far enough to meet
/// round a limb up to six times the stroke's length around.
/// Complexity: O(R log R) for the R faces within that reach; memory touched O(R).
inline void grow_banks(const CutGraph& g, const std::vector<std::uint32_t>& S, StrokeBanks& b) {
  const std::size_t nf = g.size();
  b.side.prepare(nf, -1);
  b.distance.prepare(nf, std::numeric_limits<double>::infinity());
  b.on_stroke.prepare(nf, 0);
  b.origin.prepare(nf, none);
  b.reached.clear();
  for (auto f : S) b.on_stroke.set(f, 1);
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  for (std::size_t i = 0; i < S.size(); ++i) {
    // The drawing direction from the run's faces on either side. (Taken over more faces, or
    // from the stroke's nearest segment, it misjudges fewer faces of a run that zig-zags on a
    // fine mesh, but coarse runs that turn back are then judged worse: the elk's part 0 in the
    // cut family.)
    const V3 dir = sub3(g.centroid[S[i + 1 < S.size() ? i + 1 : i]], g.centroid[S[i > 0 ? i - 1 : 0]]);
    const V3 left = cross3(g.normal[S[i]], dir);
    for (auto n : g.neighbour[S[i]]) {
      if (n == none || b.on_stroke[n] || b.side[n] >= 0) continue;
      b.side.set(n, dot3(sub3(g.centroid[n], g.centroid[S[i]]), left) > 0 ? 0 : 1);
      b.distance.set(n, 0);
      b.origin.set(n, static_cast<std::uint32_t>(i));
      b.reached.push_back(n);
      q.push({0.0, n});
    }
  }
  b.stroke_length = 0;
  for (std::size_t i = 1; i < S.size(); ++i) b.stroke_length += norm3(sub3(g.centroid[S[i]], g.centroid[S[i - 1]]));
  b.reach = std::max(6 * b.stroke_length, 10 * g.mean_edge);
  while (!q.empty()) {
    const auto [c, f] = q.top();
    q.pop();
    if (c > b.distance[f]) continue;
    for (auto n : g.neighbour[f]) {
      if (n == none || b.on_stroke[n]) continue;
      const double nc = c + norm3(sub3(g.centroid[n], g.centroid[f]));
      if (nc > b.reach) continue;
      const double dn = b.distance[n];
      if (nc < dn || (nc == dn && b.side[f] < b.side[n])) {
        if (!b.side.written(n)) b.reached.push_back(n);
        b.distance.set(n, nc), b.side.set(n, b.side[f]), b.origin.set(n, b.origin[f]), q.push({nc, n});
      }
    }
  }
}

/// Faces a loop may be looked for in (sparse; none written: no corridor).
struct Corridor {
  StampedArray<char> in;
  bool exists = false;
};

/// The faces within `rings` rings of where the two banks meet (a face of one bank beside a
/// face of the other). Complexity: O(banks' faces).
inline void meeting_corridor(const CutGraph& g, const StrokeBanks& b, int rings, Corridor& c) {
  c.in.prepare(g.size(), 0);
  std::vector<std::pair<std::uint32_t, int>> queue;  // (face, ring)
  for (auto f : b.reached) {
    for (auto n : g.neighbour[f])
      if (n != none && !b.on_stroke[n] && b.side[n] >= 0 && b.side[n] != b.side[f]) {
        c.in.set(f, 1), queue.push_back({f, 0});
        break;
      }
  }
  for (std::size_t i = 0; i < queue.size(); ++i)
    if (queue[i].second < rings)
      for (auto n : g.neighbour[queue[i].first])
        if (n != none && !c.in[n]) c.in.set(n, 1), queue.push_back({n, queue[i].second + 1});
  c.exists = true;
}

/// The faces the plane of the stroke crosses, and one ring more, among the faces the banks
/// reached and the stroke's own (as far round as a loop is looked for). A stroke drawn on a
/// screen across a limb lies in a plane through the eye. A straight stroke (two points, or
/// more in a line) has the plane through its line and the mean normal of its faces (the part
/// seen face on). A stroke that is not flat has none (`exists` false).
/// Complexity: O(points + banks' faces).
inline void plane_corridor(const CutGraph& g, const SurfaceMesh& m, const std::vector<std::array<double, 3>>& stroke,
                           const std::vector<std::uint32_t>& S, const StrokeBanks& b, Corridor& c) {
  c.in.prepare(g.size(), 0);
  c.exists = false;
  if (stroke.size() < 2) return;
  V3 o{0, 0, 0};
  for (const auto& p : stroke)
    for (int k = 0; k < 3; ++k) o[k] += p[k] / static_cast<double>(stroke.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : stroke) {
    const Eigen::Vector3d q(p[0] - o[0], p[1] - o[1], p[2] - o[2]);
    cov += q * q.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  const auto ev = es.eigenvalues();  // ascending
  if (!(ev[2] > 0)) return;
  Eigen::Vector3d n = es.eigenvectors().col(0);
  if (!(ev[1] > 0.01 * ev[2])) {
    // A straight stroke: the plane through its line and the surface's normal along it (the
    // plane of a stroke drawn straight across the part, seen face on).
    const Eigen::Vector3d line = es.eigenvectors().col(2);
    Eigen::Vector3d up(0, 0, 0);
    for (auto f : S) up += Eigen::Vector3d(g.normal[f][0], g.normal[f][1], g.normal[f][2]);
    n = line.cross(up);
    if (!(n.norm() > 1e-6 * up.norm()) || !(up.norm() > 0)) return;
    n.normalize();
  } else if (!(ev[0] < 0.01 * ev[1])) {
    return;  // not flat
  }
  c.exists = true;
  std::vector<std::uint32_t> crossed;
  auto test = [&](std::uint32_t f) {
    bool below = false, above = false;
    for (auto vd : CGAL::vertices_around_face(m.halfedge(SurfaceMesh::Face_index(f)), m)) {
      const auto& q = m.point(vd);
      const double s = n[0] * (q.x() - o[0]) + n[1] * (q.y() - o[1]) + n[2] * (q.z() - o[2]);
      below = below || s <= 0, above = above || s >= 0;
    }
    if (below && above) crossed.push_back(f);
  };
  // The banks' faces and the stroke's (two disjoint lists: the stroke is the banks' wall). The
  // corridor is a set: the order they are tested in does not matter.
  for (auto f : b.reached) test(f);
  for (auto f : S) test(f);
  for (auto f : crossed) c.in.set(f, 1);
  for (auto f : crossed)
    for (auto nb : g.neighbour[f])
      if (nb != none) c.in.set(nb, 1);
}

}  // namespace cutting
}  // namespace internal
}  // namespace graft
