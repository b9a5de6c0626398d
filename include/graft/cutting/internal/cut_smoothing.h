// SPDX-License-Identifier: GPL-3.0-or-later
// Stroke cutting stage 5, "smoothing the cut": band faces that stick into the other side
// change sides, and vertices where the sides would meet twice are resolved so that both parts
// are manifold. Internal; included by stroke_cut_impl.h.
#pragma once

#include <graft/core/internal/stamped_array.h>
#include <graft/cutting/internal/cut_graph.h>
#include <graft/cutting/internal/fuzzy_band.h>

#include <algorithm>
#include <vector>

namespace graft {
namespace internal {
namespace cutting {

/// The side of every face: the band's from `label` (written for each band face), the others'
/// from the band's pieces.
struct Sides {
  const FuzzyBand* band = nullptr;
  StampedArray<signed char> label;
  int operator()(std::uint32_t f) const { return band->in_band(f) ? label[f] : band->side_of(f); }
};

/// Sides of the band's faces from its cut (BandCut::side, by band index).
inline void label_band(const CutGraph& g, const FuzzyBand& band, const std::vector<int>& band_side, Sides& s) {
  s.band = &band;
  s.label.prepare(g.size(), 0);
  for (std::size_t i = 0; i < band.faces.size(); ++i) s.label.set(band.faces[i], static_cast<signed char>(band_side[i]));
}

/// Up to `passes` times: every band face with two or three neighbours on the other side
/// changes sides (all at once). Then, up to 16 rounds, every band vertex where the sides meet
/// more than once round it (more than two changes round an inner vertex, more than one round a
/// border vertex) has the smaller side's faces round it moved over (the other side's when the
/// smaller has faces outside the band), so that each part is manifold there.
/// Complexity: O(passes x band) + O(16 x band vertices x their degree).
inline void smooth_cut(const CutGraph& g, const SurfaceMesh& m, int passes, Sides& s) {
  const FuzzyBand& band = *s.band;
  for (int pass = 0; pass < passes; ++pass) {
    std::vector<std::uint32_t> flip;
    for (auto f : band.faces) {
      int other = 0;
      for (auto o : g.neighbour[f]) other += o != none && s(o) != s(f);
      if (other >= 2) flip.push_back(f);
    }
    if (flip.empty()) break;
    for (auto f : flip) s.label.set(f, static_cast<signed char>(1 - s.label[f]));
  }
  std::vector<SurfaceMesh::Vertex_index> band_vertices;  // only they can be pinched
  for (auto f : band.faces)
    for (auto v : CGAL::vertices_around_face(m.halfedge(SurfaceMesh::Face_index(f)), m)) band_vertices.push_back(v);
  std::sort(band_vertices.begin(), band_vertices.end());
  band_vertices.erase(std::unique(band_vertices.begin(), band_vertices.end()), band_vertices.end());
  std::vector<std::uint32_t> fan;
  for (int round = 0; round < 16; ++round) {
    bool changed = false;
    for (auto v : band_vertices) {
      fan.clear();
      for (auto f : CGAL::faces_around_target(m.halfedge(v), m))
        fan.push_back(f == SurfaceMesh::null_face() ? none : static_cast<std::uint32_t>(f.idx()));
      int changes = 0, count[2] = {0, 0};
      for (std::size_t i = 0; i < fan.size(); ++i) {
        const std::uint32_t a = fan[i], b = fan[(i + 1) % fan.size()];
        if (a != none) ++count[s(a)];
        if (a != none && b != none && s(a) != s(b)) ++changes;
      }
      const bool open_fan = std::find(fan.begin(), fan.end(), none) != fan.end();
      if (changes <= (open_fan ? 1 : 2)) continue;
      int minority = count[0] < count[1] ? 0 : 1;
      bool movable = true;
      for (auto f : fan)
        if (f != none && s(f) == minority && !band.in_band(f)) movable = false;
      if (!movable) minority = 1 - minority;
      for (auto f : fan)
        if (f != none && s(f) == minority && band.in_band(f))
          s.label.set(f, static_cast<signed char>(1 - minority)), changed = true;
    }
    if (!changed) break;
  }
}

/// The cut's length: the edges between faces of different sides (only band faces can differ
/// from a neighbour).
inline double cut_length(const CutGraph& g, const Sides& s) {
  double len = 0;
  for (auto f : s.band->faces)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t o = g.neighbour[f][k];
      if (o != none && s(o) != s(f) && (!s.band->in_band(o) || o > f)) len += g.edge_length[f][k];
    }
  return len;
}

}  // namespace cutting
}  // namespace internal
}  // namespace graft
