// SPDX-License-Identifier: GPL-3.0-or-later
// Crossings that a pipeline made: pairs of faces of an output that intersect, apart from the
// pairs an input already had. The one rule, used wherever an output is judged:
//   a pair is the input's own when both faces are unchanged copies of faces of the same input
//   (their three corners exactly as there); any other intersecting pair is new.
// Two unchanged faces of one input meet in the output exactly where they met in the input, so
// those pairs need no test; every other pair that can intersect has a changed face, or is a
// pair of faces of two inputs.
#pragma once

#include <graft/core/types.h>

#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Intersections_3/Segment_3_Triangle_3.h>
#include <CGAL/Intersections_3/Triangle_3_Triangle_3.h>
#include <CGAL/box_intersection_d.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <unordered_set>
#include <vector>

namespace graft::internal {

// The corners of each face of a mesh, as a set that answers "is this triangle one of them".
class FaceCorners {
 public:
  explicit FaceCorners(const SurfaceMesh& m) {
    set_.reserve(2 * m.number_of_faces());
    for (auto f : m.faces()) set_.insert(key(m, f));
  }
  bool contains(const SurfaceMesh& m, SurfaceMesh::Face_index f) const { return set_.count(key(m, f)) > 0; }

 private:
  using Key = std::array<double, 9>;
  struct Hash {
    std::size_t operator()(const Key& k) const noexcept {
      std::size_t h = 1469598103934665603ull;
      for (double d : k) h = (h ^ std::hash<double>()(d)) * 1099511628211ull;
      return h;
    }
  };
  static Key key(const SurfaceMesh& m, SurfaceMesh::Face_index f) {
    std::array<std::array<double, 3>, 3> c{};
    int i = 0;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) {
      if (i == 3) break;
      const auto& p = m.point(v);
      c[i++] = {p.x(), p.y(), p.z()};
    }
    std::sort(c.begin(), c.end());
    return {c[0][0], c[0][1], c[0][2], c[1][0], c[1][1], c[1][2], c[2][0], c[2][1], c[2][2]};
  }
  std::unordered_set<Key, Hash> set_;
};

