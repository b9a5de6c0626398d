// SPDX-License-Identifier: GPL-3.0-or-later
// Stroke cutting stage 2b, "loop completion": a path of faces from the stroke's last face back
// to its first, round the surface (SnapPaste §7's Dijkstra with its ID and ND terms), or the
// shortest such path inside a corridor. Internal; included by stroke_cut_impl.h.
#pragma once

#include <graft/core/internal/stamped_array.h>
#include <graft/cutting/internal/cut_graph.h>
#include <graft/cutting/internal/stroke_banks.h>

#include <algorithm>
#include <functional>
#include <limits>
#include <queue>
#include <vector>

namespace graft {
namespace internal {
namespace cutting {

/// The terms of the paper's step cost that depend on the stroke alone: its faces' normal cone
/// (axis and the cosine of its opening angle) and up to 16 of its faces, evenly spread, that
/// stand for S in the ID term.
struct LoopTerms {
  V3 axis{0, 0, 0};
  double cos_alpha = 1;
  std::vector<std::uint32_t> probe;
  std::size_t stroke_faces = 0;
  double inverse_distance_weight = 10, normal_weight = 1;
};

inline LoopTerms loop_terms(const CutGraph& g, const std::vector<std::uint32_t>& S, double id_weight,
                            double nd_weight) {
  LoopTerms t;
  for (auto f : S)
    for (int k = 0; k < 3; ++k) t.axis[k] += g.normal[f][k];
  const double l = norm3(t.axis);
  if (l > 0)
    for (auto& c : t.axis) c /= l;
  for (auto f : S) t.cos_alpha = std::min(t.cos_alpha, dot3(g.normal[f], t.axis));
  const std::size_t n = std::min<std::size_t>(16, S.size());
  for (std::size_t i = 0; i < n; ++i) t.probe.push_back(S[i * S.size() / n]);
  t.stroke_faces = S.size();
  t.inverse_distance_weight = id_weight, t.normal_weight = nd_weight;
  return t;
}

/// Scratch memory of complete_loop (reused between strokes). `term` caches each face's ID + ND
/// for one stroke: clear it (clear_terms) when the stroke changes.
struct LoopScratch {
  StampedArray<double> cost, term;
  StampedArray<std::uint32_t> from;
  StampedArray<signed char> mark;  // 1: blocked, 0: open, whatever the corridor says
  void clear_terms(std::size_t nf) { term.prepare(nf, -1.0); }
};

/// The loop of faces in order round it: S, then the path from the face after S's last back to
/// the face before S's first. Without a corridor, Dijkstra from S's last face to its first with the step cost
/// (centroid -> edge midpoint -> centroid) / h + ID + ND of the face stepped on (h: the mean
/// edge; ID: the sum over S of h / distance, estimated from the probes; ND in [0, 1], 1 facing
/// the stroke's way), so that the loop goes round the far side; with a corridor, the shortest
/// path inside it (the way round is given). Only over faces the banks reached and S's own;
/// never through S's middle faces or beside S's middle
/// (it must go round, not back beside the stroke; the end faces' own neighbours stay open),
/// nor from S's last face straight to the face before it. Empty when S's ends cannot be joined.
/// Complexity: O(V log V) for the V faces, among the banks', cheaper to reach than the loop's
/// end (stopped when it closes); memory touched O(V).
inline std::vector<std::uint32_t> complete_loop(const CutGraph& g, const std::vector<std::uint32_t>& S,
                                                const LoopTerms& t, const StrokeBanks& banks,
                                                const Corridor* corridor, LoopScratch& s) {
  const std::size_t nf = g.size();
  if (s.term.size() != nf) s.clear_terms(nf);
  s.cost.prepare(nf, std::numeric_limits<double>::infinity());
  s.from.prepare(nf, none);
  s.mark.prepare(nf, -1);
  for (std::size_t i = 1; i + 1 < S.size(); ++i) {
    s.mark.set(S[i], 1);
    if (i >= 2 && i + 2 < S.size())
      for (auto n : g.neighbour[S[i]])
        if (n != none) s.mark.set(n, 1);
  }
  s.mark.set(S.front(), 0), s.mark.set(S.back(), 0);
  // The ways out of S's ends stay open: on a fine mesh a run winds round vertices, and its end
  // faces' other neighbours are often beside its middle too.
  for (const std::uint32_t end : {S.front(), S.back()})
    for (auto n : g.neighbour[end])
      if (n != none && !banks.on_stroke[n]) s.mark.set(n, 0);
  // Only where the banks reached (as far round as the stroke's sides are told apart): a loop
  // beyond that would go round more than the part the stroke crosses, and the search stays
  // bounded by the banks' reach, not the mesh.
  auto blocked = [&](std::uint32_t f) {
    const signed char m = s.mark[f];
    if (m >= 0) return m == 1;
    if (banks.on_stroke[f]) return false;
    return banks.side[f] < 0 || (corridor && !corridor->in[f]);
  };
  const double h = g.mean_edge;
  const double id_scale = static_cast<double>(t.stroke_faces) / static_cast<double>(t.probe.size());
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  s.cost.set(S.back(), 0);
  heap.push({0.0, S.back()});
  while (!heap.empty()) {
    const auto [c, f] = heap.top();
    heap.pop();
    if (c > s.cost[f]) continue;
    if (f == S.front()) break;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t n = g.neighbour[f][k];
      if (n == none || blocked(n) || (f == S.back() && n == S[S.size() - 2])) continue;
      const double step =
          (norm3(sub3(g.edge_mid[f][k], g.centroid[f])) + norm3(sub3(g.centroid[n], g.edge_mid[f][k]))) / h;
      double extra = 0;
      if (!corridor) {
        double& id_nd = s.term.ref(n);
        if (id_nd < 0) {
          double id = 0;
          for (auto p : t.probe) id += h / std::max(h, norm3(sub3(g.centroid[p], g.centroid[n])));
          id *= id_scale;
          const double ng = dot3(g.normal[n], t.axis);
          const double nd = ng >= t.cos_alpha ? 1.0 : (ng + 1) / (t.cos_alpha + 1);
          id_nd = t.inverse_distance_weight * id + t.normal_weight * nd;
        }
        extra = id_nd;
      }
      const double nc = c + step + extra;
      if (nc < s.cost[n]) s.cost.set(n, nc), s.from.set(n, f), heap.push({nc, n});
    }
  }
  std::vector<std::uint32_t> loop;
  if (s.from[S.front()] == none) return loop;
  // The path back, from S's first face's predecessor to S's last: reversed, it follows S round.
  for (std::uint32_t f = s.from[S.front()]; f != S.back(); f = s.from[f]) loop.push_back(f);
  std::reverse(loop.begin(), loop.end());
  loop.insert(loop.begin(), S.begin(), S.end());
  return loop;
}

/// The loop's length along its faces' centroids (closed).
inline double loop_length(const CutGraph& g, const std::vector<std::uint32_t>& loop) {
  double len = 0;
  for (std::size_t i = 0; i < loop.size(); ++i)
    len += norm3(sub3(g.centroid[loop[i]], g.centroid[loop[(i + 1) % loop.size()]]));
  return len;
}

}  // namespace cutting
}  // namespace internal
}  // namespace graft
