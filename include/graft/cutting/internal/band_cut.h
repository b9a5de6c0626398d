// SPDX-License-Identifier: GPL-3.0-or-later
// Stroke cutting stage 4, "the band's min cut": where in the fuzzy band the parts separate,
// by a minimum cut of the band's face graph that favours concave creases. Internal; included
// by stroke_cut_impl.h.
#pragma once

#include <graft/core/internal/graph_cut.h>
#include <graft/core/internal/stamped_array.h>
#include <graft/cutting/internal/cut_graph.h>
#include <graft/cutting/internal/fuzzy_band.h>

#include <algorithm>
#include <vector>

namespace graft {
namespace internal {
namespace cutting {

/// Per band face (by its index in FuzzyBand::faces) its side; the cut's length (the band's
/// edges between the sides, and between a band face and the outside on the other side).
struct BandCut {
  std::vector<int> side;
  double length = 0;
  double shortest = 0;       ///< the shortest cut's length (0 when not made)
  bool crease_kept = false;  ///< the crease-following cut was kept (else the shortest)
};

/// Concavity of the edge k of face f: 1 - cos of the angle between the face normals; a tenth
/// of that for a convex edge.
inline double concavity(const CutGraph& g, std::uint32_t f, int k) {
  const std::uint32_t n = g.neighbour[f][k];
  const double a = 1 - std::clamp(dot3(g.normal[f], g.normal[n]), -1.0, 1.0);
  const bool concave = dot3(sub3(g.centroid[n], g.centroid[f]), g.normal[f]) > 0;
  return concave ? a : 0.1 * a;
}

/// Boost's Boykov-Kolmogorov min cut of the band's face graph: a band face is tied to the side
/// of each outside neighbour with that edge's capacity, and to its band neighbours; an edge's
/// capacity is its length / h / (1 + crease_weight x max(0, concavity / band mean - 3)), so
/// that only edges well above the band's typical bend count as creases. That cut is kept when
/// at most (1 + crease_detour) times the shortest cut in the band (crease_weight 0), which is
/// made otherwise (a crease is followed where it costs little length, not round a detour).
/// Complexity: the max flow on the band (a few passes over it in practice); memory O(band).
inline BandCut cut_band(const CutGraph& g, const FuzzyBand& band, double crease_weight, double crease_detour,
                        StampedArray<std::uint32_t>& node) {
  const auto& faces = band.faces;
  const std::size_t nb = faces.size();
  node.prepare(g.size(), none);
  for (std::uint32_t i = 0; i < nb; ++i) node.set(faces[i], i);
  double mean_conc = 0;
  std::size_t band_edges = 0;
  for (auto f : faces)
    for (int k = 0; k < 3; ++k)
      if (g.neighbour[f][k] != none) mean_conc += concavity(g, f, k), ++band_edges;
  mean_conc = band_edges ? std::max(mean_conc / static_cast<double>(band_edges), 1e-12) : 1.0;
  std::vector<std::array<double, 3>> crease(nb, {0.0, 0.0, 0.0});
  bool creased = false;
  for (std::size_t i = 0; i < nb; ++i)
    for (int k = 0; k < 3; ++k)
      if (g.neighbour[faces[i]][k] != none) {
        crease[i][k] = std::max(0.0, concavity(g, faces[i], k) / mean_conc - 3.0);
        creased = creased || crease[i][k] > 0;
      }
  GraphCut cut(nb);
  struct Link {
    std::size_t edge;
    std::uint32_t i;
    int k;
  };
  std::vector<Link> links;
  for (std::uint32_t i = 0; i < nb; ++i)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t o = g.neighbour[faces[i]][k];
      if (o != none && node[o] != none && node[o] > i) links.push_back({cut.add_edge(i, node[o]), i, k});
    }
  const double h = g.mean_edge;
  auto make = [&](double weight, std::vector<int>& side_of) {
    auto capacity = [&](std::uint32_t i, int k) { return g.edge_length[faces[i]][k] / h / (1.0 + weight * crease[i][k]); };
    for (const auto& l : links) cut.set_capacity(l.edge, capacity(l.i, l.k));
    for (std::uint32_t i = 0; i < nb; ++i) {
      double to_side[2] = {0, 0};
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t o = g.neighbour[faces[i]][k];
        if (o != none && node[o] == none) to_side[band.side_of(o)] += capacity(i, k);
      }
      cut.set_terminals(i, to_side[0], to_side[1]);
    }
    cut.solve();
    side_of.assign(nb, 0);
    for (std::uint32_t i = 0; i < nb; ++i) side_of[i] = cut.source_side(i) ? 0 : 1;
    double length = 0;
    for (std::uint32_t i = 0; i < nb; ++i)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t o = g.neighbour[faces[i]][k];
        if (o == none) continue;
        const int other = node[o] != none ? side_of[node[o]] : band.side_of(o);
        if (other != side_of[i] && (node[o] == none || node[o] > i)) length += g.edge_length[faces[i]][k];
      }
    return length;
  };
  BandCut r;
  r.length = make(crease_weight, r.side);
  r.crease_kept = true;
  if (crease_weight > 0 && creased) {
    std::vector<int> shortest_side;
    r.shortest = make(0.0, shortest_side);
    if (r.length > (1 + crease_detour) * r.shortest) {
      r.side.swap(shortest_side);
      r.length = r.shortest;
      r.crease_kept = false;
    }
  }
  return r;
}

}  // namespace cutting
}  // namespace internal
}  // namespace graft