// Whether two triangles of one soup cross, given as corner indices into `P` (points with
// [0..2] coordinates): apart from the corners they share (by index), do they have a point in
// common? As CGAL's self-intersection test decides it for two faces of a mesh, with exact
// predicates: no shared corner, the triangles meet; one (v), an edge opposite v in one meets
// the other triangle; two (an edge), the third corners lie in one plane with it, on one side;
// three, always. Triangles in one plane (flat parts, where CGAL's 3D tests evaluate exactly)
// are tested in their projection along the axis nearest their normal, which keeps the sides
// of every line in the plane apart.
template <class Points, class Tri>
bool triangles_cross(const Points& P, const Tri& t, const Tri& u) {
  for (int c = 0; c < 3; ++c) {  // boxes apart: no common point
    const double tl = std::min({P[t[0]][c], P[t[1]][c], P[t[2]][c]}), th = std::max({P[t[0]][c], P[t[1]][c], P[t[2]][c]});
    const double ul = std::min({P[u[0]][c], P[u[1]][c], P[u[2]][c]}), uh = std::max({P[u[0]][c], P[u[1]][c], P[u[2]][c]});
    if (th < ul || uh < tl) return false;
  }
  auto pt = [&](std::uint32_t i) { return Point_3(P[i][0], P[i][1], P[i][2]); };
  int shared = 0, ti = -1, ui = -1;  // ti, ui: the position of a shared corner in t and in u
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (t[i] == u[j]) ++shared, ti = i, ui = j;
  if (shared == 3) return true;
  const Point_3 T0 = pt(t[0]), T1 = pt(t[1]), T2 = pt(t[2]), U0 = pt(u[0]), U1 = pt(u[1]), U2 = pt(u[2]);
  const bool flat = CGAL::orientation(T0, T1, T2, U0) == CGAL::COPLANAR &&
                    CGAL::orientation(T0, T1, T2, U1) == CGAL::COPLANAR &&
                    CGAL::orientation(T0, T1, T2, U2) == CGAL::COPLANAR && !CGAL::collinear(T0, T1, T2) &&
                    !CGAL::collinear(U0, U1, U2);
  if (flat) {
    const Kernel::Vector_3 n = CGAL::cross_product(T1 - T0, T2 - T0);
    const double ax = std::abs(n.x()), ay = std::abs(n.y()), az = std::abs(n.z());
    const int drop = ax >= ay && ax >= az ? 0 : (ay >= az ? 1 : 2);
    auto q = [&](std::uint32_t i) {
      const auto& x = P[i];
      return drop == 0 ? Kernel::Point_2(x[1], x[2]) : drop == 1 ? Kernel::Point_2(x[2], x[0]) : Kernel::Point_2(x[0], x[1]);
    };
    using P2 = Kernel::Point_2;
    // Closed segments and triangles, by orientations only (CGAL's 2D triangle test constructs).
    auto segments_meet = [](const P2& a, const P2& b, const P2& c, const P2& d) {
      const int o1 = CGAL::orientation(a, b, c), o2 = CGAL::orientation(a, b, d), o3 = CGAL::orientation(c, d, a),
                o4 = CGAL::orientation(c, d, b);
      if (o1 * o2 < 0 && o3 * o4 < 0) return true;
      return (o1 == 0 && CGAL::collinear_are_ordered_along_line(a, c, b)) ||
             (o2 == 0 && CGAL::collinear_are_ordered_along_line(a, d, b)) ||
             (o3 == 0 && CGAL::collinear_are_ordered_along_line(c, a, d)) ||
             (o4 == 0 && CGAL::collinear_are_ordered_along_line(c, b, d));
    };
    auto inside = [](const P2& p, const std::array<P2, 3>& x) {  // in the closed triangle x
      const int o = CGAL::orientation(x[0], x[1], x[2]);
      for (int k = 0; k < 3; ++k)
        if (CGAL::orientation(x[k], x[(k + 1) % 3], p) == -o) return false;
      return true;
    };
    auto segment_meets = [&](const P2& a, const P2& b, const std::array<P2, 3>& x) {
      for (int k = 0; k < 3; ++k)
        if (segments_meet(a, b, x[k], x[(k + 1) % 3])) return true;
      return inside(a, x);
    };
    const std::array<P2, 3> T{q(t[0]), q(t[1]), q(t[2])}, U{q(u[0]), q(u[1]), q(u[2])};
    if (shared == 0) {
      for (int k = 0; k < 3; ++k)
        if (segment_meets(T[k], T[(k + 1) % 3], U)) return true;
      return inside(U[0], T);
    }
    if (shared == 1)
      return segment_meets(T[(ti + 1) % 3], T[(ti + 2) % 3], U) || segment_meets(U[(ui + 1) % 3], U[(ui + 2) % 3], T);
    // Two: the third corners on one side of the shared edge (p, q).
    std::uint32_t a = 0, b = 0;
    for (int i = 0; i < 3; ++i) {
      if (std::find(u.begin(), u.end(), t[i]) == u.end()) a = t[i];
      if (std::find(t.begin(), t.end(), u[i]) == t.end()) b = u[i];
    }
    std::uint32_t e[2] = {0, 0};
    for (int i = 0, k = 0; i < 3; ++i)
      if (t[i] != a) e[k++] = t[i];
    return CGAL::orientation(q(e[0]), q(e[1]), q(a)) == CGAL::orientation(q(e[0]), q(e[1]), q(b));
  }
  const Kernel::Triangle_3 T(T0, T1, T2), U(U0, U1, U2);
  if (shared == 0) return CGAL::do_intersect(T, U);
  if (shared == 1) {
    const Kernel::Segment_3 st(pt(t[(ti + 1) % 3]), pt(t[(ti + 2) % 3])), su(pt(u[(ui + 1) % 3]), pt(u[(ui + 2) % 3]));
    return CGAL::do_intersect(st, U) || CGAL::do_intersect(su, T);
  }
  return false;  // two shared corners, not in one plane: a hinge
}

