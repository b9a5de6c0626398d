// SPDX-License-Identifier: GPL-3.0-or-later
#include "test_support.h"

#include <graft/core/mesh_report.h>
#include <graft/core/transform_mesh.h>
#include <graft/io/read_mesh.h>

#include <cmath>

using namespace graft;
using graft::test::expect_error;

namespace {
double dist(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}
}  // namespace

TEST(Transform, ElementaryMapsMovePointsWhereGeometrySays) {
  const std::array<double, 3> p{1, 2, 3};
  EXPECT_LT(dist(Transform::translation(1, -1, 2).apply(p), {2, 1, 5}), 1e-15);
  // A quarter turn about +Z takes +X to +Y (right-handed).
  EXPECT_LT(dist(Transform::rotation(0, 0, 5, 90).apply({1, 0, 0}), {0, 1, 0}), 1e-15);
  // About a centre: the centre stays, a point at distance 1 turns around it.
  const Transform rc = Transform::rotation(0, 0, 1, 180, {1, 1, 0});
  EXPECT_LT(dist(rc.apply({1, 1, 0}), {1, 1, 0}), 1e-15);
  EXPECT_LT(dist(rc.apply({2, 1, 0}), {0, 1, 0}), 1e-15);
  EXPECT_LT(dist(Transform::scaling(2, {1, 1, 1}).apply({2, 1, 1}), {3, 1, 1}), 1e-15);
  // Mirror in the plane x = 1.
  const Transform m = Transform::mirror(3, 0, 0, {1, 0, 0});
  EXPECT_LT(dist(m.apply({3, 5, 6}), {-1, 5, 6}), 1e-15);
  EXPECT_TRUE(m.reverses_orientation());
  EXPECT_FALSE(rc.reverses_orientation());
  EXPECT_NEAR(Transform::scaling(2).determinant(), 8.0, 1e-12);
}

TEST(Transform, ComposesLeftToRight) {
  const Transform t = Transform::translation(1, 0, 0);
  const Transform r = Transform::rotation(0, 0, 1, 90);
  // translate, then rotate: (0,0,0) -> (1,0,0) -> (0,1,0)
  EXPECT_LT(dist(t.then(r).apply({0, 0, 0}), {0, 1, 0}), 1e-15);
  // rotate, then translate: (0,0,0) -> (0,0,0) -> (1,0,0)
  EXPECT_LT(dist(r.then(t).apply({0, 0, 0}), {1, 0, 0}), 1e-15);
  EXPECT_LT(dist(parse_transform("translate:1,0,0; rotate:0,0,1,90").apply({0, 0, 0}), {0, 1, 0}), 1e-15);
  // A random chain applied at once equals its steps applied one by one.
  const Transform a = parse_transform("rotate:1,2,3,37,0.5,0,1;scale:1.7;mirror:0,1,1,2,0,0;translate:-3,4,0.25");
  std::array<double, 3> q{0.3, -1.2, 2.5};
  for (const char* step : {"rotate:1,2,3,37,0.5,0,1", "scale:1.7", "mirror:0,1,1,2,0,0", "translate:-3,4,0.25"})
    q = parse_transform(step).apply(q);
  EXPECT_LT(dist(a.apply({0.3, -1.2, 2.5}), q), 1e-12);
  const Transform mt = parse_transform("matrix:0,-1,0,1, 1,0,0,2, 0,0,1,3");
  EXPECT_LT(dist(mt.apply({1, 0, 0}), {1, 3, 3}), 1e-15);
  const auto m4 = mt.matrix4();
  EXPECT_EQ(m4[15], 1.0);
  EXPECT_EQ(m4[12], 0.0);
}

TEST(Transform, RejectsBadInputWithTheSyntax) {
  expect_error([] { parse_transform(""); }, ErrorCategory::invalid_argument, {"empty transform"});
  expect_error([] { parse_transform("spin:1,2,3"); }, ErrorCategory::invalid_argument,
               {"unknown kind 'spin'", "translate:"});
  expect_error([] { parse_transform("translate:1,2"); }, ErrorCategory::invalid_argument,
               {"translate:x,y,z", "got 2 numbers"});
  expect_error([] { parse_transform("translate:1,x,2"); }, ErrorCategory::invalid_argument,
               {"'x' is not a finite number"});
  expect_error([] { parse_transform("translate:1,nan,2"); }, ErrorCategory::invalid_argument, {"not a finite number"});
  expect_error([] { parse_transform("scale:0"); }, ErrorCategory::invalid_argument, {"non-zero"});
  expect_error([] { parse_transform("rotate:0,0,0,45"); }, ErrorCategory::invalid_argument, {"axis"});
  expect_error([] { parse_transform("mirror:0,0,0"); }, ErrorCategory::invalid_argument, {"normal"});
  expect_error([] { parse_transform("matrix:1,0,0,0,0,1,0,0,0,0,0,0"); }, ErrorCategory::invalid_argument,
               {"singular"});
  expect_error([] { parse_transform("translate 1,2,3"); }, ErrorCategory::invalid_argument, {"missing ':'"});
  // Each part valid, their product not a transform (found by fuzz_transform).
  expect_error([] { parse_transform("translate:1e308,0,0;translate:1e308,0,0"); }, ErrorCategory::invalid_argument,
               {"transform 'translate:1e308,0,0;translate:1e308,0,0'", "overflows"});
  expect_error([] { parse_transform("scale:1e-90;scale:1e-90;scale:1e-90;scale:1e-90"); },
               ErrorCategory::invalid_argument, {"collapses"});
  // A long argument is not echoed whole.
  const std::string long_text = "translate:1,2," + std::string(100000, '7') + "x";
  try {
    parse_transform(long_text);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_LT(std::string(e.what()).size(), 400u) << e.what();
    EXPECT_NE(std::string(e.what()).find("..."), std::string::npos) << e.what();
  }
}

TEST(TransformMesh, MirrorKeepsAClosedMeshOutward) {
  SurfaceMesh camel;
  read_mesh(test::sample("camel.off"), camel);
  const MeshReport before = inspect_mesh(camel);
  ASSERT_TRUE(before.volume && *before.volume > 0);
  const Transform t = parse_transform("mirror:1,0,0;rotate:0,1,0,30;translate:5,0,0");
  const SurfaceMesh moved = transformed_copy(camel, t);
  const MeshReport after = inspect_mesh(moved);
  EXPECT_NEAR(*after.volume, *before.volume, 1e-9 * std::abs(*before.volume));  // outward: positive volume
  EXPECT_NEAR(after.area, before.area, 1e-9 * before.area);
  EXPECT_EQ(after.faces, before.faces);
  EXPECT_TRUE(after.closed);
  // The input is untouched, and vertex i of the copy is t(vertex i).
  const MeshReport again = inspect_mesh(camel);
  EXPECT_EQ(again.bbox_min, before.bbox_min);
  for (auto v : camel.vertices()) {
    const auto& p = camel.point(v);
    const auto q = t.apply({p.x(), p.y(), p.z()});
    const auto& m = moved.point(v);
    ASSERT_LT(dist(q, {m.x(), m.y(), m.z()}), 1e-12);
  }
  // Scaling by 2 multiplies the volume by 8.
  const SurfaceMesh big = transformed_copy(camel, Transform::scaling(2));
  EXPECT_NEAR(*inspect_mesh(big).volume, 8 * *before.volume, 1e-9 * std::abs(*before.volume));
}
