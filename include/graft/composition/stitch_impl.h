// SPDX-License-Identifier: GPL-3.0-or-later
// Definitions for stitch.h (compiled into graft::instances).
#pragma once

#include <graft/composition/internal/zip.h>
#include <graft/composition/stitch.h>
#include <graft/core/error.h>
#include <graft/registration/kd_tree.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>

namespace graft {
namespace internal {

// The border loops of an indexed triangle set, each as its vertices in the direction of the
// triangles' own edges (u -> v of a triangle whose edge v -> u has no triangle).
inline std::vector<std::vector<std::uint32_t>> border_loops(const std::vector<std::array<std::uint32_t, 3>>& tris) {
  // Directed edges as sorted 64-bit keys: a border edge u -> v is one whose v -> u is absent.
  std::vector<std::uint64_t> directed;
  directed.reserve(3 * tris.size());
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k) directed.push_back((std::uint64_t(t[k]) << 32) | t[(k + 1) % 3]);
  std::sort(directed.begin(), directed.end());
  std::vector<std::pair<std::uint32_t, std::uint32_t>> next;  // border edges u -> v, sorted by u
  for (std::uint64_t e : directed) {
    const std::uint32_t u = static_cast<std::uint32_t>(e >> 32), v = static_cast<std::uint32_t>(e);
    if (!std::binary_search(directed.begin(), directed.end(), (std::uint64_t(v) << 32) | u)) next.emplace_back(u, v);
  }
  next.erase(std::unique(next.begin(), next.end()), next.end());
  std::vector<char> used(next.size(), 0);
  auto first_from = [&](std::uint32_t u) -> std::size_t {  // an unused border edge leaving u, or npos
    auto it = std::lower_bound(next.begin(), next.end(), std::make_pair(u, std::uint32_t(0)));
    for (; it != next.end() && it->first == u; ++it)
      if (!used[it - next.begin()]) return static_cast<std::size_t>(it - next.begin());
    return std::string::npos;
  };
  std::vector<std::vector<std::uint32_t>> loops;
  for (std::size_t s0 = 0; s0 < next.size(); ++s0) {
    if (used[s0]) continue;
    used[s0] = 1;
    const std::uint32_t start = next[s0].first;
    std::vector<std::uint32_t> loop{start};
    std::uint32_t at = next[s0].second;
    while (at != start) {
      loop.push_back(at);
      const std::size_t e = first_from(at);
      if (e == std::string::npos) break;  // an open chain (non-manifold input): keep what we have
      used[e] = 1;
      at = next[e].second;
    }
    if (loop.size() >= 3) loops.push_back(std::move(loop));
  }
  return loops;
}

}  // namespace internal

void smooth_seam(StitchedMesh& m, int iterations, double weight) {
  if (iterations <= 0 || !(weight > 0)) return;
  const std::size_t n = m.points.size();
  std::vector<std::vector<std::uint32_t>> nbr(n);
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k)
      if (m.smoothable[t[k]]) {
        nbr[t[k]].push_back(t[(k + 1) % 3]);
        nbr[t[k]].push_back(t[(k + 2) % 3]);
      }
  for (auto& l : nbr) std::sort(l.begin(), l.end()), l.erase(std::unique(l.begin(), l.end()), l.end());
  for (int it = 0; it < iterations; ++it) {
    std::vector<std::array<double, 3>> next = m.points;
    for (std::size_t v = 0; v < n; ++v) {
      if (!m.smoothable[v] || nbr[v].empty()) continue;
      std::array<double, 3> c{0, 0, 0};
      for (auto u : nbr[v])
        for (int k = 0; k < 3; ++k) c[k] += m.points[u][k];
      for (int k = 0; k < 3; ++k) next[v][k] = (1 - weight) * m.points[v][k] + weight * c[k] / nbr[v].size();
    }
    m.points.swap(next);
  }
}

