// SPDX-License-Identifier: GPL-3.0-or-later
// Snapping stage "overlap cut": where to cut two snapped parts so that each point of their
// overlap goes to one of them (internal; included by snap_pipeline_impl.h).
//
// Once snapped, the parts lie on each other where they overlap. A point of A that lies on B
// (within a tolerance, normals agreeing, away from B's border) is kept when it is deeper in A
// than its foot is in B, "deeper" measured along the surface from each part's own border,
// all of its loops: on a strip of overlap whose points are d_A from A's border and d_B from
// B's, d_A + d_B is the strip's width, so both parts are cut on the strip's middle line, and
// the two cut lines lie on each other. The rule does not ask which loops were paired: a piece
// of B that lies wholly on A (a loop of B without a partner, inside the overlap) is nearer to
// its own border everywhere and is cut away; a border of either part that nothing covers
// stays as it is.
#pragma once

#include <graft/core/internal/union_find.h>
#include <graft/snapping/snap_impl.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <vector>

namespace graft {
namespace internal {
namespace snapping {

/// Per part: its vertices' distance along the edges from the part's border (all loops), up
/// to `bound` (inf beyond), and the vertices reached.
inline Growth border_distance(const Part& p, double bound) {
  std::vector<std::pair<std::uint32_t, int>> sources;
  for (const auto& loop : p.loops)
    for (auto v : loop) sources.push_back({v, 0});
  Growth g;
  grow(p, sources, bound, g);
  return g;
}

/// What the overlap cut decided for one part.
struct PartCut {
  std::vector<double> f;    ///< per part vertex: keep where > 0 (clip_positive); 1e30 far away
  std::vector<char> near;   ///< per triangle: all corners within the bound of the border (clipped; the rest is copied)
  std::size_t covered = 0;  ///< vertices found lying on the other part
  /// (vertex of this part, nearest vertex of the other) for every vertex found lying on it:
  /// which pieces of the two parts the merge joins.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> touch;
};

/// The surface of `q` nearest to x, from q's vertex nearest to x (within `max_distance`) among
/// `ids` (the tree over their positions): distance to the closest point of the triangles
/// around that vertex, that point's interpolated `field` (per q vertex), whether the vertex
/// is on q's border, and its normal.
struct Foot {
  double distance = inf, value = inf;
  bool border = true;
  V3 normal{0, 0, 0};
  std::uint32_t vertex = none;
};

inline Foot foot_on(const Part& q, const std::vector<std::uint32_t>& ids, const KdTree& tree,
                    const std::vector<double>& field, const V3& x, double max_distance) {
  Foot out;
  double d2;
  const auto k = tree.nearest(x, max_distance * max_distance, d2);
  if (k == KdTree::none) return out;
  const std::uint32_t v = ids[k];
  out.vertex = v;
  out.border = q.on_border[v];
  out.distance = std::sqrt(d2);
  out.value = field[v];
  out.normal = vertex_normal(q, v);
  double best = d2;
  for (std::uint32_t i = q.vt_off[v]; i < q.vt_off[v + 1]; ++i) {
    const auto& t = q.tris[q.vt[i]];
    if (!std::isfinite(field[t[0]]) || !std::isfinite(field[t[1]]) || !std::isfinite(field[t[2]])) continue;
    const V3 e0 = sub(q.pos[t[1]], q.pos[t[0]]), e1 = sub(q.pos[t[2]], q.pos[t[0]]), w = sub(x, q.pos[t[0]]);
    const double a00 = dot(e0, e0), a01 = dot(e0, e1), a11 = dot(e1, e1), b0 = dot(w, e0), b1 = dot(w, e1);
    const double det = a00 * a11 - a01 * a01;
    if (!(det > 0)) continue;
    const double s = (a11 * b0 - a01 * b1) / det, u = (a00 * b1 - a01 * b0) / det;
    if (s < 0 || u < 0 || s + u > 1) continue;
    V3 c;
    for (int j = 0; j < 3; ++j) c[j] = q.pos[t[0]][j] + s * e0[j] + u * e1[j];
    const double e2 = dot(sub(x, c), sub(x, c));
    if (e2 < best) {
      best = e2;
      out.value = (1 - s - u) * field[t[0]] + s * field[t[1]] + u * field[t[2]];
    }
  }
  out.distance = std::sqrt(best);
  return out;
}

/// The cut of both parts (see the file comment). `bound`: how far from its border a part's
/// overlap can reach (its distances are computed that far, O(the strip's size)); `tolerance`:
/// how close a point must lie to the other part to count as lying on it.
inline bool overlap_cut_within(const Part& a, const Part& b, double bound, double tolerance, PartCut& ca,
                               PartCut& cb) {
  Growth ga, gb;
  both([&] { ga = border_distance(a, bound); }, [&] { gb = border_distance(b, bound); });
  // Distances are trusted up to 0.9 bound: beyond, a vertex counts as deep inside its part.
  const double deep = 0.9 * bound;
  // Ties go to A (the anchor when there is one), so that no point of the overlap is cut from
  // both parts.
  const double tie = 1e-9 * (a.mean_edge + b.mean_edge);
  const double coincident = 1e-6 * (a.mean_edge + b.mean_edge);
  std::atomic<bool> too_deep{false};  // a covered point deeper than `deep` in both parts
  auto cut_of = [&](const Part& p, const Growth& gp, const Part& q, const Growth& gq, PartCut& out) {
    const double bias = &p == &a ? tie : -tie;
    // The feet are looked for among q's vertices in the box of p's strip (all of them: a piece
    // of p may lie on q far from q's border, where q counts as deep).
    const double reach = tolerance + 2 * q.mean_edge;
    V3 lo{inf, inf, inf}, hi{-inf, -inf, -inf};
    for (auto v : gp.order)
      for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p.pos[v][k]), hi[k] = std::max(hi[k], p.pos[v][k]);
    std::vector<std::uint32_t> ids;
    std::vector<KdTree::Point> pts;
    for (std::uint32_t v = 0; v < q.size(); ++v) {
      bool in = true;
      for (int k = 0; k < 3; ++k) in = in && q.pos[v][k] >= lo[k] - reach && q.pos[v][k] <= hi[k] + reach;
      if (in) ids.push_back(v), pts.push_back(q.pos[v]);
    }
    out.f.assign(p.size(), 1e30);
    out.covered = 0;
    if (!pts.empty()) {
      const KdTree tree(pts, false);
      std::vector<double> field(q.size(), deep);
      for (auto v : gq.order) field[v] = std::min(gq.dist[v], deep);
      std::vector<std::uint32_t> covered(gp.order.size(), none);
      for_blocks(gp.order.size(), 512, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
          const std::uint32_t v = gp.order[i];
          const Foot ft = foot_on(q, ids, tree, field, p.pos[v], reach);
          // A foot on q's border is taken only when the point lies on q to rounding (the
          // parts share that point): nearer than the tolerance, it may lie beyond q's border.
          if ((ft.border && !(ft.distance <= coincident)) || !(ft.distance <= tolerance) ||
              dot(vertex_normal(p, v), ft.normal) < 0.5)
            continue;
          out.f[v] = std::min(gp.dist[v], deep) - ft.value + bias;
          if (ft.value >= deep && gp.dist[v] >= deep) too_deep = true;
          covered[i] = ft.vertex;
        }
      });
      for (std::size_t i = 0; i < covered.size(); ++i)
        if (covered[i] != none) out.touch.push_back({gp.order[i], covered[i]});
      out.covered = out.touch.size();
    }
    out.near.assign(p.tris.size(), 0);
    for (std::size_t t = 0; t < p.tris.size(); ++t) {
      bool in = true;
      for (auto v : p.tris[t]) in = in && gp.dist[v] <= bound;
      out.near[t] = in;
    }
  };
  both([&] { cut_of(a, ga, b, gb, ca); }, [&] { cut_of(b, gb, a, ga, cb); });
  return !too_deep;
}

/// overlap_cut_within from `bound`, doubled (up to 16 times as far) while some point of the
/// overlap lies deeper than the distances reach in both parts (a wide overlap: its middle
/// line would not be found).
inline void overlap_cut(const Part& a, const Part& b, double bound, double tolerance, PartCut& ca, PartCut& cb) {
  for (int round = 0; !overlap_cut_within(a, b, bound, tolerance, ca, cb) && round < 4; ++round) bound *= 2;
}

}  // namespace snapping
}  // namespace internal
}  // namespace graft
