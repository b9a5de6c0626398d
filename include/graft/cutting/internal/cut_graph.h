// SPDX-License-Identifier: GPL-3.0-or-later
// Stroke cutting: the face graph every stage works on (internal; included by
// stroke_cut_impl.h). Built once per StrokeCutter; the stages only read it.
#pragma once

#include <graft/core/error.h>
#include <graft/core/internal/vec3.h>
#include <graft/core/types.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace graft {
namespace internal {
namespace cutting {

constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();

/// A triangle mesh's faces as a graph: face i is the i-th face of the mesh (dense indices),
/// with its three neighbours across its halfedges (none across a border), the lengths and
/// midpoints of those edges, its centroid and unit normal (zero for a degenerate face).
struct CutGraph {
  std::vector<std::array<std::uint32_t, 3>> neighbour;
  std::vector<std::array<double, 3>> edge_length;
  std::vector<std::array<V3, 3>> edge_mid;
  std::vector<V3> centroid, normal;
  double mean_edge = 0, diagonal = 0;

  std::size_t size() const { return neighbour.size(); }
  bool adjacent(std::uint32_t a, std::uint32_t b) const {
    return neighbour[a][0] == b || neighbour[a][1] == b || neighbour[a][2] == b;
  }
};

/// The graph of `m`, a triangle mesh without removed elements (face i is the face of index i).
/// Throws Error(invalid_mesh) when its edges have no length or a point is NaN. O(F).
inline CutGraph make_cut_graph(const SurfaceMesh& m) {
  CutGraph d;
  const std::size_t nf = m.number_of_faces();
  d.neighbour.assign(nf, {none, none, none});
  d.edge_length.resize(nf);
  d.edge_mid.resize(nf);
  d.centroid.resize(nf);
  d.normal.resize(nf);
  auto P = [&](SurfaceMesh::Vertex_index v) {
    const auto& p = m.point(v);
    return V3{p.x(), p.y(), p.z()};
  };
  double total = 0;
  std::size_t edges = 0;
  V3 lo = P(*m.vertices().begin()), hi = lo;
  for (auto v : m.vertices())
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], P(v)[k]), hi[k] = std::max(hi[k], P(v)[k]);
  d.diagonal = norm3(sub3(hi, lo));
  for (auto f : m.faces()) {
    const std::size_t i = f.idx();
    auto h = m.halfedge(f);
    V3 c{0, 0, 0};
    std::array<V3, 3> corner;
    for (int k = 0; k < 3; ++k, h = m.next(h)) {
      corner[k] = P(m.source(h));
      const V3 a = P(m.source(h)), b = P(m.target(h));
      d.edge_length[i][k] = norm3(sub3(b, a));
      d.edge_mid[i][k] = {0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])};
      total += d.edge_length[i][k], ++edges;
      const auto o = m.opposite(h);
      if (!m.is_border(o)) d.neighbour[i][k] = static_cast<std::uint32_t>(m.face(o).idx());
      for (int j = 0; j < 3; ++j) c[j] += a[j] / 3;
    }
    d.centroid[i] = c;
    const V3 n = cross3(sub3(corner[1], corner[0]), sub3(corner[2], corner[0]));
    const double l = norm3(n);
    d.normal[i] = l > 0 ? V3{n[0] / l, n[1] / l, n[2] / l} : V3{0, 0, 0};
  }
  d.mean_edge = total / static_cast<double>(edges);
  if (!(d.mean_edge > 0) || !std::isfinite(d.mean_edge))
    throw Error(ErrorCategory::invalid_mesh, "stroke cut: the mesh's edges have no length (or NaN points)");
  return d;
}

}  // namespace cutting
}  // namespace internal
}  // namespace graft
