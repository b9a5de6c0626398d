// SPDX-License-Identifier: GPL-3.0-or-later
// Stroke cutting stage 3, "the fuzzy band and the two sides": the loop widened by rings of
// faces; the rest of the surface in the connected pieces the band leaves, each given to the
// side of the stroke whose bank most of it joined. Internal; included by stroke_cut_impl.h.
#pragma once

#include <graft/core/internal/stamped_array.h>
#include <graft/core/internal/union_find.h>
#include <graft/cutting/internal/cut_graph.h>
#include <graft/cutting/internal/stroke_banks.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace graft {
namespace internal {
namespace cutting {

/// The band and the sides. Only the pieces that end are listed face by face; the one piece
/// left growing when all others ended (the larger side, usually most of the mesh) is `rest`:
/// every face not in the band nor in a listed piece belongs to it. So the work follows the
/// band and the smaller side, not the mesh. Other components of the mesh, which the band does
/// not touch, go with the rest (side 0 when every piece ended and there is no rest).
struct FuzzyBand {
  std::vector<std::uint32_t> faces;  ///< the band, loop first, ring by ring
  StampedArray<int> ring;            ///< per face: its ring (0: the loop), -1 outside the band
  StampedArray<std::uint32_t> piece;  ///< per listed face outside the band: its piece (a union-find id)
  UnionFind sets{0};                  ///< over piece ids; after make_band each id points at its root
  std::vector<int> piece_side;        ///< per root id: 0 or 1
  std::uint32_t rest = none;          ///< the root of the piece not listed face by face, if any
  int rest_side = 0;
  std::size_t pieces = 0;             ///< how many pieces the band leaves
  int width = 0;                      ///< the width used

