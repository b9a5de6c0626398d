// SPDX-License-Identifier: GPL-3.0-or-later
// Snapping stage "correspondence": each region point of one part matched to a point of the
// other part's region (internal; included by snap_pipeline_impl.h). Soft-ICP (soft_icp.h)
// moves the parts along these matches.
#pragma once

#include <graft/snapping/snap_impl.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace graft {
namespace internal {
namespace snapping {

/// One direction of the correspondence (the paper's D, §4): for each inner vertex of p's
/// snapping region, the vertex of q's extended region (the region and a margin beyond it, so
/// that matches near the region's far edge are not pulled inwards) with the least
/// D = w1 |a-b| / R + w2 angle / pi + w3 |Ka - Kb| / K_scale among its KdTree::neighbours (8)
/// Euclidean nearest points (`qtree`: region_tree(q, zq)). A match on q's border is dropped (the
/// counterpart lies beyond q: a partial overlap); pairs with opposite normals get no weight,
/// the others their region area. Requires both zones' normals current (vertex_normals).
/// Complexity: O(n log m) for n region points of p and m of q; parallel, deterministic.
struct Matches {
  std::vector<V3> target;      // region id of p -> matched point
  std::vector<double> weight;  // 0: unmatched
  std::vector<double> distance;
};

inline void match(const Part& p, const Zone& zp, const Part& q, const Zone& zq, const KdTree& qtree,
                  const std::array<double, 3>& w, double length_scale, double curvature_scale, Matches& out) {
  const std::size_t n = zp.region.size();
  out.target.assign(n, V3{0, 0, 0});
  out.weight.assign(n, 0.0);
  out.distance.assign(n, 0.0);
  for_blocks(n, 256, [&](std::size_t begin, std::size_t end) {
    std::uint32_t idx[KdTree::neighbours];
    double d2[KdTree::neighbours];
    for (std::size_t r = begin; r < end; ++r) {
      if (!zp.inner[r]) continue;
      const V3& x = p.pos[zp.vertex[zp.region[r]]];
      const int k = qtree.k_nearest(x, idx, d2);
      double best = inf;
      std::uint32_t pick = none;
      for (int c = 0; c < k; ++c) {
        const double cosang = std::clamp(dot(zp.normal[r], zq.normal[idx[c]]), -1.0, 1.0);
        const double D = w[0] * std::sqrt(d2[c]) / length_scale + w[1] * std::acos(cosang) / pi +
                         w[2] * std::abs(zp.curvature[r] - zq.curvature[idx[c]]) / curvature_scale;
        if (D < best) best = D, pick = idx[c];
      }
      // A match on the other part's border stands for surface beyond it, where that part has
      // none: the point's counterpart is missing, not there (partial overlap).
      if (pick == none || zq.rim[pick]) continue;
      const V3& y = q.pos[zq.vertex[zq.region[pick]]];
      out.target[r] = y;
      out.distance[r] = dist(x, y);
      out.weight[r] = dot(zp.normal[r], zq.normal[pick]) > 0 ? zp.area[r] : 0.0;
    }
  });
}

// Rejects matches much longer than is typical (ICP's usual outlier rule): longer than
// `factor` times the median match, and than `floor`. Such a match pairs a point beyond the
// overlap with the nearest thing on the other part's edge.
inline void reject_far(Matches& m, double factor, double floor) {
  std::vector<double> d;
  for (std::size_t i = 0; i < m.weight.size(); ++i)
    if (m.weight[i] > 0) d.push_back(m.distance[i]);
  if (d.empty()) return;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  const double limit = std::max(factor * d[d.size() / 2], floor);
  for (std::size_t i = 0; i < m.weight.size(); ++i)
    if (m.distance[i] > limit) m.weight[i] = 0;
}

/// The KdTree of p's region points at their current positions (match() takes the other part's).
inline KdTree region_tree(const Part& p, const Zone& z) {
  std::vector<KdTree::Point> pts(z.region.size());
  for (std::size_t r = 0; r < z.region.size(); ++r) pts[r] = p.pos[z.vertex[z.region[r]]];
  return KdTree(pts, false);
}

}  // namespace snapping
}  // namespace internal
}  // namespace graft
