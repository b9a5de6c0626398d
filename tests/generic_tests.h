// SPDX-License-Identifier: GPL-3.0-or-later
// One templated driver run on every mesh type graft supports (CGAL's habit): each test checks
// absolute properties and agreement with graft::SurfaceMesh, the compiled reference type.
// Included by test_generic_<type>.cpp, which instantiates it.
#pragma once

#include "test_support.h"

#include <graft/core/mesh_report.h>
#include <graft/core/selection.h>
#include <graft/core/transform_mesh.h>
#include <graft/io/read_mesh.h>
#include <graft/io/write_mesh.h>

template <class Mesh>
class Generic : public ::testing::Test {};
TYPED_TEST_SUITE_P(Generic);

TYPED_TEST_P(Generic, ReadInspectAgreeWithSurfaceMesh) {
  using namespace graft;
  for (const char* name : {"camel.off", "head.off", "elephant.off"}) {
    TypeParam mesh;
    SurfaceMesh ref;
    const ReadReport rr = read_mesh(test::sample(name), mesh);
    read_mesh(test::sample(name), ref);
    const MeshReport r = inspect_mesh(mesh), e = inspect_mesh(ref);
    EXPECT_EQ(rr.file_polygons, num_faces(ref)) << name;
    EXPECT_EQ(r.vertices, e.vertices) << name;
    EXPECT_EQ(r.faces, e.faces) << name;
    EXPECT_EQ(r.closed, e.closed) << name;
    EXPECT_EQ(r.border_loops, e.border_loops) << name;
    EXPECT_EQ(r.components, e.components) << name;
    EXPECT_EQ(r.bbox_min, e.bbox_min) << name;
    EXPECT_NEAR(r.area, e.area, 1e-9 * e.area) << name;
  }
  TypeParam head;
  read_mesh(test::sample("head.off"), head);
  EXPECT_EQ(inspect_mesh(head).border_loops, 3u);
}

TYPED_TEST_P(Generic, SelectTransformWriteAgreeWithSurfaceMesh) {
  using namespace graft;
  TypeParam mesh;
  SurfaceMesh ref;
  read_mesh(test::sample("elephant.off"), mesh);
  read_mesh(test::sample("elephant.off"), ref);
  const MeshReport r = inspect_mesh(ref);
  const SphereSelection ball{{r.bbox_max[0], r.bbox_max[1], r.bbox_max[2]}, 0.6 * r.bbox_diagonal};
  const auto sel = select_faces(mesh, ball);
  EXPECT_EQ(sel, select_faces(ref, ball));
  EXPECT_GT(sel.size(), 10u);

  const Transform t = parse_transform("mirror:0,0,1;scale:2;translate:1,2,3");
  const TypeParam moved = transformed_copy(mesh, t);
  const MeshReport m = inspect_mesh(moved);
  ASSERT_TRUE(r.volume && m.volume);
  EXPECT_NEAR(*m.volume, 8 * *r.volume, 1e-9 * 8 * *r.volume);  // outward after the mirror
  const auto dir = test::scratch_dir();
  write_mesh(dir / "moved.off", moved);
  SurfaceMesh back;
  read_mesh(dir / "moved.off", back);
  const SurfaceMesh ref_moved = transformed_copy(ref, t);
  ASSERT_EQ(num_vertices(back), num_vertices(ref_moved));
  auto pa = back.points().begin();
  for (auto v : ref_moved.vertices()) EXPECT_EQ(*pa++, ref_moved.point(v));
}

REGISTER_TYPED_TEST_SUITE_P(Generic, ReadInspectAgreeWithSurfaceMesh, SelectTransformWriteAgreeWithSurfaceMesh);
