// SPDX-License-Identifier: GPL-3.0-or-later
// Snapping stage "loops and their pairing": which border loop of part A faces which of part B
// (internal; included by snap_pipeline_impl.h). The driver (snap_once) then grows a snapping
// region round each paired loop, on both parts.
#pragma once

#include <graft/snapping/snap_impl.h>

#include <algorithm>
#include <vector>

namespace graft {
namespace internal {
namespace snapping {

/// Which border loops of A and B face each other: pair k joins loop_a[k] of A with loop_b[k]
/// of B (indices into Part::loops).
struct Plan {
  std::vector<int> loop_a, loop_b;  // per pair
};

/// Pairs the loops greedily by their mean distance (loop_to_loop both ways, averaged: each
/// loop's vertices' distance to the other loop's nearest vertex), cheapest first, each loop at
/// most once; a pair is a candidate only when that distance is at most opt.pair_distance times
/// the larger loop's radius. With
/// opt.loop_a and opt.loop_b both given, that one pair. A loop without a partner is in no pair
/// (it stays a border). Ties go to the lower loop indices: deterministic.
/// Complexity: for the pairs whose centres are near enough, O(|loop a| |loop b|) each (at most
/// 256 x 256 vertices, loop_to_loop's sampling).
inline Plan pair_loops(const Part& a, const Part& b, const SnapOptions& opt) {
  Plan plan;
  if (opt.loop_a >= 0 && opt.loop_b >= 0) {
    plan.loop_a.push_back(opt.loop_a), plan.loop_b.push_back(opt.loop_b);
    return plan;
  }
  struct Cand {
    double cost;
    int i, j;
  };
  std::vector<Cand> cands;
  for (int i = 0; i < static_cast<int>(a.loops.size()); ++i)
    for (int j = 0; j < static_cast<int>(b.loops.size()); ++j) {
      // Loops far apart compared with their sizes cannot face each other: skip the costly part.
      const double reach = opt.pair_distance * std::max(a.loop_radius[i], b.loop_radius[j]);
      if (dist(a.loop_centre[i], b.loop_centre[j]) > reach + a.loop_radius[i] + b.loop_radius[j]) continue;
      const double c = 0.5 * (loop_to_loop(a, a.loops[i], b, b.loops[j]) + loop_to_loop(b, b.loops[j], a, a.loops[i]));
      if (c <= reach) cands.push_back({c, i, j});
    }
  std::sort(cands.begin(), cands.end(), [](const Cand& x, const Cand& y) {
    return x.cost != y.cost ? x.cost < y.cost : (x.i != y.i ? x.i < y.i : x.j < y.j);
  });
  std::vector<char> used_a(a.loops.size(), 0), used_b(b.loops.size(), 0);
  for (const auto& c : cands) {
    if (used_a[c.i] || used_b[c.j]) continue;
    used_a[c.i] = used_b[c.j] = 1;
    plan.loop_a.push_back(c.i), plan.loop_b.push_back(c.j);
  }
  return plan;
}

}  // namespace snapping
}  // namespace internal
}  // namespace graft
