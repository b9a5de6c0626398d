// SPDX-License-Identifier: GPL-3.0-or-later
// One templated driver run on every mesh type graft supports (CGAL's habit): each test checks
// absolute properties against references made here (the files read as plain text, brute
// force, motions done by hand), never a call against the same call.
// Included by test_generic_<type>.cpp, which instantiates it.
#pragma once

#include "test_support.h"

#include <graft/applications/database.h>
#include <graft/applications/repair.h>
#include <graft/composition/compose.h>
#include <graft/composition/rasterize.h>
#include <graft/core/mesh_report.h>
#include <graft/core/selection.h>
#include <graft/core/transform_mesh.h>
#include <graft/cutting/stroke_cut.h>
#include <graft/geodesics/mesh_graph.h>
#include <graft/io/read_mesh.h>
#include <graft/io/write_mesh.h>
#include <graft/registration/align.h>
#include <graft/render/render.h>
#include <graft/render/render_mesh.h>
#include <graft/snapping/snap.h>

#include <CGAL/boost/graph/copy_face_graph.h>

#include <CGAL/boost/graph/helpers.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numeric>
#include <set>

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

// Face indices (in the order of faces(m)) whose corners all satisfy keep(p).
template <class Mesh, class Keep>
std::vector<std::size_t> faces_with_corners(const Mesh& m, Keep keep) {
  std::vector<std::size_t> out;
  std::size_t i = 0;
  for (auto f : faces(m)) {
    bool all = true;
    for (auto v : CGAL::vertices_around_face(halfedge(f, m), m)) all = all && keep(get(CGAL::vertex_point, m, v));
    if (all) out.push_back(i);
    ++i;
  }
  return out;
}

// The corners of the given faces (indices in the order of faces(m)), each once.
template <class Mesh>
std::vector<graft::Point_3> corners_of(const Mesh& m, const std::vector<std::size_t>& selected) {
  std::vector<typename boost::graph_traits<Mesh>::face_descriptor> fds(faces(m).begin(), faces(m).end());
  std::set<std::array<double, 3>> seen;
  std::vector<graft::Point_3> out;
  for (std::size_t f : selected)
    for (auto v : CGAL::vertices_around_face(halfedge(fds[f], m), m)) {
      const auto& p = get(CGAL::vertex_point, m, v);
      if (seen.insert({p.x(), p.y(), p.z()}).second) out.push_back(p);
    }
  return out;
}

// How many of `points` are not exactly a vertex of `m`.
template <class Mesh>
std::size_t missing_from(const std::vector<graft::Point_3>& points, const Mesh& m) {
  std::set<std::array<double, 3>> at;
  for (auto v : vertices(m)) {
    const auto& p = get(CGAL::vertex_point, m, v);
    at.insert({p.x(), p.y(), p.z()});
  }
  std::size_t missing = 0;
  for (const auto& p : points) missing += !at.count({p.x(), p.y(), p.z()});
  return missing;
}

// How many corners of m's faces that lie wholly outside `box` are not exactly a vertex of
// `out`; `share` gets those faces' share of m's faces.
template <class Mesh>
std::size_t moved_outside_box(const Mesh& m, const Mesh& out, const std::array<double, 6>& box, double& share) {
  const auto outside = faces_with_corners(m, [&](const graft::Point_3& p) {
    return p.x() < box[0] || p.x() > box[3] || p.y() < box[1] || p.y() > box[4] || p.z() < box[2] || p.z() > box[5];
  });
  share = static_cast<double>(outside.size()) / static_cast<double>(num_faces(m));
  return missing_from(corners_of(m, outside), out);
}

template <class Mesh>
graft::SurfaceMesh as_surface_mesh(const Mesh& m) {
  graft::SurfaceMesh s;
  CGAL::copy_face_graph(m, s);
  return s;
}

