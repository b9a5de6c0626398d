// SPDX-License-Identifier: GPL-3.0-or-later
#include "test_support.h"

#include <graft/core/mesh_report.h>
#include <graft/core/selection.h>
#include <graft/core/transform_mesh.h>
#include <graft/io/read_mesh.h>

#include <algorithm>
#include <cmath>
#include <set>

using namespace graft;
using graft::test::expect_error;

namespace {

struct FaceGeom {
  std::array<Point_3, 3> p;
};
std::vector<FaceGeom> geometry(const SurfaceMesh& m) {
  std::vector<FaceGeom> g;
  for (auto f : m.faces()) {
    FaceGeom fg;
    int i = 0;
    for (auto v : vertices_around_face(m.halfedge(f), m)) fg.p[i++] = m.point(v);
    g.push_back(fg);
  }
  return g;
}
bool inside(const Point_3& p, const BoxSelection& b) {
  return p.x() >= b.min[0] && p.x() <= b.max[0] && p.y() >= b.min[1] && p.y() <= b.max[1] && p.z() >= b.min[2] &&
         p.z() <= b.max[2];
}

}  // namespace

TEST(Selection, BoxSelectsExactlyTheFacesThatMeetIt) {
  SurfaceMesh camel;
  read_mesh(test::sample("camel.off"), camel);
  const MeshReport r = inspect_mesh(camel);
  BoxSelection box;
  for (int i = 0; i < 3; ++i) {
    box.min[i] = r.bbox_min[i] + 0.3 * (r.bbox_max[i] - r.bbox_min[i]);
    box.max[i] = r.bbox_min[i] + 0.6 * (r.bbox_max[i] - r.bbox_min[i]);
  }
  box.min[2] = r.bbox_min[2] - 1;  // through the whole body
  box.max[2] = r.bbox_max[2] + 1;
  const auto sel = select_faces(camel, box);
  const std::set<std::size_t> in(sel.begin(), sel.end());
  EXPECT_TRUE(std::is_sorted(sel.begin(), sel.end()));
  const auto g = geometry(camel);
  std::size_t all_in = 0;
  for (std::size_t f = 0; f < g.size(); ++f) {
    const bool every = inside(g[f].p[0], box) && inside(g[f].p[1], box) && inside(g[f].p[2], box);
    CGAL::Bbox_3 fb = g[f].p[0].bbox() + g[f].p[1].bbox() + g[f].p[2].bbox();
    const bool near =
        CGAL::do_overlap(fb, CGAL::Bbox_3(box.min[0], box.min[1], box.min[2], box.max[0], box.max[1], box.max[2]));
    if (every) {
      ++all_in;
      EXPECT_TRUE(in.count(f)) << "face " << f << " lies inside the box";
    }
    if (!near) EXPECT_FALSE(in.count(f)) << "face " << f << " is away from the box";
  }
  EXPECT_GT(all_in, 1000u);
  EXPECT_LT(sel.size(), g.size());
}

TEST(Selection, SphereSelectsByDistanceToTheTriangle) {
  const SurfaceMesh cube = test::to_mesh(test::cube_soup());
  // A small ball at a corner touches the three triangles... of the faces meeting at (0,0,0).
  const auto corner = select_faces(cube, SphereSelection{{-0.01, -0.01, -0.01}, 0.02});
  const auto g = geometry(cube);
  for (std::size_t f : corner) {
    bool has_origin = false;
    for (const auto& p : g[f].p) has_origin |= (p == Point_3(0, 0, 0));
    EXPECT_TRUE(has_origin) << f;
  }
  EXPECT_GE(corner.size(), 3u);
  // A ball around the centre that reaches no face selects nothing: an error that says where the mesh is.
  expect_error(
      [&] {
        select_faces(cube, SphereSelection{{0.5, 0.5, 0.5}, 0.4}, {}, "the cube");
      },
      ErrorCategory::empty_selection, {"selects no face of the cube", "[0,0,0] - [1,1,1]"});
  const auto all = select_faces(cube, SphereSelection{{0.5, 0.5, 0.5}, 0.5});
  EXPECT_EQ(all.size(), 12u);
}