StitchedMesh stitch(const ClippedPart& a, const ClippedPart& b, const StitchOptions& opt,
                    const std::vector<std::uint8_t>& fixed) {
  StitchedMesh out;
  const std::uint32_t off = static_cast<std::uint32_t>(a.points.size());
  out.points = a.points;
  out.points.insert(out.points.end(), b.points.begin(), b.points.end());
  for (std::size_t t = 0; t < a.triangles.size(); ++t) {
    out.triangles.push_back(a.triangles[t]);
    out.origin.push_back(FaceOrigin::a);
  }
  for (std::size_t t = 0; t < b.triangles.size(); ++t) {
    const auto& x = b.triangles[t];
    out.triangles.push_back({x[0] + off, x[1] + off, x[2] + off});
    out.origin.push_back(FaceOrigin::b);
  }
  const auto& P = out.points;
  auto d2 = [&](std::uint32_t i, std::uint32_t j) {
    const double x = P[i][0] - P[j][0], y = P[i][1] - P[j][1], z = P[i][2] - P[j][2];
    return x * x + y * y + z * z;
  };
  auto loops_a = internal::border_loops(a.triangles);
  auto loops_b = internal::border_loops(b.triangles);
  for (auto& l : loops_b)
    for (auto& v : l) v += off;
  // For the optimal zip: the third corner of the triangle on each loop edge.
  std::unordered_map<std::uint64_t, std::uint32_t> third_of;
  if (opt.optimal_zip) {
    for (const auto& l : loops_a)
      for (std::size_t k = 0; k < l.size(); ++k)
        third_of.emplace((std::uint64_t(l[k]) << 32) | l[(k + 1) % l.size()], std::numeric_limits<std::uint32_t>::max());
    for (const auto& l : loops_b)
      for (std::size_t k = 0; k < l.size(); ++k)
        third_of.emplace((std::uint64_t(l[k]) << 32) | l[(k + 1) % l.size()], std::numeric_limits<std::uint32_t>::max());
    for (const auto& t : out.triangles)
      for (int k = 0; k < 3; ++k)
        if (auto it = third_of.find((std::uint64_t(t[k]) << 32) | t[(k + 1) % 3]); it != third_of.end())
          it->second = t[(k + 2) % 3];
  }
  auto third = [&](std::uint32_t u, std::uint32_t v) {
    const auto it = third_of.find((std::uint64_t(u) << 32) | v);
    return it == third_of.end() ? std::numeric_limits<std::uint32_t>::max() : it->second;
  };
  // Mean distance from loop x's vertices to loop y (brute force: loops are short).
  auto mean_gap = [&](const std::vector<std::uint32_t>& x, const std::vector<std::uint32_t>& y) {
    double s = 0;
    for (auto i : x) {
      double best = std::numeric_limits<double>::infinity();
      for (auto j : y) best = std::min(best, d2(i, j));
      s += std::sqrt(best);
    }
    return s / static_cast<double>(x.size());
  };
  struct Candidate {
    double gap;
    std::size_t ia, ib;
  };
  std::vector<Candidate> cands;
  for (std::size_t i = 0; i < loops_a.size(); ++i)
    for (std::size_t j = 0; j < loops_b.size(); ++j) {
      const double g = std::max(mean_gap(loops_a[i], loops_b[j]), mean_gap(loops_b[j], loops_a[i]));
      if (g <= opt.pair_distance) cands.push_back({g, i, j});
    }
  std::sort(cands.begin(), cands.end(), [](const Candidate& x, const Candidate& y) {
    return x.gap != y.gap ? x.gap < y.gap : (x.ia != y.ia ? x.ia < y.ia : x.ib < y.ib);
  });
  std::vector<char> used_a(loops_a.size(), 0), used_b(loops_b.size(), 0);
  for (const auto& c : cands) {
    if (used_a[c.ia] || used_b[c.ib]) continue;
    used_a[c.ia] = used_b[c.ib] = 1;
    ++out.paired_loops;
    const auto& la = loops_a[c.ia];
    std::vector<std::uint32_t> lb(loops_b[c.ib].rbegin(), loops_b[c.ib].rend());  // against B's orientation
    std::size_t sa = 0, sb = 0;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < la.size(); ++i)
      for (std::size_t j = 0; j < lb.size(); ++j)
        if (const double d = d2(la[i], lb[j]); d < best) best = d, sa = i, sb = j;
    const std::size_t na = la.size(), nb = lb.size();
    auto A = [&](std::size_t i) { return la[(sa + i) % na]; };
    auto B = [&](std::size_t j) { return lb[(sb + j) % nb]; };
    if (opt.optimal_zip) {
      internal::zip_optimally(P, na, nb, A, B, third, opt.fold_weight, out);
      continue;
    }
    std::size_t i = 0, j = 0;
    while (i < na || j < nb) {
      const bool advance_a = j == nb || (i < na && d2(A(i + 1), B(j)) <= d2(A(i), B(j + 1)));
      if (advance_a) {
        out.triangles.push_back({A(i + 1), A(i), B(j)});
        ++i;
      } else {
        out.triangles.push_back({B(j), B(j + 1), A(i)});
        ++j;
      }
      out.origin.push_back(FaceOrigin::seam);
    }
  }
  // Pin-holes: short loops without a partner are closed by a fan (against the loop's edges).
  auto fill_small = [&](const std::vector<std::vector<std::uint32_t>>& loops, const std::vector<char>& used) {
    for (std::size_t i = 0; i < loops.size(); ++i) {
      if (used[i]) continue;
      const auto& l = loops[i];
      double perimeter = 0;
      for (std::size_t k = 0; k < l.size(); ++k) perimeter += std::sqrt(d2(l[k], l[(k + 1) % l.size()]));
      if (!(perimeter <= opt.fill_perimeter)) {
        ++out.unpaired_loops;
        continue;
      }
      for (std::size_t k = 1; k + 1 < l.size(); ++k) {
        out.triangles.push_back({l[0], l[k + 1], l[k]});
        out.origin.push_back(FaceOrigin::seam);
      }
      ++out.filled_loops;
    }
  };
  fill_small(loops_a, used_a);
  fill_small(loops_b, used_b);

  // Smoothing: vertices within smooth_distance of a cut vertex, fixed ones excepted.
  const std::size_t n = out.points.size();
  out.smoothable.assign(n, 0);
  std::vector<KdTree::Point> seam;
  for (std::size_t v = 0; v < a.points.size(); ++v)
    if (a.on_cut[v]) seam.push_back(a.points[v]);
  for (std::size_t v = 0; v < b.points.size(); ++v)
    if (b.on_cut[v]) seam.push_back(b.points[v]);
  if (!seam.empty()) {
    const KdTree tree(seam, false);
    const double r2 = opt.smooth_distance * opt.smooth_distance;
    for (std::size_t v = 0; v < n; ++v) {
      double dd = 0;
      out.smoothable[v] = tree.nearest(out.points[v], r2, dd) != KdTree::none;
    }
    for (std::size_t t = 0; t < fixed.size() && t < out.triangles.size(); ++t)
      if (fixed[t])
        for (auto v : out.triangles[t]) out.smoothable[v] = 0;
  }
  smooth_seam(out, opt.smooth_iterations, opt.smooth_weight);
  return out;
}

}  // namespace graft