// The number of intersecting face pairs of `m` that are new by the rule above. `source[f]` is
// the input face f came from (any small number; kUnknownSource for a face made anew) and
// `unchanged[f]` whether its corners are exactly those of a face of that input.
// `across_inputs` false leaves out pairs of unchanged faces of two inputs (cheaper, for a
// count that is repeated while only changed faces move). Faces from `verified_from` on are
// left out of every pair: the caller has tested them against every face already (by the same
// rule, e.g. rebuild_seam_strips() on the soup `m` was built from, vertex i being point i).
// Cost: the changed faces, every face whose box meets one of theirs, and unchanged faces of
// different inputs whose boxes meet are tested with CGAL's self-intersection test (exact
// predicates); O(F log F) besides for the box intersections.
inline constexpr std::uint8_t kUnknownSource = 255;
inline std::size_t count_new_crossings(const SurfaceMesh& m, const std::vector<std::uint8_t>& source,
                                       const std::vector<char>& unchanged, bool across_inputs = true,
                                       std::size_t verified_from = std::numeric_limits<std::size_t>::max()) {
  using Face = SurfaceMesh::Face_index;
  using Box = CGAL::Box_intersection_d::Box_with_handle_d<double, 3, std::size_t, CGAL::Box_intersection_d::ID_EXPLICIT>;
  std::vector<Box> changed, all, faces_boxes;
  std::map<std::uint8_t, std::vector<Box>> kept;  // unchanged faces by source
  std::map<std::uint8_t, CGAL::Bbox_3> kept_box;  // and the box of each group
  CGAL::Bbox_3 changed_box;                       // the box of the changed faces
  faces_boxes.reserve(m.number_of_faces());
  for (auto f : m.faces()) {
    if (f.idx() >= verified_from) continue;
    CGAL::Bbox_3 b;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) b += m.point(v).bbox();
    faces_boxes.emplace_back(b, f.idx());
    if (!unchanged[f.idx()])
      changed.emplace_back(b, f.idx()), changed_box += b;
    else
      kept[source[f.idx()]].emplace_back(b, f.idx()), kept_box[source[f.idx()]] += b;
  }
  // Only boxes that meet the other side's overall box can meet one of its boxes: the box
  // intersection (which sorts its inputs) runs on those.
  auto meeting = [](const std::vector<Box>& boxes, const CGAL::Bbox_3& region) {
    std::vector<Box> out;
    for (const auto& b : boxes)
      if (CGAL::do_overlap(b.bbox(), region)) out.push_back(b);
    return out;
  };
  if (!changed.empty()) all = meeting(faces_boxes, changed_box);
  std::vector<char> candidate(m.number_of_faces(), 0);
  for (const auto& b : changed) candidate[b.handle()] = 1;
  auto mark = [&](const Box& x, const Box& y) { candidate[x.handle()] = candidate[y.handle()] = 1; };
  if (!changed.empty())
    CGAL::box_intersection_d(changed.begin(), changed.end(), all.begin(), all.end(), mark, std::ptrdiff_t(10),
                             CGAL::Box_intersection_d::CLOSED, CGAL::Box_intersection_d::BIPARTITE);
  // Unchanged faces of two inputs can also meet away from every changed face (an input with
  // holes, or one that crosses itself, is not cleanly split in two by a seam).
  for (auto i = kept.begin(); across_inputs && i != kept.end(); ++i)
    for (auto j = std::next(i); j != kept.end(); ++j) {
      if (!CGAL::do_overlap(kept_box[i->first], kept_box[j->first])) continue;
      std::vector<Box> x = meeting(i->second, kept_box[j->first]), y = meeting(j->second, kept_box[i->first]);
      CGAL::box_intersection_d(x.begin(), x.end(), y.begin(), y.end(), mark, std::ptrdiff_t(10),
                               CGAL::Box_intersection_d::CLOSED, CGAL::Box_intersection_d::BIPARTITE);
    }
  // The candidates' crossing pairs, decided as CGAL's self_intersections() decides them (its
  // own face-pair test, exact predicates; a degenerate face is a pair with itself), except that
  // a pair the rule calls old is not tested: two unchanged faces of one input (most of the
  // pairs whose boxes meet are such neighbours). The tests run in parallel. (The face-pair test
  // is CGAL's internal do_faces_intersect, as in CGAL 5.5, the version the project builds on.)
  auto is_old = [&](Face f, Face g) {
    return unchanged[f.idx()] && unchanged[g.idx()] && source[f.idx()] == source[g.idx()] &&
           source[f.idx()] != kUnknownSource;
  };
  const auto vpm = get(CGAL::vertex_point, m);
  using FaceBox = CGAL::Box_intersection_d::Box_with_handle_d<double, 3, std::size_t, CGAL::Box_intersection_d::ID_EXPLICIT>;
  std::vector<FaceBox> boxes;
  std::size_t fresh = 0;
  for (auto f : m.faces()) {
    if (!candidate[f.idx()]) continue;
    const auto h = m.halfedge(f);
    const Point_3 &p = m.point(m.target(h)), &q = m.point(m.target(m.next(h))), &r = m.point(m.target(m.prev(h)));
    if (CGAL::collinear(p, q, r))
      fresh += !is_old(f, f);
    else
      boxes.emplace_back(p.bbox() + q.bbox() + r.bbox(), f.idx());
  }
  std::vector<std::pair<std::uint32_t, std::uint32_t>> to_test;
  CGAL::box_self_intersection_d(
      boxes.begin(), boxes.end(),
      [&](const FaceBox& x, const FaceBox& y) {
        const Face f(static_cast<SurfaceMesh::size_type>(x.handle())), g(static_cast<SurfaceMesh::size_type>(y.handle()));
        if (!is_old(f, g)) to_test.push_back({f.idx(), g.idx()});
      },
      std::ptrdiff_t(2000));
  const Kernel gt;
  const auto segment = gt.construct_segment_3_object();
  const auto triangle = gt.construct_triangle_3_object();
  const auto meet = gt.do_intersect_3_object();
  std::vector<std::size_t> counts((to_test.size() + 255) / 256, 0);
  tbb::parallel_for(std::size_t(0), counts.size(), [&](std::size_t block) {
    std::size_t n = 0;
    for (std::size_t i = 256 * block; i < std::min(to_test.size(), 256 * (block + 1)); ++i) {
      const auto h = m.halfedge(Face(to_test[i].first)), g = m.halfedge(Face(to_test[i].second));
      n += CGAL::Polygon_mesh_processing::internal::do_faces_intersect<Kernel>(h, g, m, vpm, segment, triangle, meet);
    }
    counts[block] = n;
  });
  for (std::size_t n : counts) fresh += n;
  return fresh;
}

}  // namespace graft::internal
