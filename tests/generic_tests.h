// SPDX-License-Identifier: GPL-3.0-or-later
// One templated driver run on every mesh type graft supports (CGAL's habit): each test checks
// absolute properties against references made here (the files read as plain text, brute
// force, motions done by hand), never a call against the same call.
// Included by test_generic_<type>.cpp, which instantiates it.
#pragma once

#include "test_support.h"

#include <graft/core/mesh_report.h>
#include <graft/core/selection.h>
#include <graft/core/transform_mesh.h>
#include <graft/io/read_mesh.h>
#include <graft/io/write_mesh.h>

#include <CGAL/boost/graph/helpers.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numeric>

namespace generic_test {

// A plain OFF file of triangles read token by token, without graft or CGAL: the reference the
// readers and the report are checked against.
struct RawOff {
  std::vector<std::array<double, 3>> points;
  std::vector<std::array<std::size_t, 3>> triangles;
  std::array<double, 3> lo{}, hi{};
  double area = 0;
  std::size_t border_edges = 0, components = 0;
};

inline RawOff read_raw_off(const std::filesystem::path& path) {
  RawOff r;
  std::ifstream is(path);
  std::string magic;
  std::size_t nv = 0, nf = 0, ne = 0;
  is >> magic >> nv >> nf >> ne;
  EXPECT_EQ(magic, "OFF") << path;
  r.points.resize(nv);
  for (auto& p : r.points) is >> p[0] >> p[1] >> p[2];
  for (std::size_t f = 0; f < nf; ++f) {
    std::size_t n = 0;
    std::array<std::size_t, 3> t{};
    is >> n >> t[0] >> t[1] >> t[2];
    EXPECT_EQ(n, 3u) << path << ": a face that is not a triangle";
    r.triangles.push_back(t);
  }
  EXPECT_TRUE(is) << path << ": truncated";
  r.lo = r.hi = r.points[r.triangles[0][0]];
  std::map<std::pair<std::size_t, std::size_t>, int> edge_uses;
  std::vector<std::size_t> parent(nv);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& t : r.triangles) {
    const auto &a = r.points[t[0]], &b = r.points[t[1]], &c = r.points[t[2]];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    r.area += 0.5 * std::sqrt(std::pow(u[1] * v[2] - u[2] * v[1], 2) + std::pow(u[2] * v[0] - u[0] * v[2], 2) +
                              std::pow(u[0] * v[1] - u[1] * v[0], 2));
    for (int k = 0; k < 3; ++k) {
      for (int d = 0; d < 3; ++d)
        r.lo[d] = std::min(r.lo[d], r.points[t[k]][d]), r.hi[d] = std::max(r.hi[d], r.points[t[k]][d]);
      const std::size_t x = t[k], y = t[(k + 1) % 3];
      ++edge_uses[{std::min(x, y), std::max(x, y)}];
      parent[find(x)] = find(y);
    }
  }
  for (const auto& e : edge_uses) r.border_edges += e.second == 1;
  std::vector<char> used(nv, 0);
  for (const auto& t : r.triangles)
    for (auto v : t) used[v] = 1;
  for (std::size_t v = 0; v < nv; ++v) r.components += used[v] && find(v) == v;
  return r;
}

}  // namespace generic_test

template <class Mesh>
class Generic : public ::testing::Test {};
TYPED_TEST_SUITE_P(Generic);

// Reading and inspecting, against the files themselves (counted and measured here, without
// graft or CGAL) and against CGAL's own functions on the mesh read.
TYPED_TEST_P(Generic, ReadInspectMatchTheFiles) {
  using namespace graft;
  for (const char* name : {"camel.off", "head.off", "elephant.off"}) {
    SCOPED_TRACE(name);
    const generic_test::RawOff raw = generic_test::read_raw_off(test::sample(name));
    TypeParam mesh;
    const ReadReport rr = read_mesh(test::sample(name), mesh);
    const MeshReport r = inspect_mesh(mesh);
    EXPECT_EQ(rr.file_polygons, raw.triangles.size());
    EXPECT_EQ(rr.file_points, raw.points.size());
    // These files are clean: nothing to merge or drop, so the mesh is the file.
    EXPECT_EQ(rr.merged_points + rr.removed_polygons + rr.removed_points, 0u);
    EXPECT_EQ(r.vertices, raw.points.size());
    EXPECT_EQ(r.faces, raw.triangles.size());
    EXPECT_EQ(num_faces(mesh), raw.triangles.size());
    EXPECT_EQ(r.border_edges, raw.border_edges);
    EXPECT_EQ(r.closed, raw.border_edges == 0);
    EXPECT_EQ(r.closed, CGAL::is_closed(mesh));
    EXPECT_EQ(r.components, raw.components);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(r.bbox_min[k], raw.lo[k]);
      EXPECT_EQ(r.bbox_max[k], raw.hi[k]);
    }
    EXPECT_NEAR(r.area, raw.area, 1e-9 * raw.area);
    EXPECT_EQ(r.euler_characteristic, static_cast<long>(num_vertices(mesh)) - static_cast<long>(num_edges(mesh)) +
                                          static_cast<long>(num_faces(mesh)));
  }
  // Known figures of the sample meshes.
  TypeParam camel, head;
  read_mesh(test::sample("camel.off"), camel);
  read_mesh(test::sample("head.off"), head);
  const MeshReport rc = inspect_mesh(camel), rh = inspect_mesh(head);
  EXPECT_EQ(rc.faces, 19536u);
  EXPECT_TRUE(rc.closed);
  EXPECT_EQ(rc.components, 1u);
  EXPECT_EQ(rc.genus.value_or(-1), 0);
  EXPECT_EQ(rh.border_loops, 3u);
  EXPECT_FALSE(rh.closed);
}