  std::uint32_t root(std::uint32_t x) const {
    while (sets.parent[x] != x) x = sets.parent[x];
    return x;
  }
  bool in_band(std::uint32_t f) const { return ring[f] >= 0; }
  /// The side of a face outside the band.
  int side_of(std::uint32_t f) const {
    const std::uint32_t p = piece[f];
    return p == none ? rest_side : piece_side[p];  // piece_side holds every id's root's side
  }
};

/// Widens `loop` by `width` rings (the paper's fuzzy band; breadth first across edges) and
/// finds the pieces of the surface outside it: a flood from the band's outer faces, each piece
/// growing in turn by a bounded number of faces, pieces merging where they meet, stopped once
/// at most one piece still grows. Then a band that leaves fewer than two pieces is narrowed
/// (down to one ring) until it leaves two. Each piece goes to the side of the bank most of its
/// faces joined, a face's say fading with its distance from the stroke (exp(-(d / L)^2), L the
/// stroke's length or two mean edges): near the stroke a bank says which side a face is on,
/// far round it says little; with `quiet_ends`, faces grown from the first or last 15% of the
/// stroke's `stroke_faces` faces (round its ends) have no say. Returns "" when both sides have a piece and the votes agree (at
/// least 60% of the weight on the side chosen), else why not (then the loop does not separate
/// the stroke's sides: it lies on a handle, or came back beside the stroke instead of going
/// round). Complexity: O(band + the pieces but the largest, times the number of pieces)
/// per width tried.
inline std::string make_band(const CutGraph& g, const std::vector<std::uint32_t>& loop, int width,
                             const StrokeBanks& banks, FuzzyBand& b, std::size_t stroke_faces,
                             bool quiet_ends = false) {
  const std::size_t nf = g.size();
  std::size_t pieces = 0;
  for (int w = width; w >= 1; --w) {
    b.width = w;
    b.ring.prepare(nf, -1);
    b.piece.prepare(nf, none);
    b.faces.clear();
    b.sets.parent.clear();
    b.rest = none;
    for (auto f : loop) b.ring.set(f, 0), b.faces.push_back(f);
    for (std::size_t i = 0; i < b.faces.size(); ++i) {
      const std::uint32_t f = b.faces[i];
      if (b.ring[f] >= w) continue;
      for (auto n : g.neighbour[f])
        if (n != none && b.ring[n] < 0) b.ring.set(n, b.ring[f] + 1), b.faces.push_back(n);
    }
    // The flood: every outside face beside the band starts a piece; pieces take turns.
    struct Front {
      std::vector<std::uint32_t> queue;
      std::size_t head = 0;
      bool done() const { return head == queue.size(); }
    };
    std::vector<Front> front;
    auto find = [&](std::uint32_t x) { return b.sets.find(x); };
    for (auto f : b.faces)
      for (auto n : g.neighbour[f])
        if (n != none && b.ring[n] < 0 && b.piece[n] == none) {
          const auto id = static_cast<std::uint32_t>(b.sets.parent.size());
          b.sets.parent.push_back(id);
          b.piece.set(n, id);
          front.push_back({{n}, 0});
        }
    constexpr std::size_t turn = 64;  // faces a piece grows by in its turn
    std::vector<std::uint32_t> live;  // roots still growing
    for (std::uint32_t i = 0; i < front.size(); ++i) live.push_back(i);
    while (live.size() > 1) {
      for (std::size_t li = 0; li < live.size(); ++li) {
        std::uint32_t r = find(live[li]);
        if (r != live[li]) continue;  // merged into another this round
        for (std::size_t step = 0; step < turn && !front[r].done(); ++step) {
          const std::uint32_t x = front[r].queue[front[r].head++];
          for (auto n : g.neighbour[x]) {
            if (n == none || b.ring[n] >= 0) continue;
            const std::uint32_t p = b.piece[n];
            if (p == none) {
              b.piece.set(n, r), front[r].queue.push_back(n);
              continue;
            }
            const std::uint32_t q = find(p);
            if (q == r) continue;
            // Two pieces meet: the one with more front left keeps growing with both fronts (the
            // smaller front is the one copied; ties to the lower id).
            const std::size_t lq = front[q].queue.size() - front[q].head, lr = front[r].queue.size() - front[r].head;
            const std::uint32_t keep = lq > lr || (lq == lr && q < r) ? q : r, gone = keep == q ? r : q;
            b.sets.parent[gone] = keep;
            auto& kf = front[keep];
            auto& gf = front[gone];
            kf.queue.insert(kf.queue.end(), gf.queue.begin() + static_cast<std::ptrdiff_t>(gf.head), gf.queue.end());
            gf.queue.clear(), gf.head = 0;
            r = keep;
          }
        }
      }
      std::vector<std::uint32_t> next;
      for (auto l : live) {
        const std::uint32_t r = find(l);
        if (r == l && !front[r].done()) next.push_back(r);
      }
      // Pieces that ended stay pieces; a merged one is counted through its root.
      live.swap(next);
      if (live.size() <= 1) break;
    }
    // Compress the union-find so that root() is one step, and count the roots.
    pieces = 0;
    for (std::uint32_t i = 0; i < b.sets.parent.size(); ++i) {
      b.sets.parent[i] = find(i);
      pieces += b.sets.parent[i] == i;
    }
    if (live.size() == 1) b.rest = live.front();
    if (pieces >= 2) break;
  }
  b.pieces = pieces;
  if (pieces < 2)
    return "the completed loop (" + std::to_string(loop.size()) + " faces) does not cut the surface in two";
  // The votes, from the faces the banks reached outside the band.
  const double vote_scale = std::max(banks.stroke_length, 2 * g.mean_edge);
  const std::vector<std::uint32_t>& parent = b.sets.parent;
  std::vector<double> vote(parent.size(), 0.0), labelled(parent.size(), 0.0);
  // With `quiet_ends`, faces that grew from the stroke's end faces do not vote: round the
  // stroke's ends the banks meet wherever their fronts happen to, not where a loop along the
  // stroke's plane passes. (A loop that came back beside the stroke is told by those faces:
  // for the other ways they vote.)
  const std::size_t ends = quiet_ends ? stroke_faces * 15 / 100 : 0;
  for (auto f : banks.reached) {
    if (b.in_band(f)) continue;
    const std::uint32_t o = banks.origin[f];
    if (o < ends || o + ends >= stroke_faces) continue;
    const double x = banks.distance[f] / vote_scale, wgt = std::exp(-x * x);
    const std::uint32_t p = b.piece[f];
    const std::uint32_t r = p == none ? b.rest : b.root(p);
    if (r == none) continue;  // a face of another component, reached round no band
    vote[r] += banks.side[f] == 0 ? wgt : -wgt, labelled[r] += wgt;
  }
  b.piece_side.assign(parent.size(), 0);
  bool sides[2] = {false, false};
  double agree = 0, total = 0;
  for (std::uint32_t i = 0; i < parent.size(); ++i) {
    if (parent[i] != i) continue;
    b.piece_side[i] = vote[i] >= 0 ? 0 : 1, sides[b.piece_side[i]] = true;
    agree += std::abs(vote[i]), total += labelled[i];
  }
  b.rest_side = b.rest != none ? b.piece_side[b.rest] : 0;
  for (std::uint32_t i = 0; i < parent.size(); ++i) b.piece_side[i] = b.piece_side[parent[i]];
  if (!sides[0] || !sides[1] || agree < 0.6 * total)
    return "the completed loop does not separate the two sides of the stroke";
  return "";
}

}  // namespace cutting
}  // namespace internal
}  // namespace graft
