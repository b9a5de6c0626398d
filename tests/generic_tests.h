// SPDX-License-Identifier: GPL-3.0-or-later
// One templated driver run on every mesh type graft supports (CGAL's habit): each test checks
// absolute properties against references made here (the files read as plain text, brute
// force, motions done by hand), never a call against the same call.
// Included by test_generic_<type>.cpp, which instantiates it.
#pragma once

#include "test_support.h"

#include <graft/composition/rasterize.h>
#include <graft/core/mesh_report.h>
#include <graft/core/selection.h>
#include <graft/core/transform_mesh.h>
#include <graft/geodesics/mesh_graph.h>
#include <graft/io/read_mesh.h>
#include <graft/io/write_mesh.h>
#include <graft/registration/align.h>
#include <graft/render/render.h>
#include <graft/render/render_mesh.h>

#include <CGAL/boost/graph/copy_face_graph.h>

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

template <class Mesh>
Mesh mesh_of(const graft::test::Soup& soup) {
  Mesh m;
  CGAL::copy_face_graph(graft::test::to_mesh(soup), m);  // faces (and here vertices) in the soup's order
  return m;
}

template <class Mesh>
Mesh sample_mesh(const char* name) {
  Mesh m;
  graft::read_mesh(graft::test::sample(name), m);
  return m;
}