// Selection against brute force (faces within the ball's radius of its centre), the transform
// against the same motion done by hand, the written file against both.
TYPED_TEST_P(Generic, SelectTransformWriteMatchReferences) {
  using namespace graft;
  TypeParam mesh;
  read_mesh(test::sample("elephant.off"), mesh);
  const MeshReport r = inspect_mesh(mesh);
  const SphereSelection ball{{r.bbox_max[0], r.bbox_max[1], r.bbox_max[2]}, 0.6 * r.bbox_diagonal};
  const auto sel = select_faces(mesh, ball);
  std::vector<std::size_t> brute;
  const Point_3 centre(ball.centre[0], ball.centre[1], ball.centre[2]);
  std::size_t i = 0;
  for (auto f : faces(mesh)) {
    const auto h = halfedge(f, mesh);
    const Kernel::Triangle_3 t(get(CGAL::vertex_point, mesh, source(h, mesh)), get(CGAL::vertex_point, mesh, target(h, mesh)),
                               get(CGAL::vertex_point, mesh, target(next(h, mesh), mesh)));
    const double d2 = CGAL::squared_distance(centre, t), r2 = ball.radius * ball.radius;
    if (d2 <= r2) brute.push_back(i);
    ++i;
  }
  EXPECT_EQ(sel, brute);
  EXPECT_GT(sel.size(), 10u);
  EXPECT_LT(sel.size(), num_faces(mesh));

  // mirror z, scale 2, translate (1, 2, 3): (x, y, z) -> (2x + 1, 2y + 2, 3 - 2z).
  const Transform t = parse_transform("mirror:0,0,1;scale:2;translate:1,2,3");
  const TypeParam moved = transformed_copy(mesh, t);
  ASSERT_EQ(num_vertices(moved), num_vertices(mesh));
  std::vector<Point_3> want;
  for (auto v : vertices(mesh)) {
    const auto& p = get(CGAL::vertex_point, mesh, v);
    want.emplace_back(2 * p.x() + 1, 2 * p.y() + 2, 3 - 2 * p.z());
  }
  auto w = want.begin();
  for (auto v : vertices(moved)) {
    const auto& q = get(CGAL::vertex_point, moved, v);
    EXPECT_NEAR(q.x(), w->x(), 1e-12);
    EXPECT_NEAR(q.y(), w->y(), 1e-12);
    EXPECT_NEAR(q.z(), w->z(), 1e-12);
    ++w;
  }
  const MeshReport m = inspect_mesh(moved);
  ASSERT_TRUE(r.volume && m.volume);
  EXPECT_GT(*r.volume, 0);
  EXPECT_NEAR(*m.volume, 8 * *r.volume, 1e-9 * 8 * *r.volume);  // outward after the mirror
  const auto dir = test::scratch_dir();
  write_mesh(dir / "moved.off", moved);
  // The file, read as plain text: the moved points (lossless) and the faces, reversed.
  const generic_test::RawOff back = generic_test::read_raw_off(dir / "moved.off");
  ASSERT_EQ(back.points.size(), want.size());
  std::size_t k = 0;
  for (auto v : vertices(moved)) {
    const auto& q = get(CGAL::vertex_point, moved, v);
    EXPECT_EQ(back.points[k][0], q.x());
    EXPECT_EQ(back.points[k][1], q.y());
    EXPECT_EQ(back.points[k][2], q.z());
    ++k;
  }
  EXPECT_EQ(back.triangles.size(), num_faces(mesh));
  EXPECT_NEAR(back.area, 4 * r.area, 1e-9 * 4 * r.area);
}

REGISTER_TYPED_TEST_SUITE_P(Generic, ReadInspectMatchTheFiles, SelectTransformWriteMatchReferences);
