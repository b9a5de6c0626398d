// SPDX-License-Identifier: GPL-3.0-or-later
// Snapping stage "the snapping region": round each paired loop, the part's points that face
// the other part (the region, of geodesic size R per pair) and the zone beyond it where the
// motion fades into the part's rigid one, with their geodesic distances from the loop, the
// GeoTree, the samples and the blending weights Soft-ICP uses (internal; included by
// snap_pipeline_impl.h). The driver (snap_once) probes both parts, drops the pairs that do
// not overlap, fits the regions (region_fit.h) and builds the zones.
#pragma once

#include <graft/snapping/snap_impl.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace graft {
namespace internal {
namespace snapping {

/// First pass of part x's regions for its loops lx, facing y's loops ly pair by pair: per pair
/// the vertices of x nearest to the other loop's vertices (those within opt.max_gap of its
/// radius: the region's far edge), their largest edge distance from x's loop (R_plain) and the
/// median gap to the other loop; the growth from the loops is kept for build_zone(). The
/// growth doubles from one loop radius up to opt.search_distance radii and stops once every
/// pair's nearest points lie within half of what it reached, so its cost follows the overlap.
/// An empty `closest` or a large gap says that a pair does not overlap (the driver drops it).
struct Probe {
  std::vector<std::vector<std::uint32_t>> closest;  // per pair: part vertices
  std::vector<double> R_plain, gap;
  Growth growth;  // the edge-distance growth from the loops, up to `bound`
  double bound = 0;
};

inline Probe probe(const Part& x, const std::vector<int>& lx, const Part& y, const std::vector<int>& ly,
                   const SnapOptions& opt) {
  Probe pr;
  std::vector<std::pair<std::uint32_t, int>> sources;
  double radius = 0;
  for (std::size_t k = 0; k < lx.size(); ++k) {
    for (auto v : x.loops[lx[k]]) sources.push_back({v, static_cast<int>(k)});
    radius = std::max({radius, x.loop_radius[lx[k]], y.loop_radius[ly[k]]});
  }
  // The search grows in doubling steps from one loop radius up to search_distance radii, and
  // stops once, for every pair, the nearest points of all the other loop's vertices (matched
  // or not) lie within half of what it reached, so that growing further would only reach
  // points farther along the surface: its cost follows the overlap, not the part.
  const double limit = opt.search_distance * radius + 2 * x.mean_edge;
  Growth& g = pr.growth;
  for (pr.bound = std::min(radius + 2 * x.mean_edge, limit);; pr.bound = std::min(2 * pr.bound, limit)) {
    grow(x, sources, pr.bound, g);
    pr.closest.clear(), pr.R_plain.clear(), pr.gap.clear();
    bool inside = true;
    for (std::size_t k = 0; k < lx.size(); ++k) {
      double gap, farthest;
      pr.closest.push_back(closest_to_loop(x, g, static_cast<int>(k), y, y.loops[ly[k]],
                                           opt.max_gap * y.loop_radius[ly[k]], gap, farthest));
      double R = 0;
      for (auto v : pr.closest.back()) R = std::max(R, g.dist[v]);
      pr.R_plain.push_back(R);
      pr.gap.push_back(gap);
      inside = inside && !pr.closest.back().empty() && farthest <= 0.5 * pr.bound;
    }
    if (inside || pr.bound >= limit) break;
  }
  return pr;
}

/// The zone and region of part x for its loops lx, given the probe's nearest points. R[k], the
/// size of pair k's region, is the geodesic distance from the loop (unfolded Dijkstra) of its
/// farthest nearest point; the region holds the points within reach[k] = 1.5 R[k] (the
/// GeoTree's domain: matches of the other part's far points land there), the zone those within
/// 1.3 (1.5 + opt.rigid_distance) max R (plus two edges) along the edges, where the motion
/// fades into the part's global one between R and D = R (1 + opt.rigid_distance). `min_R`: the least region
/// size (the region fit's floor); 0 for the regions as found. Deterministic.
inline void build_zone(const Part& x, const std::vector<int>& lx, const Probe& pr, const SnapOptions& opt, Zone& z,
                       double min_R = 0) {
  std::vector<std::pair<std::uint32_t, int>> sources;
  for (std::size_t k = 0; k < lx.size(); ++k)
    for (auto v : x.loops[lx[k]]) sources.push_back({v, static_cast<int>(k)});
  double Rmax = min_R;
  for (double R : pr.R_plain) Rmax = std::max(Rmax, R);
  // The zone: within `bound` along the edges. The probe's growth holds it when it reached as
  // far (a bounded Dijkstra settles the same vertices, with the same distances and labels, in
  // the same order, as the prefix of a longer one).
  const double bound = 1.3 * Rmax * (1.5 + opt.rigid_distance) + 2 * x.mean_edge;
  Growth own;
  if (bound > pr.bound) grow(x, sources, bound, own);
  const Growth& g = bound > pr.bound ? own : pr.growth;
  z = Zone();
  z.vertex.assign(g.order.begin(), std::upper_bound(g.order.begin(), g.order.end(), bound,
                                                    [&](double b, std::uint32_t v) { return b < g.dist[v]; }));
  std::sort(z.vertex.begin(), z.vertex.end());
  z.local.assign(x.size(), none);
  for (std::uint32_t i = 0; i < z.vertex.size(); ++i) z.local[z.vertex[i]] = i;
  z.pair.resize(z.vertex.size());
  for (std::uint32_t i = 0; i < z.vertex.size(); ++i) z.pair[i] = g.label[z.vertex[i]];
  // Geodesics (unfolded Dijkstra) on the inner zone, which holds the region with a margin;
  // beyond it, where distances only fade the motion into the rigid one, the edge distances of
  // the growth, scaled to agree with the geodesics at the inner zone's edge. The cost of the
  // zone beyond the region is then one plain Dijkstra.
  const double inner_bound = 1.3 * 1.5 * Rmax + 4 * x.mean_edge;
  std::vector<std::uint32_t> inner_of(z.vertex.size(), none), inner_zone;
  for (std::uint32_t i = 0; i < z.vertex.size(); ++i)
    if (g.dist[z.vertex[i]] <= inner_bound)
      inner_of[i] = static_cast<std::uint32_t>(inner_zone.size()), inner_zone.push_back(i);
  {
    std::vector<V3> points;
    std::vector<std::array<std::uint32_t, 3>> faces;
    points.reserve(inner_zone.size());
    for (auto i : inner_zone) points.push_back(x.rest[z.vertex[i]]);
    // The triangles with three corners in the inner zone, each from its first corner in the
    // zone's order (a pass over the zone, not over the part).
    for (auto i : inner_zone) {
      const std::uint32_t v = z.vertex[i];
      for (std::uint32_t e = x.vt_off[v]; e < x.vt_off[v + 1]; ++e) {
        const auto& t = x.tris[x.vt[e]];
        std::array<std::uint32_t, 3> q{none, none, none};
        bool first = true;
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t j = z.local[t[k]];
          if (j != none) q[k] = inner_of[j];
          first = first && (t[k] == v || (q[k] != none && q[k] > inner_of[i]));
        }
        if (first && q[0] != none && q[1] != none && q[2] != none) faces.push_back(q);
      }
    }
    z.graph = mesh_graph(std::move(points), faces);
  }
  BoundedDijkstra bd(z.graph, true);
  std::vector<std::pair<std::uint32_t, double>> src;
  for (const auto& [v, l] : sources) src.push_back({inner_of[z.local[v]], 0.0});
  bd.run(src, inf);
  std::vector<double> ratios;
  for (std::uint32_t j = 0; j < inner_zone.size(); ++j) {
    const double plain = g.dist[z.vertex[inner_zone[j]]], geo = bd.distance(j);
    if (plain >= 0.5 * inner_bound && std::isfinite(geo) && plain > 0) ratios.push_back(geo / plain);
  }
  double kappa = 1;
  if (!ratios.empty()) {
    std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
    kappa = ratios[ratios.size() / 2];
  }
  z.d.resize(z.vertex.size());
  for (std::uint32_t i = 0; i < z.vertex.size(); ++i) {
    const double geo = inner_of[i] != none ? bd.distance(inner_of[i]) : inf;
    z.d[i] = std::isfinite(geo) ? geo : kappa * g.dist[z.vertex[i]];
  }
  z.R.assign(lx.size(), min_R);
  for (std::size_t k = 0; k < lx.size(); ++k) {
    for (auto v : pr.closest[k])
      if (z.local[v] != none && std::isfinite(z.d[z.local[v]])) z.R[k] = std::max(z.R[k], z.d[z.local[v]]);
  }
  // The GeoTree's domain reaches beyond R by `extend` R: the matches of the other part's points
  // near the far edge of the region lie there.
  constexpr double extend = 0.5;
  for (std::size_t k = 0; k < lx.size(); ++k) z.reach.push_back(z.R[k] * (1 + extend));
  for (std::size_t k = 0; k < lx.size(); ++k) z.D.push_back(z.R[k] * (1 + opt.rigid_distance));
  // The region (inside the inner zone), and each other zone point's foot: where its shortest
  // path from the loop leaves the region (in order of distance, a point's nearer neighbours
  // come first).
  z.region_of.assign(z.vertex.size(), none);
  for (std::uint32_t i = 0; i < z.vertex.size(); ++i)
    if (inner_of[i] != none && z.d[i] <= z.reach[z.pair[i]])
      z.region_of[i] = static_cast<std::uint32_t>(z.region.size()), z.region.push_back(i);
  z.foot.assign(z.vertex.size(), none);
  std::vector<std::uint32_t> by_distance(z.vertex.size());
  std::iota(by_distance.begin(), by_distance.end(), 0u);
  std::sort(by_distance.begin(), by_distance.end(),
            [&](std::uint32_t a, std::uint32_t b) { return z.d[a] != z.d[b] ? z.d[a] < z.d[b] : a < b; });
  for (auto i : by_distance) {
    if (z.region_of[i] != none && z.d[i] <= z.R[z.pair[i]]) {
      z.foot[i] = z.region_of[i];
      continue;
    }
    double best = inf;
    const std::uint32_t v = z.vertex[i];
    for (std::uint32_t e = x.vt_off[v]; e < x.vt_off[v + 1]; ++e)
      for (auto w : x.tris[x.vt[e]]) {
        const std::uint32_t j = z.local[w];
        if (j == none || j == i) continue;
        if (z.d[j] < z.d[i] && z.foot[j] != none && z.d[j] < best) best = z.d[j], z.foot[i] = z.foot[j];
      }
  }
  // A point whose neighbours are all farther (a local minimum of the mixed distances) got no
  // foot: it takes one from a neighbour that has one, spreading outwards.
  {
    std::vector<std::uint32_t> frontier;
    for (std::uint32_t i = 0; i < z.vertex.size(); ++i)
      if (z.foot[i] != none) frontier.push_back(i);
    while (!frontier.empty()) {
      std::vector<std::uint32_t> next;
      for (auto i : frontier) {
        const std::uint32_t v = z.vertex[i];
        for (std::uint32_t e = x.vt_off[v]; e < x.vt_off[v + 1]; ++e)
          for (auto w : x.tris[x.vt[e]]) {
            const std::uint32_t j = z.local[w];
            if (j != none && z.foot[j] == none) z.foot[j] = z.foot[i], next.push_back(j);
          }
      }
      frontier.swap(next);
    }
  }
  // The region's own graph and GeoTree.
  MeshGraph rg;
  {
    std::vector<V3> points;
    std::vector<std::array<std::uint32_t, 3>> faces;
    points.reserve(z.region.size());
    for (auto i : z.region) points.push_back(x.rest[z.vertex[i]]);
    for (const auto& t : z.graph.triangles) {
      const auto a = z.region_of[inner_zone[t[0]]], b = z.region_of[inner_zone[t[1]]],
                 c = z.region_of[inner_zone[t[2]]];
      if (a != none && b != none && c != none) faces.push_back({a, b, c});
    }
    rg = mesh_graph(std::move(points), faces);
  }
  z.area = rg.areas;
  {
    std::vector<char> border(inner_zone.size());
    for (std::uint32_t j = 0; j < inner_zone.size(); ++j) border[j] = x.on_border[z.vertex[inner_zone[j]]];
    const std::vector<double> K = gaussian_curvature(z.graph, border);
    z.curvature.resize(z.region.size());
    z.rim.resize(z.region.size());
    z.inner.resize(z.region.size());
    for (std::size_t r = 0; r < z.region.size(); ++r) {
      const std::uint32_t j = inner_of[z.region[r]];
      z.curvature[r] = K[j], z.rim[r] = border[j];
      z.inner[r] = z.d[z.region[r]] <= z.R[z.pair[z.region[r]]];
    }
  }
  GeoTreeOptions go;
  go.leaf_size = std::max(opt.leaf_size, static_cast<int>((z.region.size() + opt.max_samples - 1) / opt.max_samples));
  z.tree = GeoTree(std::move(rg), go);
  const int leaf = z.tree.levels() - 1;
  // Leaf spacing: the mean distance from a leaf's centre to the nearest other leaf's.
  double spacing = 0;
  std::size_t counted = 0;
  std::vector<std::vector<std::pair<std::uint32_t, double>>> nbrs(z.tree.patch_count(leaf));
  for (std::uint32_t p = 0; p < z.tree.patch_count(leaf); ++p) {
    nbrs[p] = z.tree.patch_neighbours(leaf, p);
    double m = inf;
    for (const auto& [q, d] : nbrs[p]) m = std::min(m, d);
    if (std::isfinite(m)) spacing += m, ++counted;
  }
  spacing = counted ? spacing / static_cast<double>(counted) : 2 * x.mean_edge;
  spacing = std::max(spacing, x.mean_edge);
  z.r_min = 1.5 * spacing;
  double rmax = 0;
  for (std::size_t k = 0; k < lx.size(); ++k) rmax = std::max(rmax, z.reach[k] + pi * x.loop_radius[lx[k]]);
  z.r_max = std::max(rmax, z.r_min);
  // Samples and blending.
  const auto& tp = z.tree.graph().points;
  z.blend_off.assign(z.region.size() + 1, 0);
  z.blend.clear();
  if (opt.aggregate) {
    std::vector<std::uint32_t> sample_of_leaf(z.tree.patch_count(leaf));
    for (std::uint32_t p = 0; p < z.tree.patch_count(leaf); ++p) {
      sample_of_leaf[p] = static_cast<std::uint32_t>(z.sample.size());
      z.sample.push_back(z.tree.patch_centre(leaf, p));
    }
    const double s2 = spacing * spacing;
    for (std::uint32_t r = 0; r < z.region.size(); ++r) {
      const std::uint32_t p = z.tree.patch_of(leaf, r);
      auto add = [&](std::uint32_t q) {
        const double d2 =
            dot(sub(tp[r], tp[z.tree.patch_centre(leaf, q)]), sub(tp[r], tp[z.tree.patch_centre(leaf, q)]));
        if (q == p || d2 < 6.25 * s2) z.blend.push_back({sample_of_leaf[q], static_cast<float>(std::exp(-d2 / s2))});
      };
      add(p);
      for (const auto& [q, d] : nbrs[p]) add(q);
      float total = 0;
      for (std::size_t i = z.blend_off[r]; i < z.blend.size(); ++i) total += z.blend[i].second;
      if (!(total > 0)) {  // far from every centre (a thin leaf): its own centre
        z.blend.resize(z.blend_off[r]);
        z.blend.push_back({sample_of_leaf[p], 1.0f});
        total = 1;
      }
      for (std::size_t i = z.blend_off[r]; i < z.blend.size(); ++i) z.blend[i].second /= total;
      z.blend_off[r + 1] = static_cast<std::uint32_t>(z.blend.size());
    }
  } else {
    for (std::uint32_t r = 0; r < z.region.size(); ++r) {
      z.sample.push_back(r);
      z.blend.push_back({r, 1.0f});
      z.blend_off[r + 1] = r + 1;
    }
  }
  for (auto s : z.sample) z.sample_d.push_back(z.d[z.region[s]]);
}

}  // namespace snapping
}  // namespace internal
}  // namespace graft
