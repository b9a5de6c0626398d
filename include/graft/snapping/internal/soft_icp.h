// SPDX-License-Identifier: GPL-3.0-or-later
// Snapping stage "Soft-ICP": the correspondence's figures and one step of the solver that moves
// a part's zone towards its matches (internal; included by snap_pipeline_impl.h). The driver
// (snap_once) alternates the parts, matching and stepping until the matches' median distance
// is under the tolerance or the iterations are spent.
#pragma once

#include <graft/core/internal/parallel.h>
#include <graft/snapping/internal/correspondence.h>
#include <graft/snapping/snap_impl.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace graft {
namespace internal {
namespace snapping {

/// The distances of the matches kept (weight > 0): mean, largest, median, how many.
struct Stats {
  double mean = 0, max = 0, median = 0;
  std::size_t count = 0;
};
inline Stats stats_of(const Matches& m) {
  Stats s;
  std::vector<double> d;
  for (std::size_t i = 0; i < m.weight.size(); ++i)
    if (m.weight[i] > 0) s.mean += m.distance[i], s.max = std::max(s.max, m.distance[i]), d.push_back(m.distance[i]);
  s.count = d.size();
  if (s.count) {
    s.mean /= static_cast<double>(s.count);
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    s.median = d[d.size() / 2];
  }
  return s;
}

// Scales that make D's terms comparable (see SnapOptions::weights): the regions' mean size
// and twice the 90th percentile of their |K|.
struct MatchScales {
  double length = 1, curvature = 1;
};
inline MatchScales match_scales(const Zone& za, const Zone& zb) {
  MatchScales m;
  double R = 0;
  for (double x : za.R) R += x;
  for (double x : zb.R) R += x;
  m.length = R / static_cast<double>(za.R.size() + zb.R.size());
  std::vector<double> ks;
  for (double k : za.curvature) ks.push_back(std::abs(k));
  for (double k : zb.curvature) ks.push_back(std::abs(k));
  if (!ks.empty()) {
    std::nth_element(ks.begin(), ks.begin() + (ks.size() * 9) / 10, ks.end());
    m.curvature = 2 * std::max(ks[(ks.size() * 9) / 10], 1e-12);
  }
  return m;
}

// The correspondence both ways (normals must be current), far matches rejected: the figures
// SnapResult reports before and after.
inline Stats match_stats(const Part& pa, const Zone& za, const Part& pb, const Zone& zb, const SnapOptions& opt,
                         const MatchScales& sc, double edge) {
  Matches mab, mba;
  match(pa, za, pb, zb, region_tree(pb, zb), opt.weights, sc.length, sc.curvature, mab);
  match(pb, zb, pa, za, region_tree(pa, za), opt.weights, sc.length, sc.curvature, mba);
  reject_far(mab, 3.0, edge);
  reject_far(mba, 3.0, edge);
  const Stats s1 = stats_of(mab), s2 = stats_of(mba);
  Stats s;
  s.count = s1.count + s2.count;
  s.mean = s.count ? (s1.mean * s1.count + s2.mean * s2.count) / static_cast<double>(s.count) : 0;
  s.max = std::max(s1.max, s2.max);
  s.median = std::max(s1.median, s2.median);
  return s;
}

/// One Soft-ICP step (the paper's point-wise local rigid transforms) moving part p's zone z
/// towards its matches m on the other part: at each sample of the zone the similarity (rigid
/// unless opt.allow_scale) that best moves the matched points of its geodesic neighbourhood
/// onto their targets, the neighbourhood's radius shrinking as the iterations go (`l`, the
/// share of opt.iterations done) and larger deeper in the region (elasticity k); region points
/// blend the transforms round them, the zone's points beyond the region fade from their
/// foot's motion into the part's global transform, which is composed into z.global.
/// Requires matches made on the zone's current positions (match(), reject_far()).
/// Complexity: per sample a neighbourhood query on the GeoTree (opt.aggregate) or a bounded
/// Dijkstra; parallel over samples, the same result with any number of threads.
inline void soft_icp_step(Part& p, Zone& z, const Matches& m, double l, double k, const SnapOptions& opt) {
  const std::size_t nr = z.region.size();
  std::vector<PairMoments> mom(nr);
  PairMoments total;
  for (std::size_t r = 0; r < nr; ++r) {
    if (!(m.weight[r] > 0)) continue;
    mom[r] = PairMoments::of(p.pos[z.vertex[z.region[r]]], m.target[r], m.weight[r]);
    total += mom[r];
  }
  const double min_spread2 = 0.25 * p.mean_edge * p.mean_edge;
  const Affine global = solve_similarity(total, l, opt.allow_scale, min_spread2);
  std::vector<PairMoments> sums;
  if (opt.aggregate) sums = z.tree.patch_sums(mom);
  std::vector<Affine> T(z.sample.size());
  const double min_w = 1e-12 * std::max(total.w, 1e-300);
  const double u = opt.iterations > 1 ? (l * opt.iterations - 1) / (opt.iterations - 1) : 1.0;
  auto radius_at = [&](std::size_t s) {
    const double R = z.R[z.pair[z.region[z.sample[s]]]];
    const double dh = std::max(z.sample_d[s] / std::max(R, 1e-300), 0.02);
    const double e = u * k / dh;
    return std::max(z.r_max * std::exp(-e * e), z.r_min);
  };
  if (opt.aggregate) {
    for_blocks_with(
        z.sample.size(), 16,
        [] {
          GeoNeighbourhood nb;
          nb.list_vertices = false;  // sums only
          return nb;
        },
        [&](std::size_t begin, std::size_t end, GeoNeighbourhood& nb) {
          for (std::size_t s = begin; s < end; ++s) {
            // A neighbourhood without matches (beyond the other part's border) grows until it
            // has some: the nearest matches, not the whole part's, say how such a point moves.
            PairMoments M;
            for (double r = radius_at(s); !(M.w > min_w) && r < 4 * z.r_max; r *= 2) {
              z.tree.query(z.sample[s], r, nb);
              M = z.tree.sum(nb, mom, sums);
            }
            if (!(M.w > min_w)) M = total;
            T[s] = solve_similarity(M, l, opt.allow_scale, min_spread2);
          }
        });
  } else {
    for_blocks_with(
        z.sample.size(), 16, [&] { return BoundedDijkstra(z.tree.graph(), true); },
        [&](std::size_t begin, std::size_t end, BoundedDijkstra& bd) {
          for (std::size_t s = begin; s < end; ++s) {
            PairMoments M;
            for (double r = radius_at(s); !(M.w > min_w) && r < 4 * z.r_max; r *= 2) {
              M = PairMoments();
              bd.run({{z.sample[s], 0.0}}, r, [&](std::uint32_t v, double) {
                M += mom[v];
                return true;
              });
            }
            if (!(M.w > min_w)) M = total;
            T[s] = solve_similarity(M, l, opt.allow_scale, min_spread2);
          }
        });
  }
  // Move the zone: region points blend the transforms around them; points beyond the region
  // fade from their foot's motion into the part's global transform.
  auto blended_at = [&](std::uint32_t r, const V3& x) {
    V3 y{0, 0, 0};
    for (std::uint32_t j = z.blend_off[r]; j < z.blend_off[r + 1]; ++j) {
      const V3 t = T[z.blend[j].first](x);
      for (int c = 0; c < 3; ++c) y[c] += z.blend[j].second * t[c];
    }
    return y;
  };
  // Each region point's move, and how far it differs from the global transform's: points
  // beyond the region take their foot's difference (a translation, so that a local rotation is
  // not levered up by the distance to the foot), fading out towards the rigid distance.
  std::vector<V3> region_move(nr), correction(nr);
  for_blocks(nr, 1024, [&](std::size_t begin, std::size_t end) {
    for (std::size_t r = begin; r < end; ++r) {
      const V3& x = p.pos[z.vertex[z.region[r]]];
      region_move[r] = blended_at(static_cast<std::uint32_t>(r), x);
      correction[r] = sub(region_move[r], global(x));
    }
  });
  std::vector<V3> moved(z.vertex.size());
  for_blocks(z.vertex.size(), 1024, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const V3& x = p.pos[z.vertex[i]];
      const int pr = z.pair[i];
      if (z.region_of[i] != none && z.inner[z.region_of[i]]) {
        moved[i] = region_move[z.region_of[i]];
      } else if (z.foot[i] != none && z.d[i] < z.D[pr]) {
        const double lam = smoothstep((z.d[i] - z.R[pr]) / std::max(z.D[pr] - z.R[pr], 1e-300));
        const V3 g = global(x);
        for (int c = 0; c < 3; ++c) moved[i][c] = g[c] + (1 - lam) * correction[z.foot[i]][c];
      } else {
        moved[i] = global(x);
      }
    }
  });
  for (std::size_t i = 0; i < z.vertex.size(); ++i) p.pos[z.vertex[i]] = moved[i];
  z.global = z.global.then(global);
}

}  // namespace snapping
}  // namespace internal
}  // namespace graft