TEST(Selection, FaceListsAndParsing) {
  const SurfaceMesh cube = test::to_mesh(test::cube_soup());
  const auto dir = test::scratch_dir();
  test::write_text(dir / "faces.txt", "3 1\n1\t11  \n");
  const Selection s = parse_selection("faces:" + (dir / "faces.txt").string());
  EXPECT_EQ(select_faces(cube, s), (std::vector<std::size_t>{1, 3, 11}));
  test::write_text(dir / "big.txt", "12");
  expect_error([&] { select_faces(cube, parse_selection("faces:" + (dir / "big.txt").string())); },
               ErrorCategory::invalid_argument, {"face index 12 is out of range", "12 faces"});
  test::write_text(dir / "bad.txt", "1 2 x3");
  expect_error([&] { parse_selection("faces:" + (dir / "bad.txt").string()); }, ErrorCategory::invalid_argument,
               {"'x3' is not a face index"});
  test::write_text(dir / "empty.txt", "");
  expect_error([&] { select_faces(cube, parse_selection("faces:" + (dir / "empty.txt").string())); },
               ErrorCategory::empty_selection, {"selects no face"});
  expect_error([&] { parse_selection("faces:" + (dir / "none.txt").string()); }, ErrorCategory::io, {"none.txt"});

  const auto b = std::get<BoxSelection>(parse_selection("box:0,0,2,1,1,5"));
  EXPECT_EQ(b.min, (std::array<double, 3>{0, 0, 2}));
  EXPECT_EQ(b.max, (std::array<double, 3>{1, 1, 5}));
  EXPECT_EQ(to_string(Selection(b)), "box:0,0,2,1,1,5");
  // An inverted box is refused (until 2026-12-25 its corners were quietly swapped), as
  // fill-hole's and restore's --box are: a typo must not select something else.
  expect_error([] { parse_selection("box:1,0,5,0,1,2"); }, ErrorCategory::invalid_argument,
               {"box:1,0,5,0,1,2", "inverted", "x range"});
  const auto sp = std::get<SphereSelection>(parse_selection(" sphere:1,2,3,0.5 "));
  EXPECT_EQ(sp.radius, 0.5);
  EXPECT_EQ(std::get<SegmentSelection>(parse_selection("segment:1,2,3")).point, (std::array<double, 3>{1, 2, 3}));
  expect_error([] { parse_selection("box:1,2,3"); }, ErrorCategory::invalid_argument,
               {"box:x0,y0,z0,x1,y1,z1", "got 3"});
  expect_error([] { parse_selection("sphere:0,0,0,-1"); }, ErrorCategory::invalid_argument,
               {"radius must be positive"});
  expect_error([] { parse_selection("ball:0,0,0,1"); }, ErrorCategory::invalid_argument,
               {"unknown kind 'ball'", "segment:"});
  expect_error([] { parse_selection("box"); }, ErrorCategory::invalid_argument, {"missing ':'"});
  BoxSelection inverted;
  inverted.min = {1, 1, 1};
  inverted.max = {0, 2, 2};
  expect_error([&] { select_faces(cube, inverted); }, ErrorCategory::invalid_argument, {"min corner exceeds"});
}

TEST(Selection, IsInTheModelsOwnCoordinates) {
  SurfaceMesh camel;
  read_mesh(test::sample("camel.off"), camel);
  const MeshReport r = inspect_mesh(camel);
  const BoxSelection box{{r.bbox_min[0], r.bbox_min[1], r.bbox_min[2]},
                         {r.bbox_max[0], 0.5 * (r.bbox_min[1] + r.bbox_max[1]), r.bbox_max[2]}};
  const auto sel = select_faces(camel, box);
  // Move the model: the same faces (by index) are the selected part; the box, in world
  // coordinates, would now miss it.
  const Transform t = parse_transform("rotate:1,1,0,70;translate:10,-4,2");
  const SurfaceMesh moved = transformed_copy(camel, t);
  const auto gc = geometry(camel), gm = geometry(moved);
  for (std::size_t f : sel)
    for (int k = 0; k < 3; ++k) {
      const auto q = t.apply({gc[f].p[k].x(), gc[f].p[k].y(), gc[f].p[k].z()});
      ASSERT_LT(std::abs(q[0] - gm[f].p[k].x()) + std::abs(q[1] - gm[f].p[k].y()) + std::abs(q[2] - gm[f].p[k].z()),
                1e-9);
    }
  EXPECT_THROW(select_faces(moved, box), Error);
}

TEST(Selection, SegmentOfTheSdfSegmentationAtAPoint) {
  SurfaceMesh camel;
  read_mesh(test::sample("camel.off"), camel);
  const MeshReport r = inspect_mesh(camel);
  // The lowest vertex is at the bottom of a foot.
  Point_3 foot = camel.point(*camel.vertices().begin());
  for (auto v : camel.vertices())
    if (camel.point(v).y() < foot.y()) foot = camel.point(v);
  std::vector<std::string> stages;
  SelectionOptions opt;
  opt.progress = [&](std::string_view s, double) {
    if (stages.empty() || stages.back() != s) stages.emplace_back(s);
    return true;
  };
  const auto sel = select_faces(camel, SegmentSelection{{foot.x(), foot.y(), foot.z()}}, opt);
  EXPECT_EQ(stages, (std::vector<std::string>{"sdf", "segmentation"}));
  // A part of the leg: a small share of the faces, low on the model, holding the foot.
  const auto g = geometry(camel);
  double top = -1e300;
  bool has_foot = false;
  for (std::size_t f : sel)
    for (const auto& p : g[f].p) {
      top = std::max(top, p.y());
      has_foot |= (p == foot);
    }
  EXPECT_TRUE(has_foot);
  EXPECT_GT(sel.size(), 50u);
  EXPECT_LT(sel.size(), g.size() / 4);
  EXPECT_LT(top, r.bbox_min[1] + 0.6 * (r.bbox_max[1] - r.bbox_min[1]));
  // Deterministic.
  EXPECT_EQ(select_faces(camel, SegmentSelection{{foot.x(), foot.y(), foot.z()}}), sel);
  // Cancelling stops it with Error(cancelled).
  SelectionOptions cancel;
  cancel.progress = [](std::string_view, double) { return false; };
  expect_error(
      [&] {
        select_faces(camel, SegmentSelection{{0, 0, 0}}, cancel);
      },
      ErrorCategory::cancelled, {"cancelled"});
  // Quads are refused.
  expect_error(
      [&] {
        select_faces(test::to_mesh(test::cube_soup(true)), SegmentSelection{{0, 0, 0}});
      },
      ErrorCategory::invalid_mesh, {"not a triangle mesh"});
}
