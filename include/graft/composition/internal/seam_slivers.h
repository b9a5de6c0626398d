// SPDX-License-Identifier: GPL-3.0-or-later
// Seam triangles of no area taken out of a joined soup (internal to composition).
#pragma once

#include <graft/composition/stitch.h>
#include <graft/core/internal/vec3.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace graft::internal {

// Where the two models' surfaces coincide at the cut (two deformations of one model, a model
// composed with a copy of itself), A's and B's cut curves run on top of each other and the
// seam between them is a row of triangles of no area: a corner lying on the opposite edge (a
// cap). Such a triangle lies in the plane of its neighbours and crosses them. Each one whose
// height (twice its area over its longest edge) is at most `tolerance` is taken out by
// flipping its longest edge q-r: with the triangle q-r-p and the neighbour r-q-s beyond it,
// the two become q-s-p and s-r-p, which together are the neighbour split at p (p lies on q-r),
// so both take the neighbour's origin and `fixed` flag; the surface does not change shape.
// A flip is left out when s-p is an edge of the soup already (it would not be manifold), when
// p is within `tolerance` of q or r, or when no triangle lies beyond q-r. A new triangle that
// is itself of no area (the neighbour was a sliver too) is taken in turn, at most a few rounds
// per triangle. The number of triangles does not change; closedness, orientation and the
// pieces do not either. Requires an oriented manifold soup (each directed edge in one
// triangle); returns the flips made. O(T) plus O(1) per flip.
inline std::size_t remove_seam_slivers(StitchedMesh& s, std::vector<std::uint8_t>& fixed, double tolerance) {
  using Tri = std::array<std::uint32_t, 3>;
  auto key = [](std::uint32_t u, std::uint32_t v) { return (std::uint64_t(u) << 32) | v; };
  const auto& P = s.points;
  // The longest edge (its first corner's place k in the triangle) of a sliver, or -1.
  auto sliver_edge = [&](const Tri& t) {
    double len[3];
    for (int k = 0; k < 3; ++k) len[k] = norm3(sub3(P[t[(k + 1) % 3]], P[t[k]]));
    const int k = static_cast<int>(std::max_element(len, len + 3) - len);
    if (!(len[k] > 0)) return -1;
    const double area2 = norm3(cross3(sub3(P[t[1]], P[t[0]]), sub3(P[t[2]], P[t[0]])));
    if (area2 / len[k] > tolerance) return -1;
    if (std::min({len[0], len[1], len[2]}) <= tolerance) return -1;  // a needle: not a cap
    return k;
  };
  std::vector<std::uint32_t> queue;
  for (std::uint32_t t = 0; t < s.triangles.size(); ++t)
    if (s.origin[t] == FaceOrigin::seam && sliver_edge(s.triangles[t]) >= 0) queue.push_back(t);
  if (queue.empty()) return 0;
  std::unordered_map<std::uint64_t, std::uint32_t> tri_of;  // directed edge -> its triangle
  tri_of.reserve(3 * s.triangles.size());
  for (std::uint32_t t = 0; t < s.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (!tri_of.emplace(key(s.triangles[t][k], s.triangles[t][(k + 1) % 3]), t).second) return 0;
  std::size_t flips = 0;
  const std::size_t max_steps = 4 * queue.size() + 16;
  for (std::size_t step = 0; step < queue.size() && step < max_steps; ++step) {
    const std::uint32_t t = queue[step];
    const Tri tr = s.triangles[t];
    const int k = sliver_edge(tr);
    if (k < 0) continue;
    const std::uint32_t q = tr[k], r = tr[(k + 1) % 3], p = tr[(k + 2) % 3];
    const auto beyond = tri_of.find(key(r, q));
    if (beyond == tri_of.end()) continue;
    const std::uint32_t n = beyond->second;
    const Tri& tn = s.triangles[n];
    std::uint32_t x = tn[0];
    for (auto v : tn)
      if (v != q && v != r) x = v;
    if (x == p || tri_of.count(key(x, p)) || tri_of.count(key(p, x))) continue;
    for (auto e : {key(q, r), key(r, p), key(p, q), key(r, q), key(q, x), key(x, r)}) tri_of.erase(e);
    s.triangles[t] = {q, x, p};
    s.triangles[n] = {x, r, p};
    s.origin[t] = s.origin[n];
    if (t < fixed.size() && n < fixed.size()) fixed[t] = fixed[n];
    for (std::uint32_t m : {t, n})
      for (int j = 0; j < 3; ++j) tri_of[key(s.triangles[m][j], s.triangles[m][(j + 1) % 3])] = m;
    ++flips;
    for (std::uint32_t m : {t, n})
      if (sliver_edge(s.triangles[m]) >= 0) queue.push_back(m);
  }
  return flips;
}

}  // namespace graft::internal
