// SPDX-License-Identifier: GPL-3.0-or-later
#include "test_support.h"

#include <graft/core/mesh_report.h>
#include <graft/io/read_mesh.h>

using namespace graft;
using graft::test::expect_error;

TEST(Report, SampleMeshes) {
  SurfaceMesh camel, head;
  read_mesh(test::sample("camel.off"), camel);
  const MeshReport c = inspect_mesh(camel);
  EXPECT_TRUE(c.triangle_mesh);
  EXPECT_TRUE(c.closed);
  EXPECT_EQ(c.border_loops, 0u);
  EXPECT_EQ(c.components, 1u);
  EXPECT_EQ(c.vertices, 9770u);
  EXPECT_EQ(c.faces, 19536u);
  EXPECT_EQ(c.edges, 3 * c.faces / 2);
  EXPECT_EQ(c.euler_characteristic, 2);
  ASSERT_TRUE(c.genus);
  EXPECT_EQ(*c.genus, 0);
  EXPECT_TRUE(c.manifold());
  ASSERT_TRUE(c.volume);
  EXPECT_GT(*c.volume, 0.0);
  EXPECT_FALSE(c.self_intersections);  // not asked for

  // Without the measures: the same counts, borders and manifoldness; no components, area or volume.
  InspectOptions basic;
  basic.measures = false;
  const MeshReport cb = inspect_mesh(camel, basic);
  EXPECT_EQ(cb.vertices, c.vertices);
  EXPECT_EQ(cb.faces, c.faces);
  EXPECT_EQ(cb.edges, c.edges);
  EXPECT_EQ(cb.border_edges, c.border_edges);
  EXPECT_EQ(cb.non_manifold_vertices, c.non_manifold_vertices);
  EXPECT_EQ(cb.triangle_mesh, c.triangle_mesh);
  EXPECT_EQ(cb.bbox_diagonal, c.bbox_diagonal);
  EXPECT_EQ(cb.euler_characteristic, c.euler_characteristic);
  EXPECT_EQ(cb.components, 0u);
  EXPECT_EQ(cb.area, 0.0);
  EXPECT_FALSE(cb.volume);
  EXPECT_FALSE(cb.genus);

  read_mesh(test::sample("head.off"), head);
  const MeshReport h = inspect_mesh(head);
  EXPECT_FALSE(h.closed);
  EXPECT_EQ(h.border_loops, 3u);
  EXPECT_GT(h.border_edges, 0u);
  EXPECT_FALSE(h.volume);
  EXPECT_FALSE(h.genus);
}

TEST(Report, GeneratedMeshesMeasureWhatTheyAre) {
  // A unit cube: area 6, volume 1, bounding box [0,1]^3.
  const MeshReport cube = inspect_mesh(test::to_mesh(test::cube_soup()));
  EXPECT_NEAR(cube.area, 6.0, 1e-12);
  EXPECT_NEAR(*cube.volume, 1.0, 1e-12);
  EXPECT_EQ(cube.bbox_min, (std::array<double, 3>{0, 0, 0}));
  EXPECT_EQ(cube.bbox_max, (std::array<double, 3>{1, 1, 1}));
  EXPECT_NEAR(cube.bbox_diagonal, std::sqrt(3.0), 1e-12);

  // Quads: not a triangle mesh; require() says what to do.
  const MeshReport quads = inspect_mesh(test::to_mesh(test::cube_soup(true)));
  EXPECT_FALSE(quads.triangle_mesh);
  EXPECT_TRUE(quads.closed);
  expect_error([&] { require(quads, {}, "mesh A 'q.off'"); }, ErrorCategory::invalid_mesh,
               {"mesh A 'q.off'", "not triangles", "triangulate"});

  // Two spheres: two components, genus 0 each; a UV sphere has positive volume close to 4/3 pi r^3.
  test::Soup two = test::sphere_soup(1.0, {0, 0, 0});
  const test::Soup b = test::sphere_soup(0.5, {3, 0, 0});
  const std::size_t off = two.points.size();
  two.points.insert(two.points.end(), b.points.begin(), b.points.end());
  for (auto f : b.faces) {
    for (auto& v : f) v += off;
    two.faces.push_back(f);
  }
  const MeshReport t = inspect_mesh(test::to_mesh(two));
  EXPECT_EQ(t.components, 2u);
  EXPECT_TRUE(t.closed);
  EXPECT_EQ(*t.genus, 0);
  EXPECT_NEAR(*t.volume, 4.0 / 3.0 * 3.14159265358979 * (1.0 + 0.125), 0.05 * 4.71);
  expect_error(
      [&] {
        require(t, MeshRequirements{true, true, true, true, false, false, true}, "the part");
      },
      ErrorCategory::invalid_mesh, {"2 connected components", "keep_largest_connected_components"});

  // An open box (cube without its top): one border loop of four edges.
  test::Soup open = test::cube_soup();
  open.faces.erase(open.faces.begin() + 2, open.faces.begin() + 4);
  const MeshReport o = inspect_mesh(test::to_mesh(open));
  EXPECT_EQ(o.border_loops, 1u);
  EXPECT_EQ(o.border_edges, 4u);
  MeshRequirements closed_needed;
  closed_needed.closed = true;
  expect_error([&] { require(o, closed_needed, "mesh B"); }, ErrorCategory::invalid_mesh,
               {"not closed", "1 border loop"});
}