template <class Mesh>
graft::Kernel::Triangle_3 triangle(const Mesh& m, typename boost::graph_traits<Mesh>::face_descriptor f) {
  const auto h = halfedge(f, m);
  return {get(CGAL::vertex_point, m, source(h, m)), get(CGAL::vertex_point, m, target(h, m)),
          get(CGAL::vertex_point, m, target(next(h, m), m))};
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

// Moving in place: every point where the motion done by hand puts it, faces kept outward.
TYPED_TEST_P(Generic, TransformInPlace) {
  using namespace graft;
  TypeParam mesh = generic_test::sample_mesh<TypeParam>("elephant.off");
  std::vector<Point_3> before;
  for (auto v : vertices(mesh)) before.push_back(get(CGAL::vertex_point, mesh, v));
  const double volume = inspect_mesh(mesh).volume.value_or(0);
  ASSERT_GT(volume, 0);
  transform_mesh(mesh, parse_transform("mirror:1,0,0;translate:0,0,5"));  // (x, y, z) -> (-x, y, z + 5)
  std::size_t i = 0;
  for (auto v : vertices(mesh)) {
    const auto& p = get(CGAL::vertex_point, mesh, v);
    EXPECT_EQ(p, Point_3(-before[i].x(), before[i].y(), before[i].z() + 5));
    ++i;
  }
  EXPECT_NEAR(inspect_mesh(mesh).volume.value_or(0), volume, 1e-9 * volume);
}

// Box, face-list and segment selections against brute force and the mesh's own geometry.
TYPED_TEST_P(Generic, BoxFaceListAndSegmentSelections) {
  using namespace graft;
  const TypeParam cow = generic_test::sample_mesh<TypeParam>("cow.off");
  const BoxSelection box{{-0.2, 0.0, -0.1}, {0.1, 0.4, 0.1}};
  const CGAL::Bbox_3 b(box.min[0], box.min[1], box.min[2], box.max[0], box.max[1], box.max[2]);
  std::vector<std::size_t> brute;
  std::size_t i = 0;
  for (auto f : faces(cow)) {
    if (CGAL::do_intersect(generic_test::triangle(cow, f), b)) brute.push_back(i);
    ++i;
  }
  const auto in_box = select_faces(cow, box);
  EXPECT_EQ(in_box, brute);
  EXPECT_GT(in_box.size(), 50u);
  // A face list comes back sorted and without repeats.
  EXPECT_EQ(select_faces(cow, FaceListSelection{{40, 7, 7, 3000, 12}, ""}), (std::vector<std::size_t>{7, 12, 40, 3000}));
  test::expect_error([&] { select_faces(cow, FaceListSelection{{num_faces(cow)}, ""}); }, ErrorCategory::invalid_argument,
                     {"out of range"});
  // The SDF segment at the tip of the front left leg: holds the face nearest the point, is
  // a small part of the cow, and lies below its body.
  const std::array<double, 3> hoof{0.1, -0.28, 0.075};
  const auto leg = select_faces(cow, SegmentSelection{hoof});
  ASSERT_FALSE(leg.empty());
  EXPECT_LT(leg.size(), num_faces(cow) / 5);
  std::size_t nearest = 0;
  double best = 1e300;
  i = 0;
  for (auto f : faces(cow)) {
    const double d = CGAL::squared_distance(generic_test::triangle(cow, f), Point_3(hoof[0], hoof[1], hoof[2]));
    if (d < best) best = d, nearest = i;
    ++i;
  }
  EXPECT_TRUE(std::binary_search(leg.begin(), leg.end(), nearest));
  i = 0;
  std::size_t low = 0;
  for (auto f : faces(cow)) {
    if (std::binary_search(leg.begin(), leg.end(), i)) low += generic_test::triangle(cow, f).vertex(0).y() < 0.0;
    ++i;
  }
  EXPECT_GT(low, 0.9 * leg.size());
}

// Rasterization against triangle-box tests done here.
TYPED_TEST_P(Generic, RasterizeMatchesBruteForce) {
  using namespace graft;
  const TypeParam m = generic_test::mesh_of<TypeParam>(test::sphere_soup(1.0, {0.05, -0.02, 0.03}, 10, 20));
  VoxelRaster r;
  r.grid.h = 2.4 / 11;
  r.grid.origin = {-1.2, -1.2, -1.2};
  r.grid.dims = {11, 11, 11};
  r.bits.assign(r.grid.size(), 0);
  std::vector<std::size_t> keep;
  std::size_t i = 0;
  for (auto f : faces(m)) {
    if (generic_test::triangle(m, f).vertex(0).z() > 0.5) keep.push_back(i);
    ++i;
  }
  rasterize_surface(m, keep, voxel_a, voxel_keep_a, r);
  std::size_t marked = 0;
  for (std::uint32_t z = 0; z < 11; ++z)
    for (std::uint32_t y = 0; y < 11; ++y)
      for (std::uint32_t x = 0; x < 11; ++x) {
        const auto lo = r.grid.low_corner(x, y, z);
        const CGAL::Bbox_3 box(lo[0], lo[1], lo[2], lo[0] + r.grid.h, lo[1] + r.grid.h, lo[2] + r.grid.h);
        std::uint8_t want = 0;
        i = 0;
        for (auto f : faces(m)) {
          if (CGAL::do_intersect(generic_test::triangle(m, f), box))
            want |= voxel_a | (std::binary_search(keep.begin(), keep.end(), i) ? voxel_keep_a : 0);
          ++i;
        }
        ASSERT_EQ(r.bits[r.grid.index(x, y, z)], want) << "voxel " << x << "," << y << "," << z;
        marked += want != 0;
      }
  EXPECT_GT(marked, 100u);
}

// The mesh graph of a unit cube: its 18 edges both ways, measured, and the area shared out.
TYPED_TEST_P(Generic, MeshGraphOfACube) {
  using namespace graft;
  const MeshGraph g = mesh_graph(generic_test::mesh_of<TypeParam>(test::cube_soup()));
  ASSERT_EQ(g.size(), 8u);
  EXPECT_EQ(g.triangles.size(), 12u);
  EXPECT_EQ(g.targets.size(), 36u);
  double area = 0, length = 0;
  for (std::uint32_t v = 0; v < g.size(); ++v) area += g.areas[v];
  for (std::size_t a = 0; a < g.targets.size(); ++a) length += g.lengths[a];
  EXPECT_NEAR(area, 6.0, 1e-12);
  EXPECT_NEAR(length, 2 * (12 + 6 * std::sqrt(2.0)), 1e-12);  // 12 sides and 6 diagonals, both ways
}

// Rendering: the cube seen from the front covers the centred square the camera frames.
TYPED_TEST_P(Generic, RenderACube) {
  using namespace graft;
  const render::RenderMesh rm = render::to_render_mesh(generic_test::mesh_of<TypeParam>(test::cube_soup()));
  render::RenderOptions o;
  o.view = render::View::front;
  o.size = 100;
  o.supersample = 1;
  const render::Image im = render::render({rm}, o);
  std::size_t covered = 0;
  for (std::size_t k = 0; k + 2 < im.rgb.size(); k += 3)
    covered += !(im.rgb[k] == 255 && im.rgb[k + 1] == 255 && im.rgb[k + 2] == 255);
  const double side = (1 - 2 * render::frame_margin) * 100;
  EXPECT_NEAR(static_cast<double>(covered), side * side, 2 * side);
}

// Alignment and ICP recover a known motion.
TYPED_TEST_P(Generic, AlignAndIcpRecoverAKnownMotion) {
  using namespace graft;
  const TypeParam a = generic_test::sample_mesh<TypeParam>("elephant.off");
  const Transform t = parse_transform("rotate:1,2,3,70;translate:0.4,-0.1,0.2");
  const TypeParam b = transformed_copy(a, t);
  auto expect_identity = [](const Transform& c, const char* what) {
    for (const auto& p : std::vector<std::array<double, 3>>{{0, 0, 0}, {0.3, 0.2, -0.4}, {-0.3, 0.1, 0.2}}) {
      const auto q = c.apply(p);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(q[k], p[k], 1e-3) << what;
    }
  };
  const AlignResult r = align_parts(a, {}, b, {});
  EXPECT_TRUE(r.converged);
  expect_identity(t.then(r.transform), "align_parts");
  const Transform near = parse_transform("rotate:1,1,0,6;translate:0.01,0.02,0");
  IcpOptions io;
  io.max_correspondence_distance = 0.2;
  io.max_iterations = 50;
  const IcpResult ri = icp_meshes(a, transformed_copy(a, near), Transform(), io);
  EXPECT_TRUE(ri.converged);
  expect_identity(near.then(ri.transform), "icp_meshes");
}

REGISTER_TYPED_TEST_SUITE_P(Generic, ReadInspectMatchTheFiles, SelectTransformWriteMatchReferences, TransformInPlace,
                            BoxFaceListAndSegmentSelections, RasterizeMatchesBruteForce, MeshGraphOfACube, RenderACube,
                            AlignAndIcpRecoverAKnownMotion);
