// SPDX-License-Identifier: GPL-3.0-or-later
// The least-length strip between two loops (internal): stitch()'s optimal zip and the seam's
// strips between the cut curves (seam_strip.h) share it.
#pragma once

#include <graft/composition/stitch.h>
#include <graft/core/internal/vec3.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace graft::internal {

// The strip between two loops that zips them with the least total length of the edges
// across (dynamic programming over (i, j): A's first i edges and B's first j used; from the
// pair A(0), B(0)), each triangle paying more where it folds against the part's face beside
// it (fold_weight, StitchOptions). `A(i)`, `B(j)` for i in [0, na], j in [0, nb] (A(na) = A(0)); `third(u, v)` the third
// corner of the parts' triangle with the edge u -> v (or uint32 max). Appends the triangles to
// `out`, oriented as stitch() does.
template <class PointAt, class LoopA, class LoopB, class Third>
void zip_optimally(const PointAt& P, std::size_t na, std::size_t nb, const LoopA& A, const LoopB& B,
                   const Third& third, double fold_weight, StitchedMesh& out) {
  auto sub = [&](std::uint32_t x, std::uint32_t y) { return sub3(P[x], P[y]); };
  auto unit_normal = [&](std::uint32_t x, std::uint32_t y, std::uint32_t z) {
    std::array<double, 3> n = cross3(sub(y, x), sub(z, x));
    const double l = norm3(n);
    if (l > 0)
      for (auto& c : n) c /= l;
    return n;
  };
  // A triangle of the strip on the loop edge x -> y (the part's face on it has y -> x and
  // third corner w, normal nf) costs its edge across, more when it folds against that face
  // (their normals more than about 70 degrees apart): a strip that runs on along the surfaces
  // is preferred to one that doubles back under them. The faces' normals are found once per
  // loop edge (has[i] 0: no face, or no fold weight).
  constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> pa(na + 1), pb(nb + 1);
  for (std::size_t i = 0; i <= na; ++i) pa[i] = A(i);
  for (std::size_t j = 0; j <= nb; ++j) pb[j] = B(j);
  std::vector<std::array<double, 3>> nfa(na), nfb(nb);
  std::vector<char> has_a(na, 0), has_b(nb, 0);
  for (std::size_t i = 0; i < na && fold_weight != 0; ++i)
    if (const std::uint32_t w = third(pa[i], pa[i + 1]); w != none) nfa[i] = unit_normal(pa[i], pa[i + 1], w), has_a[i] = 1;
  for (std::size_t j = 0; j < nb && fold_weight != 0; ++j)
    if (const std::uint32_t w = third(pb[j + 1], pb[j]); w != none) nfb[j] = unit_normal(pb[j + 1], pb[j], w), has_b[j] = 1;
  auto cost_of = [&](std::uint32_t x, std::uint32_t y, std::uint32_t across, bool has, const std::array<double, 3>& nf,
                     double e) {
    if (!has) return e;
    const auto nt = unit_normal(x, y, across);
    const double dot = dot3(nt, nf);
    return e * (1 + fold_weight * std::max(0.0, 0.3 - dot));
  };
  const double inf = std::numeric_limits<double>::infinity();
  const std::size_t W = nb + 1;
  std::vector<double> cost((na + 1) * W, inf);
  std::vector<char> from_a((na + 1) * W, 0);
  cost[0] = 0;
  for (std::size_t i = 0; i <= na; ++i)
    for (std::size_t j = 0; j <= nb; ++j) {
      const double c = cost[i * W + j];
      if (!(c < inf)) continue;
      if (i < na) {  // triangle A(i+1), A(i), B(j)
        const double e = norm3(sub(pa[i + 1], pb[j]));
        const double k = c + cost_of(pa[i + 1], pa[i], pb[j], has_a[i], nfa[i], e);
        if (k < cost[(i + 1) * W + j]) cost[(i + 1) * W + j] = k, from_a[(i + 1) * W + j] = 1;
      }
      if (j < nb) {  // triangle B(j), B(j+1), A(i)
        const double e = norm3(sub(pa[i], pb[j + 1]));
        const double k = c + cost_of(pb[j], pb[j + 1], pa[i], has_b[j], nfb[j], e);
        if (k < cost[i * W + j + 1]) cost[i * W + j + 1] = k, from_a[i * W + j + 1] = 0;
      }
    }
  std::vector<std::array<std::uint32_t, 3>> tris;
  for (std::size_t i = na, j = nb; i > 0 || j > 0;) {
    if (from_a[i * W + j]) {
      tris.push_back({pa[i], pa[i - 1], pb[j]});
      --i;
    } else {
      tris.push_back({pb[j - 1], pb[j], pa[i]});
      --j;
    }
  }
  for (auto it = tris.rbegin(); it != tris.rend(); ++it) {
    out.triangles.push_back(*it);
    out.origin.push_back(FaceOrigin::seam);
  }
}
}  // namespace graft::internal
