// SPDX-License-Identifier: GPL-3.0-or-later
// Scenes of the composition tests: face selections by centroid and two crossing tori.
#pragma once

#include "../test_support.h"

#include <graft/core/types.h>

#include <CGAL/centroid.h>

#include <cstddef>
#include <vector>

namespace graft::test {

/// The indices (in face order) of the faces of `m` whose centroid satisfies pred(c).
template <class P>
std::vector<std::size_t> faces_where(const SurfaceMesh& m, P pred) {
  std::vector<std::size_t> out;
  for (auto f : m.faces()) {
    const auto h = m.halfedge(f);
    const auto c = CGAL::centroid(m.point(m.source(h)), m.point(m.target(h)), m.point(m.target(m.next(h))));
    if (pred(c)) out.push_back(f.idx());
  }
  return out;
}

/// Two tori of major radius 1 and minor 0.2 about z, nearly on each other (B moved by
/// (0.05, 0.02, 0), coarser): they cross all round. Keep selections at their ends along x.
struct Tori {
  SurfaceMesh a = to_mesh(torus_soup(1.0, 0.2, {0, 0, 0}, 48, 24));
  SurfaceMesh b = to_mesh(torus_soup(1.0, 0.2, {0.05, 0.02, 0}, 40, 20));
  std::vector<std::size_t> left_a() const { return faces_where(a, [](const Point_3& p) { return p.x() < -0.7; }); }
  std::vector<std::size_t> right_a() const { return faces_where(a, [](const Point_3& p) { return p.x() > 0.7; }); }
  std::vector<std::size_t> left_b() const { return faces_where(b, [](const Point_3& p) { return p.x() < -0.7; }); }
  std::vector<std::size_t> right_b() const { return faces_where(b, [](const Point_3& p) { return p.x() > 0.7; }); }
};

}  // namespace graft::test