TEST(Report, NonManifoldDegenerateAndSelfIntersecting) {
  // Two triangles sharing only a vertex, built directly (read_mesh would split it).
  SurfaceMesh pinched;
  auto v0 = pinched.add_vertex(Point_3(0, 0, 0));
  auto a = pinched.add_vertex(Point_3(1, 0, 0)), b = pinched.add_vertex(Point_3(0, 1, 0));
  auto c = pinched.add_vertex(Point_3(-1, 0, 0)), d = pinched.add_vertex(Point_3(0, -1, 0));
  pinched.add_face(v0, a, b);
  pinched.add_face(v0, c, d);
  pinched.add_vertex(Point_3(5, 5, 5));  // isolated
  const MeshReport p = inspect_mesh(pinched);
  EXPECT_EQ(p.non_manifold_vertices, 1u);
  EXPECT_FALSE(p.manifold());
  EXPECT_EQ(p.isolated_vertices, 1u);
  EXPECT_EQ(p.vertices, 5u);
  EXPECT_GE(p.border_loops, 1u);  // the two rims pass through the pinch: a halfedge graph may chain them
  expect_error([&] { require(p, {}, "the input"); }, ErrorCategory::invalid_mesh,
               {"1 non-manifold vertices", "duplicate_non_manifold_vertices"});

  // A degenerate (collinear) triangle.
  SurfaceMesh deg = test::to_mesh(test::cube_soup());
  auto x = deg.add_vertex(Point_3(2, 0, 0)), y = deg.add_vertex(Point_3(3, 0, 0)), z = deg.add_vertex(Point_3(4, 0, 0));
  deg.add_face(x, y, z);
  const MeshReport dg = inspect_mesh(deg);
  EXPECT_EQ(dg.degenerate_faces, 1u);
  MeshRequirements no_deg;
  no_deg.no_degenerate_faces = true;
  expect_error([&] { require(dg, no_deg, "it"); }, ErrorCategory::invalid_mesh, {"1 degenerate faces"});

  // Two cubes that overlap, in one mesh: the faces that cross each other are counted.
  test::Soup two = test::cube_soup();
  test::Soup moved = test::cube_soup();
  for (auto& q : moved.points) q = {q[0] + 0.5, q[1] + 0.5, q[2] + 0.5};
  for (auto f : moved.faces) {
    for (auto& v : f) v += 8;
    two.faces.push_back(f);
  }
  two.points.insert(two.points.end(), moved.points.begin(), moved.points.end());
  InspectOptions si;
  si.self_intersections = true;
  const MeshReport s = inspect_mesh(test::to_mesh(two), si);
  ASSERT_TRUE(s.self_intersections);
  EXPECT_GT(*s.self_intersections, 0u);
  // require_mesh inspects what the requirements need: the measures for components.
  EXPECT_FALSE(inspection_for(MeshRequirements{}).measures);
  MeshRequirements one;
  one.single_component = true;
  EXPECT_TRUE(inspection_for(one).measures);
  expect_error([&] { require_mesh(test::to_mesh(two), one, "the pair"); }, ErrorCategory::invalid_mesh,
               {"2 connected components"});
  require_mesh(test::to_mesh(test::cube_soup()), one, "the cube");
  si.measures = false;  // the crossing test does not need the measures
  const MeshReport s2 = inspect_mesh(test::to_mesh(two), si);
  ASSERT_TRUE(s2.self_intersections);
  EXPECT_EQ(*s2.self_intersections, *s.self_intersections);
  const MeshReport clean = inspect_mesh(test::to_mesh(test::cube_soup()), si);
  EXPECT_EQ(*clean.self_intersections, 0u);

  // Empty and non-finite meshes.
  const MeshReport empty = inspect_mesh(SurfaceMesh());
  EXPECT_EQ(empty.faces, 0u);
  EXPECT_FALSE(empty.closed);
  expect_error([&] { require(empty, {}, "mesh A"); }, ErrorCategory::invalid_mesh, {"has no faces"});
  SurfaceMesh bad = test::to_mesh(test::cube_soup());
  bad.point(*bad.vertices().begin()) = Point_3(std::nan(""), 0, 0);
  const MeshReport nf = inspect_mesh(bad);
  EXPECT_EQ(nf.non_finite_points, 1u);
  expect_error([&] { require(nf, {}, "mesh B"); }, ErrorCategory::invalid_mesh, {"NaN or infinite"});
}