// The scenes of the pipelines' tests, made once (test_generic_surface_mesh.cpp):
// - the cow cut across its middle into two parts that share a band, the upper one turned by 3
//   degrees about a point of the band;
struct SnapScene {
  graft::SurfaceMesh cow, lower, upper, upper_in_place;
  double diag = 0;
};
const SnapScene& snap_scene();
// - the cow dented on its back (a box around the dent) and a database of the bull and a
//   re-meshed, perturbed copy of the cow ("cow_copy").
struct RepairScene {
  graft::SurfaceMesh cow, dented;
  std::array<double, 6> box{};
  double diag = 0;
  graft::ModelDatabase db;
};
const RepairScene& repair_scene();
// - a closed capsule along x, radius 1, its cylinder from -3 to 3;
const graft::SurfaceMesh& capsule();
// - that capsule with a hole in its top (the faces whose centroid lies in the hole's box), the
//   query box around it, and a database of the bull and the capsule moved by about 0.002
//   ("capsule_copy").
struct FillScene {
  graft::SurfaceMesh holed;
  std::array<double, 6> hole{}, box{};
  graft::ModelDatabase db;
};
const FillScene& fill_scene();
// The distance from p to the capsule's surface.
inline double off_capsule(const graft::Point_3& p) {
  const double x = std::clamp(p.x(), -3.0, 3.0);
  return std::abs(std::sqrt((p.x() - x) * (p.x() - x) + p.y() * p.y() + p.z() * p.z()) - 1.0);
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

// Composition of two overlapping unit spheres, against the spheres themselves: one closed
// sphere-like piece (genus 0) without crossings, every kept face's corners where they were,
// every vertex within a voxel of one of the two spheres.
TYPED_TEST_P(Generic, ComposeTwoSpheresAgainstTheSpheres) {
  using namespace graft;
  const std::array<double, 3> cb{1.2, 0.1, 0.0};
  const TypeParam a = generic_test::mesh_of<TypeParam>(test::sphere_soup(1.0, {0, 0, 0}, 32, 64));
  const TypeParam b = generic_test::mesh_of<TypeParam>(test::sphere_soup(1.0, cb, 32, 64));
  const auto keep_a = generic_test::faces_with_corners(a, [](const Point_3& p) { return p.x() < -0.5; });
  const auto keep_b = generic_test::faces_with_corners(b, [](const Point_3& p) { return p.x() > 1.7; });
  ASSERT_GT(keep_a.size(), 100u);
  ASSERT_GT(keep_b.size(), 100u);
  TypeParam out;
  const ComposeResult r = compose(a, keep_a, b, keep_b, ComposeOptions(), out);
  ASSERT_EQ(r.status, ComposeStatus::composed) << r.message;
  EXPECT_TRUE(CGAL::is_closed(out));
  EXPECT_TRUE(CGAL::is_valid_polygon_mesh(out));
  EXPECT_EQ(static_cast<long>(num_vertices(out)) - static_cast<long>(num_edges(out)) + static_cast<long>(num_faces(out)),
            2);  // one sphere-like piece
  EXPECT_FALSE(CGAL::Polygon_mesh_processing::does_self_intersect(out));
  EXPECT_EQ(generic_test::missing_from(generic_test::corners_of(a, keep_a), out), 0u);
  EXPECT_EQ(generic_test::missing_from(generic_test::corners_of(b, keep_b), out), 0u);
  double worst = 0;
  bool left = false, right = false;
  for (auto v : vertices(out)) {
    const auto& p = get(CGAL::vertex_point, out, v);
    const double da = std::abs(std::sqrt(p.x() * p.x() + p.y() * p.y() + p.z() * p.z()) - 1);
    const double db = std::abs(
        std::sqrt(std::pow(p.x() - cb[0], 2) + std::pow(p.y() - cb[1], 2) + std::pow(p.z() - cb[2], 2)) - 1);
    worst = std::max(worst, std::min(da, db));
    left |= p.x() < -0.99, right |= p.x() > 2.19;
  }
  EXPECT_LT(worst, r.grid.h);
  EXPECT_TRUE(left && right);  // both far ends are there
}

// Snapping the cow's two turned halves with A anchored, against the cow: A comes back vertex for
// vertex, B's vertices go back where the cow has them (the motion undone), and the merged mesh
// is one closed piece on the cow's surface, crossing itself no more than the cow does.
TYPED_TEST_P(Generic, SnapPutsTheTurnedHalfBackOnTheCow) {
  using namespace graft;
  const generic_test::SnapScene& s = generic_test::snap_scene();
  TypeParam a, b, oa, ob, merged;
  CGAL::copy_face_graph(s.lower, a);
  CGAL::copy_face_graph(s.upper, b);
  SnapOptions opt;
  opt.anchor_a = true;
  const SnapResult r = snap(a, b, opt, oa, ob, &merged);
  ASSERT_EQ(r.status, SnapStatus::snapped) << r.message;
  ASSERT_EQ(num_vertices(oa), num_vertices(a));
  ASSERT_EQ(num_vertices(ob), num_vertices(s.upper_in_place));
  auto pa = vertices(a).begin();
  for (auto v : vertices(oa)) EXPECT_EQ(get(CGAL::vertex_point, oa, v), get(CGAL::vertex_point, a, *pa++));
  // B in place, copied as B was (copy_face_graph numbers the vertices its own way).
  TypeParam b_in_place;
  CGAL::copy_face_graph(s.upper_in_place, b_in_place);
  ASSERT_EQ(num_vertices(b_in_place), num_vertices(ob));
  double back = 0;
  auto pb = vertices(b_in_place).begin();
  for (auto v : vertices(ob))
    back = std::max(back, std::sqrt(CGAL::squared_distance(get(CGAL::vertex_point, ob, v),
                                                           get(CGAL::vertex_point, b_in_place, *pb++))));
  EXPECT_LT(back, 1e-3 * s.diag) << "B was turned by 3 degrees, " << 0.02 * s.diag << " at its far end";
  EXPECT_TRUE(CGAL::is_closed(merged));
  EXPECT_TRUE(CGAL::is_valid_polygon_mesh(merged));
  const SurfaceMesh m = generic_test::as_surface_mesh(merged);
  // The cow crosses itself (101 pairs of faces, away from the cut): no more than that.
  auto crossings = [](const SurfaceMesh& x) {
    std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> pairs;
    CGAL::Polygon_mesh_processing::self_intersections(x, std::back_inserter(pairs));
    return pairs.size();
  };
  EXPECT_LE(crossings(m), crossings(s.cow));
  EXPECT_EQ(inspect_mesh(m).components, 1u);
  EXPECT_LT(test::hausdorff_distance(m, s.cow), 0.005 * s.diag);
}

// Cutting the cow's leg off with one stroke across it: the parts come back in the input's type,
// closed but for one new border each, manifold, and `side` follows the input's face order.
TYPED_TEST_P(Generic, StrokeCutGivesThePartsInTheInputsType) {
  using namespace graft;
  const TypeParam cow = generic_test::sample_mesh<TypeParam>("cow.off");
  const StrokeCutter cutter(cow);
  // Across the front of the front-left leg (the cow's leg near (0.1, -0.2, 0.075)).
  const std::vector<std::array<double, 3>> stroke{{0.126, -0.2, 0.061}, {0.126, -0.2, 0.075}, {0.126, -0.2, 0.089}};
  StrokeCutOptions preview;
  preview.make_parts = false;
  const StrokeCutResult r = cutter.cut(stroke, preview);
  ASSERT_EQ(r.status, StrokeCutStatus::cut) << r.message;
  ASSERT_EQ(r.side.size(), num_faces(cow));
  TypeParam part[2];
  cutter.split(r, part[0], part[1]);
  std::size_t count[2] = {0, 0};
  for (int s : r.side) ++count[s];
  std::size_t i = 0;
  double lowest_top = 1e300;  // the smaller part is the leg: below the body
  const int leg = count[0] < count[1] ? 0 : 1;
  for (auto f : faces(cow)) {
    if (r.side[i++] != leg) continue;
    for (auto v : CGAL::vertices_around_face(halfedge(f, cow), cow))
      lowest_top = std::min(lowest_top, -get(CGAL::vertex_point, cow, v).y());
  }
  EXPECT_GT(lowest_top, 0.1);  // every vertex of the leg's faces below y = -0.1
  for (int s = 0; s < 2; ++s) {
    EXPECT_EQ(num_faces(part[s]), count[s]);
    EXPECT_TRUE(CGAL::is_valid_polygon_mesh(part[s]));
    const MeshReport rep = inspect_mesh(generic_test::as_surface_mesh(part[s]));
    EXPECT_TRUE(rep.manifold());
    EXPECT_EQ(rep.components, 1u);
    EXPECT_EQ(rep.border_loops, 1u);
  }
}

// Restoring the dented cow from the database, against the cow: the dent is gone, the vertices
// outside the box are where they were, one closed piece.
TYPED_TEST_P(Generic, RestoreTakesTheDentOut) {
  using namespace graft;
  const generic_test::RepairScene& s = generic_test::repair_scene();
  TypeParam input, out;
  CGAL::copy_face_graph(s.dented, input);
  ASSERT_GT(test::one_sided_distance(s.dented, s.cow), 0.01 * s.diag);  // the dent is there
  EXPECT_EQ(s.db.search(input, s.box).name, "cow_copy");
  const RepairResult r = restore(input, s.box, s.db, RepairOptions(), out);
  ASSERT_EQ(r.status, RepairStatus::repaired) << r.message;
  EXPECT_EQ(r.match.name, "cow_copy");
  EXPECT_TRUE(CGAL::is_closed(out));
  const SurfaceMesh back = generic_test::as_surface_mesh(out);
  EXPECT_EQ(inspect_mesh(back).components, 1u);
  EXPECT_LT(test::one_sided_distance(back, s.cow), 0.005 * s.diag);
  double share = 0;
  const std::size_t moved = generic_test::moved_outside_box(input, out, s.box, share);
  ASSERT_GT(share, 0.5);
  EXPECT_EQ(moved, 0u);
}

// Filling the hole in the capsule's top from the database, against the capsule itself: one closed
// piece without crossings, every vertex on the capsule's surface (within the copy's offset and
// the facets' chords), the top back over the hole, the faces away from the box where they were.
TYPED_TEST_P(Generic, FillHoleClosesTheCapsule) {
  using namespace graft;
  const generic_test::FillScene& s = generic_test::fill_scene();
  TypeParam input, out;
  CGAL::copy_face_graph(s.holed, input);
  ASSERT_FALSE(CGAL::is_closed(input));
  const RepairResult r = fill_hole(input, s.box, s.db, RepairOptions(), out);
  ASSERT_EQ(r.status, RepairStatus::repaired) << r.message;
  EXPECT_EQ(r.match.name, "capsule_copy");
  EXPECT_TRUE(CGAL::is_closed(out));
  EXPECT_TRUE(CGAL::is_valid_polygon_mesh(out));
  EXPECT_FALSE(CGAL::Polygon_mesh_processing::does_self_intersect(out));
  EXPECT_EQ(inspect_mesh(generic_test::as_surface_mesh(out)).components, 1u);
  double worst = 0, top = -1;
  for (auto v : vertices(out)) {
    const auto& p = get(CGAL::vertex_point, out, v);
    worst = std::max(worst, generic_test::off_capsule(p));
    if (std::abs(p.x()) < 0.2 && std::abs(p.z()) < 0.2) top = std::max(top, p.y());
  }
  EXPECT_LT(worst, 0.02);
  EXPECT_GT(top, 0.97);  // the hole's middle is covered again
  double share = 0;
  const std::size_t moved = generic_test::moved_outside_box(input, out, s.box, share);
  ASSERT_GT(share, 0.5);
  EXPECT_EQ(moved, 0u);
}

// The piecewise-rigid deformer bends a capsule by 60 degrees, against the motion done by hand:
// the fixed half's corners where they were, the moving half's where the rotation puts them.
TYPED_TEST_P(Generic, DeformerBendsACapsuleAsTheMotionSays) {
  using namespace graft;
  TypeParam m;
  CGAL::copy_face_graph(generic_test::capsule(), m);
  const auto fixed = generic_test::faces_with_corners(m, [](const Point_3& p) { return p.x() < -1.5; });
  const auto moving = generic_test::faces_with_corners(m, [](const Point_3& p) { return p.x() > 1.5; });
  const Transform move = Transform::rotation(0, 0, 1, 60);
  const RigidDeformer deformer(m, fixed, moving);
  TypeParam out;
  const ComposeResult r = deformer.apply(move, ComposeOptions(), out);
  ASSERT_EQ(r.status, ComposeStatus::composed) << r.message;
  EXPECT_TRUE(CGAL::is_closed(out));
  EXPECT_FALSE(CGAL::Polygon_mesh_processing::does_self_intersect(out));
  EXPECT_EQ(generic_test::missing_from(generic_test::corners_of(m, fixed), out), 0u);
  std::vector<Point_3> moved;
  for (const auto& p : generic_test::corners_of(m, moving)) {
    const auto q = move.apply({p.x(), p.y(), p.z()});
    moved.emplace_back(q[0], q[1], q[2]);
  }
  EXPECT_EQ(generic_test::missing_from(moved, out), 0u);
}

REGISTER_TYPED_TEST_SUITE_P(Generic, ReadInspectMatchTheFiles, SelectTransformWriteMatchReferences, TransformInPlace,
                            BoxFaceListAndSegmentSelections, RasterizeMatchesBruteForce, MeshGraphOfACube, RenderACube,
                            AlignAndIcpRecoverAKnownMotion, ComposeTwoSpheresAgainstTheSpheres,
                            SnapPutsTheTurnedHalfBackOnTheCow, StrokeCutGivesThePartsInTheInputsType,
                            RestoreTakesTheDentOut, FillHoleClosesTheCapsule,
                            DeformerBendsACapsuleAsTheMotionSays);
