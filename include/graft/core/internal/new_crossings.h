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
#include <CGAL/box_intersection_d.h>

#include <algorithm>
#include <array>
#include <cstdint>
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

// The number of intersecting face pairs of `m` that are new by the rule above. `source[f]` is
// the input face f came from (any small number; kUnknownSource for a face made anew) and
// `unchanged[f]` whether its corners are exactly those of a face of that input.
// `across_inputs` false leaves out pairs of unchanged faces of two inputs (cheaper, for a
// count that is repeated while only changed faces move).
// Cost: the changed faces, every face whose box meets one of theirs, and unchanged faces of
// different inputs whose boxes meet are tested with CGAL's self-intersection test (exact
// predicates); O(F log F) besides for the box intersections.
inline constexpr std::uint8_t kUnknownSource = 255;
inline std::size_t count_new_crossings(const SurfaceMesh& m, const std::vector<std::uint8_t>& source,
                                       const std::vector<char>& unchanged, bool across_inputs = true) {
  using Face = SurfaceMesh::Face_index;
  using Box = CGAL::Box_intersection_d::Box_with_handle_d<double, 3, std::size_t, CGAL::Box_intersection_d::ID_EXPLICIT>;
  std::vector<Box> changed, all, faces_boxes;
  std::map<std::uint8_t, std::vector<Box>> kept;  // unchanged faces by source
  std::map<std::uint8_t, CGAL::Bbox_3> kept_box;  // and the box of each group
  CGAL::Bbox_3 changed_box;                       // the box of the changed faces
  faces_boxes.reserve(m.number_of_faces());
  for (auto f : m.faces()) {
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
  std::vector<Face> faces;
  for (auto f : m.faces())
    if (candidate[f.idx()]) faces.push_back(f);
  std::vector<std::pair<Face, Face>> pairs;
  CGAL::Polygon_mesh_processing::self_intersections(faces, m, std::back_inserter(pairs));
  std::size_t fresh = 0;
  for (const auto& [f, g] : pairs) {
    const bool old = unchanged[f.idx()] && unchanged[g.idx()] && source[f.idx()] == source[g.idx()] &&
                     source[f.idx()] != kUnknownSource;
    fresh += !old;
  }
  return fresh;
}

}  // namespace graft::internal
