// SPDX-License-Identifier: GPL-3.0-or-later
// Composition stages, each alone: joint rasterization, the voxel min cut.
#include "support/compose_scenes.h"
#include "support/database_scenes.h"
#include "support/reference_min_cut.h"
#include "test_support.h"

#include <graft/composition/clip.h>
#include <graft/composition/compose.h>
#include <graft/composition/seam_strip.h>
#include <graft/composition/internal/seam_slivers.h>
#include <graft/composition/stitch.h>
#include <graft/composition/min_cut.h>
#include <graft/composition/rasterize.h>
#include <graft/composition/transition_surface.h>
#include <graft/core/internal/new_crossings.h>
#include <graft/core/mesh_report.h>
#include <graft/core/selection.h>
#include <graft/core/transform_mesh.h>
#include <graft/io/read_mesh.h>

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/Polyhedron_3.h>
#include <CGAL/boost/graph/Euler_operations.h>
#include <CGAL/boost/graph/copy_face_graph.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Side_of_triangle_mesh.h>

#include <CGAL/intersections.h>

#include <cmath>
#include <set>


using namespace graft;

namespace {

constexpr double pi = 3.14159265358979323846;

// A closed torus about the z axis through `centre` (major radius R, minor r), outward.
SurfaceMesh torus(double R, double r, std::array<double, 3> centre, int nu = 48, int nv = 24) {
  return test::to_mesh(test::torus_soup(R, r, centre, nu, nv));
}

using test::faces_where;

VoxelRaster make_raster(std::array<double, 3> lo, std::array<double, 3> hi, std::uint32_t longest) {
  VoxelRaster r;
  const double ext = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  r.grid.h = ext / longest;
  r.grid.origin = lo;
  for (int k = 0; k < 3; ++k) r.grid.dims[k] = std::max<std::uint32_t>(1, std::ceil((hi[k] - lo[k]) / r.grid.h));
  r.bits.assign(r.grid.size(), 0);
  return r;
}

// The two overlapping tori of the paper's Fig. 11, rasterized, A kept on the left, B on the right.
VoxelRaster two_tori(std::uint32_t longest) {
  // The tubes cross near (0, +-0.8); elsewhere they are at least 0.4 apart.
  const SurfaceMesh a = torus(1.0, 0.2, {-0.6, 0, 0}), b = torus(1.0, 0.2, {0.6, 0, 0});
  VoxelRaster r = make_raster({-2.1, -1.5, -0.5}, {2.1, 1.5, 0.5}, longest);
  rasterize_surface(a, faces_where(a, [](const Point_3& p) { return p.x() < -1.4; }), voxel_a, voxel_keep_a, r);
  rasterize_surface(b, faces_where(b, [](const Point_3& p) { return p.x() > 1.4; }), voxel_b, voxel_keep_b, r);
  return r;
}

// A thin capsule B inside a thick one A, coming out of A's right end: the two surfaces meet
// only where B leaves A. A is kept at its left end, B outside A. Apart from that ring the
// surfaces are over three voxels apart (at 80 voxels along x), so eq. 2's surface-voxel graph
// can separate them there for nothing.
struct NestedCapsules {
  SurfaceMesh a, b;
  std::vector<std::size_t> keep_a, keep_b;
  NestedCapsules() : a(scenes::capsule(0.25, 1.0)), b(scenes::capsule(0.1, 1.4)) {
    transform_mesh(b, Transform::translation(0.3, 0, 0));
    keep_a = faces_where(a, [](const Point_3& p) { return p.x() < -0.9; });
    keep_b = faces_where(b, [](const Point_3& p) { return p.x() > 1.45; });
  }
  VoxelRaster raster(std::uint32_t longest) const {
    VoxelRaster r = make_raster({-1.35, -0.35, -0.35}, {1.85, 0.35, 0.35}, longest);
    rasterize_surface(a, keep_a, voxel_a, voxel_keep_a, r);
    rasterize_surface(b, keep_b, voxel_b, voxel_keep_b, r);
    return r;
  }
};

}  // namespace

// The voxels a cap would cross, from the floods, are the empty voxels inside exactly one of
// the two solids (CGAL's Side_of_triangle_mesh at their centres); with them charged, the cut
// goes across the two capsules where eq. 2 slides between them, and it is the cheapest under
// its own weights, which the test evaluates by itself.
TEST(MinCut, PaysForTheCapItLeaves) {
  const NestedCapsules scene;
  const VoxelRaster r = scene.raster(80);
  const MinCutResult eq2 = min_cut(r), capped = min_cut(r, nullptr, false, 1.0f),
                     full = min_cut(r, nullptr, true, 1.0f);
  ASSERT_EQ(capped.status, CutStatus::cut);
  ASSERT_EQ(capped.outside.size(), r.bits.size());
  EXPECT_TRUE(eq2.outside.empty());
  const auto& g = r.grid;
  CGAL::Side_of_triangle_mesh<SurfaceMesh, Kernel> in_a(scene.a), in_b(scene.b);
  std::vector<char> one_solid(r.bits.size(), 0);
  std::size_t one_solid_count = 0;
  for (std::size_t v = 0; v < r.bits.size(); ++v) {
    if (r.bits[v] & (voxel_a | voxel_b)) continue;
    const auto c = g.coords(v);
    const auto lo = g.low_corner(c[0], c[1], c[2]);
    const Point_3 p(lo[0] + 0.5 * g.h, lo[1] + 0.5 * g.h, lo[2] + 0.5 * g.h);
    const bool ia = in_a(p) == CGAL::ON_BOUNDED_SIDE, ib = in_b(p) == CGAL::ON_BOUNDED_SIDE;
    ASSERT_EQ(!(capped.outside[v] & 1), ia) << "voxel " << v;
    ASSERT_EQ(!(capped.outside[v] & 2), ib) << "voxel " << v;
    one_solid[v] = ia != ib;
    one_solid_count += ia != ib;
  }
  ASSERT_GT(one_solid_count, 1000u);
  // The cost of labels under the cap weights, evaluated here: a boundary voxel with the other
  // model's surface among its 26 neighbours weighs beside_weight.
  const std::size_t k = capped.kinds[2], n = r.bits.size();
  auto beside = [&](std::size_t v) {
    const std::uint8_t other = (r.bits[v] & voxel_a) ? voxel_b : voxel_a;
    const auto c = g.coords(v);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const long x = long(c[0]) + dx, y = long(c[1]) + dy, z = long(c[2]) + dz;
          if (x < 0 || y < 0 || z < 0 || x >= long(g.dims[0]) || y >= long(g.dims[1]) || z >= long(g.dims[2])) continue;
          if (r.bits[g.index(std::uint32_t(x), std::uint32_t(y), std::uint32_t(z))] & other) return true;
        }
    return false;
  };
  std::size_t beside_count = 0;
  auto weight = [&](std::size_t v) {
    switch (voxel_kind(r.bits[v])) {
      case VoxelKind::intersection:
        return 1.0 / (10.0 * k);
      case VoxelKind::boundary:
        return beside(v) ? double(beside_weight) : 1.0;
      default:
        return one_solid[v] ? 1.0 : 1.0 / (100.0 * n * k);
    }
  };
  for (std::size_t v = 0; v < n; ++v) beside_count += voxel_kind(r.bits[v]) == VoxelKind::boundary && beside(v);
  EXPECT_GT(beside_count, 0u);  // round the ring where B leaves A
  auto cost = [&](const std::vector<std::uint8_t>& labels) {
    double c = 0;
    for (std::size_t v = 0; v < n; ++v) {
      const auto x = g.coords(v);
      for (int axis = 0; axis < 3; ++axis) {
        if (x[axis] + 1 >= g.dims[axis]) continue;
        const std::size_t q = v + (axis == 0 ? 1 : axis == 1 ? g.dims[0] : std::size_t(g.dims[0]) * g.dims[1]);
        if (labels[v] != labels[q]) c += std::min(weight(v), weight(q));
      }
    }
    return c;
  };
  EXPECT_NEAR(capped.cost, cost(capped.labels), 1e-4 * capped.cost);
  EXPECT_NEAR(full.cost, cost(full.labels), 1e-4 * full.cost);
  EXPECT_LE(capped.cost, 1.01 * full.cost);  // the surface-and-cap-voxel graph loses nothing
  EXPECT_LE(capped.cost, cost(eq2.labels));
  // The cheap cut under the cap weights goes round B where it leaves A (under one voxel edge
  // of the surfaces in all): B's part inside A is on A's side, and so is all of A but near that
  // ring. The transition surface then crosses no gap between the two.
  EXPECT_LT(capped.cost, 1.0);
  for (std::size_t v = 0; v < n; ++v) {
    const auto c = g.coords(v);
    const double x = g.origin[0] + (c[0] + 0.5) * g.h;
    if ((r.bits[v] & (voxel_a | voxel_b)) && x < 1.0) EXPECT_EQ(capped.labels[v], 0) << "voxel " << v;
  }
  test::expect_error([&] { min_cut(r, nullptr, false, -1.0f); }, ErrorCategory::invalid_argument, {"cap_cost"});
}

TEST(Rasterize, MatchesBruteForceTriangleBoxTests) {
  const SurfaceMesh m = test::to_mesh(test::sphere_soup(1.0, {0.05, -0.02, 0.03}, 12, 24));
  const auto keep = faces_where(m, [](const Point_3& p) { return p.z() > 0.5; });
  VoxelRaster r = make_raster({-1.2, -1.2, -1.2}, {1.2, 1.2, 1.2}, 13);
  rasterize_surface(m, keep, voxel_a, voxel_keep_a, r);
  std::vector<char> kept(m.number_of_faces(), 0);
  for (auto f : keep) kept[f] = 1;
  std::size_t marked = 0;
  for (std::uint32_t z = 0; z < r.grid.dims[2]; ++z)
    for (std::uint32_t y = 0; y < r.grid.dims[1]; ++y)
      for (std::uint32_t x = 0; x < r.grid.dims[0]; ++x) {
        const auto lo = r.grid.low_corner(x, y, z);
        const CGAL::Bbox_3 box(lo[0], lo[1], lo[2], lo[0] + r.grid.h, lo[1] + r.grid.h, lo[2] + r.grid.h);
        std::uint8_t want = 0;
        for (auto f : m.faces()) {
          auto h = m.halfedge(f);
          const Kernel::Triangle_3 t(m.point(m.source(h)), m.point(m.target(h)), m.point(m.target(m.next(h))));
          if (CGAL::do_intersect(t, box)) want |= voxel_a | (kept[f.idx()] ? voxel_keep_a : 0);
        }
        ASSERT_EQ(r.bits[r.grid.index(x, y, z)], want) << "voxel " << x << "," << y << "," << z;
        marked += want != 0;
      }
  EXPECT_GT(marked, 100u);
  // A second model goes into the same raster without disturbing the first's bits.
  const SurfaceMesh m2 = test::to_mesh(test::sphere_soup(0.5, {0.3, 0.3, 0.3}));
  VoxelRaster both = r;
  rasterize_surface(m2, {}, voxel_b, voxel_keep_b, both);
  for (std::size_t v = 0; v < r.bits.size(); ++v) ASSERT_EQ(both.bits[v] & (voxel_a | voxel_keep_a), r.bits[v]);
  test::expect_error([&] { rasterize_surface(m, {m.number_of_faces()}, voxel_a, voxel_keep_a, r); },
                     ErrorCategory::invalid_argument, {"out of range"});
}

TEST(MinCut, AsCheapAsTheTextbookCutOnTwoTori) {
  for (std::uint32_t longest : {32u, 48u}) {
    const VoxelRaster r = two_tori(longest);
    const MinCutResult cut = min_cut(r, nullptr, true);  // the whole grid: the same problem
    ASSERT_EQ(cut.status, CutStatus::cut);
    const test::ReferenceCut ref = test::reference_min_cut(r);
    EXPECT_NEAR(cut.cost, ref.cost, 1e-5 * ref.cost) << longest;
    // The surface-voxel cut (the default) is as cheap within 1%, and keeps the constraints.
    const MinCutResult fast = min_cut(r);
    ASSERT_EQ(fast.status, CutStatus::cut);
    EXPECT_LE(fast.cost, 1.01 * ref.cost) << longest;
    EXPECT_LT(fast.bytes_per_voxel, cut.bytes_per_voxel);
    for (std::size_t v = 0; v < r.bits.size(); ++v) {
      if (r.bits[v] & voxel_keep_a) ASSERT_EQ(fast.labels[v], 0);
      if (r.bits[v] & voxel_keep_b) ASSERT_EQ(fast.labels[v], 1);
    }
    EXPECT_NEAR(cut.flow, cut.cost, 1e-4 * cut.cost);
    EXPECT_GT(cut.kinds[2], 0u);
    // The constraints hold, and the cut crosses no boundary voxel edge: it is cheaper than one.
    for (std::size_t v = 0; v < r.bits.size(); ++v) {
      if (r.bits[v] & voxel_keep_a) ASSERT_EQ(cut.labels[v], 0);
      if (r.bits[v] & voxel_keep_b) ASSERT_EQ(cut.labels[v], 1);
    }
    // Where the cut goes through one surface only (cost 1 an edge: where the voxelized
    // intersection curve leaves a gap) it is next to the intersection, never elsewhere.
    const auto& g = r.grid;
    auto near_intersection = [&](std::size_t v) {
      const auto c = g.coords(v);
      for (int dz = -2; dz <= 2; ++dz)
        for (int dy = -2; dy <= 2; ++dy)
          for (int dx = -2; dx <= 2; ++dx) {
            const long x = long(c[0]) + dx, y = long(c[1]) + dy, z = long(c[2]) + dz;
            if (x < 0 || y < 0 || z < 0 || x >= long(g.dims[0]) || y >= long(g.dims[1]) || z >= long(g.dims[2]))
              continue;
            if (voxel_kind(r.bits[g.index(x, y, z)]) == VoxelKind::intersection) return true;
          }
      return false;
    };
    std::size_t through_one = 0;
    for (std::size_t v = 0; v < r.bits.size(); ++v) {
      const auto c = g.coords(v);
      for (int axis = 0; axis < 3; ++axis) {
        if (c[axis] + 1 >= g.dims[axis]) continue;
        const std::size_t q = v + (axis == 0 ? 1 : axis == 1 ? g.dims[0] : std::size_t(g.dims[0]) * g.dims[1]);
        if (cut.labels[v] == cut.labels[q] || voxel_kind(r.bits[v]) != VoxelKind::boundary ||
            voxel_kind(r.bits[q]) != VoxelKind::boundary)
          continue;
        ++through_one;
        EXPECT_TRUE(near_intersection(v)) << "cut edge far from the intersection at voxel " << v;
      }
    }
    EXPECT_NEAR(cut.cost, static_cast<double>(through_one), 0.5);  // the rest costs under 1 in all
    EXPECT_LT(cut.bytes_per_voxel, 40.0);
    EXPECT_GT(ref.bytes_per_voxel, 10 * cut.bytes_per_voxel);
  }
}

TEST(MinCut, ReversedConstraintsFindACutOfTheSameCost) {
  VoxelRaster r = two_tori(32);
  VoxelRaster swapped = r;
  for (auto& b : swapped.bits) {
    const std::uint8_t ka = b & voxel_keep_a, kb = b & voxel_keep_b;
    b = static_cast<std::uint8_t>((b & ~(voxel_keep_a | voxel_keep_b)) | (ka ? voxel_keep_b : 0) |
                                  (kb ? voxel_keep_a : 0));
  }
  const MinCutResult c1 = min_cut(r), c2 = min_cut(swapped);
  ASSERT_EQ(c2.status, CutStatus::cut);
  EXPECT_NEAR(c1.cost, c2.cost, 1e-5 * c1.cost);
  // The sides swap: what was kept from A is now on B's side and the reverse.
  for (std::size_t v = 0; v < r.bits.size(); ++v)
    if (r.bits[v] & (voxel_keep_a | voxel_keep_b)) ASSERT_NE(c1.labels[v], c2.labels[v]);
}

TEST(MinCut, FollowsAPluggableDistance) {
  VoxelRaster r = make_raster({0, 0, 0}, {10, 4, 4}, 10);
  std::vector<float> dist(r.grid.size(), 1.0f);
  for (std::uint32_t z = 0; z < 4; ++z)
    for (std::uint32_t y = 0; y < 4; ++y) {
      r.bits[r.grid.index(0, y, z)] = voxel_a | voxel_keep_a;
      r.bits[r.grid.index(9, y, z)] = voxel_b | voxel_keep_b;
      dist[r.grid.index(6, y, z)] = 0.01f;  // a cheap wall at x = 6
    }
  const MinCutResult cut = min_cut(r, &dist);
  ASSERT_EQ(cut.status, CutStatus::cut);
  EXPECT_NEAR(cut.cost, 16 * 0.01, 1e-6);
  for (std::uint32_t z = 0; z < 4; ++z)
    for (std::uint32_t y = 0; y < 4; ++y) {
      for (std::uint32_t x = 0; x <= 5; ++x) EXPECT_EQ(cut.labels[r.grid.index(x, y, z)], 0);
      for (std::uint32_t x = 7; x < 10; ++x) EXPECT_EQ(cut.labels[r.grid.index(x, y, z)], 1);
    }
  std::vector<float> bad(r.grid.size(), -1.0f);
  test::expect_error([&] { min_cut(r, &bad); }, ErrorCategory::invalid_argument, {"negative"});

  // Avoided voxels weigh at least avoid_distance: with the cheap wall and its neighbours
  // avoided, and a second wall at x = 3 that costs 0.5 a voxel, the cut moves there.
  std::vector<std::uint8_t> avoid(r.grid.size(), 0);
  for (std::uint32_t z = 0; z < 4; ++z)
    for (std::uint32_t y = 0; y < 4; ++y) {
      dist[r.grid.index(3, y, z)] = 0.5f;
      for (std::uint32_t x = 5; x <= 7; ++x) avoid[r.grid.index(x, y, z)] = 1;
    }
  const MinCutResult moved = min_cut(r, &dist, false, 0, &avoid);
  ASSERT_EQ(moved.status, CutStatus::cut);
  EXPECT_NEAR(moved.cost, 16 * 0.5, 1e-5);
  for (std::uint32_t z = 0; z < 4; ++z)
    for (std::uint32_t y = 0; y < 4; ++y) {
      for (std::uint32_t x = 0; x <= 2; ++x) EXPECT_EQ(moved.labels[r.grid.index(x, y, z)], 0);
      for (std::uint32_t x = 4; x < 10; ++x) EXPECT_EQ(moved.labels[r.grid.index(x, y, z)], 1);
    }
  std::vector<std::uint8_t> short_avoid(3, 0);
  test::expect_error([&] { min_cut(r, &dist, false, 0, &short_avoid); }, ErrorCategory::invalid_argument, {"avoid"});
}

TEST(MinCut, ReportsWhyItCannotCut) {
  VoxelRaster r = two_tori(20);
  EXPECT_EQ(min_cut(r).status, CutStatus::cut);
  VoxelRaster conflict = r;
  conflict.bits[37] |= voxel_keep_a | voxel_keep_b;
  const MinCutResult c = min_cut(conflict);
  EXPECT_EQ(c.status, CutStatus::conflict);
  EXPECT_EQ(c.conflict_voxel, 37u);
  VoxelRaster no_a = r;
  for (auto& b : no_a.bits) b &= ~voxel_keep_a;
  EXPECT_EQ(min_cut(no_a).status, CutStatus::no_keep_a);
  VoxelRaster apart = make_raster({0, 0, 0}, {4, 1, 1}, 4);
  apart.bits = {voxel_a | voxel_keep_a, 0, 0, voxel_b | voxel_keep_b};
  EXPECT_EQ(min_cut(apart).status, CutStatus::no_overlap);
}

TEST(TransitionSurface, IsTheVoxelSidesBetweenTheLabels) {
  // A 3x3x3 block labelled B inside A: a closed surface of 54 sides facing into B.
  VoxelGrid g;
  g.h = 0.5;
  g.origin = {1, 2, 3};
  g.dims = {7, 6, 5};
  std::vector<std::uint8_t> labels(g.size(), 0);
  for (std::uint32_t z = 1; z < 4; ++z)
    for (std::uint32_t y = 2; y < 5; ++y)
      for (std::uint32_t x = 3; x < 6; ++x) labels[g.index(x, y, z)] = 1;
  const TransitionSurface s = transition_surface(g, labels);
  EXPECT_EQ(s.quads.size(), 54u);
  SurfaceMesh m;
  transition_surface_mesh(s, m);
  const MeshReport rep = inspect_mesh(m);
  EXPECT_TRUE(rep.closed);
  EXPECT_EQ(rep.components, 1u);
  EXPECT_EQ(m.number_of_faces(), 108u);
  EXPECT_NEAR(CGAL::Polygon_mesh_processing::volume(m), -27 * 0.125, 1e-12);  // faces point into B
  // A wall across the grid: an open sheet on one plane, facing +x (from A to B).
  std::vector<std::uint8_t> halves(g.size(), 0);
  for (std::size_t v = 0; v < g.size(); ++v) halves[v] = g.coords(v)[0] >= 4;
  const TransitionSurface w = transition_surface(g, halves);
  EXPECT_EQ(w.quads.size(), 30u);
  for (const auto& q : w.quads) {
    for (auto i : q) EXPECT_DOUBLE_EQ(w.points[i][0], 1 + 4 * 0.5);
    const auto &a = w.points[q[0]], &b = w.points[q[1]], &c = w.points[q[2]];
    const double nx = (b[1] - a[1]) * (c[2] - a[2]) - (b[2] - a[2]) * (c[1] - a[1]);
    EXPECT_GT(nx, 0);
  }
  test::expect_error([&] { transition_surface(g, {}); }, ErrorCategory::invalid_argument, {"label"});
}

namespace {

// Distances from points to a mesh's surface.
class SurfaceDistance {
 public:
  explicit SurfaceDistance(const SurfaceMesh& m) : mesh_(m), tree_(faces(mesh_).first, faces(mesh_).second, mesh_) {
    tree_.accelerate_distance_queries();
  }
  double operator()(const Point_3& p) const { return std::sqrt(tree_.squared_distance(p)); }

 private:
  using Primitive = CGAL::AABB_face_graph_triangle_primitive<SurfaceMesh>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
  SurfaceMesh mesh_;
  Tree tree_;
};

// Two tori of the same shape, one shifted by a quarter of its tube radius and meshed
// differently: overlapping surfaces that cross each other, as two scans of one object would.
using test::Tori;

// Checks what compose() guarantees for closed inputs; returns the report.
MeshReport expect_valid_composition(const SurfaceMesh& out, const ComposeResult& r, const SurfaceMesh& a,
                                    const SurfaceMesh& b) {
  EXPECT_EQ(r.status, ComposeStatus::composed) << r.message;
  InspectOptions io;
  io.self_intersections = true;
  const MeshReport rep = inspect_mesh(out, io);
  EXPECT_TRUE(rep.closed);
  EXPECT_TRUE(rep.manifold());
  EXPECT_EQ(rep.self_intersections.value_or(1), 0u);
  EXPECT_EQ(r.open_loops, 0u);
  EXPECT_TRUE(CGAL::Polygon_mesh_processing::is_outward_oriented(out));
  EXPECT_EQ(r.face_origin.size(), out.number_of_faces());
  const SurfaceDistance da(a), db(b);
  const double diag = std::sqrt(3.0) * r.grid.h;
  double worst = 0;
  for (auto v : out.vertices()) worst = std::max(worst, std::min(da(out.point(v)), db(out.point(v))));
  EXPECT_LE(worst, diag);
  return rep;
}

}  // namespace

TEST(Compose, TwoToriMakeOneTorus) {
  const Tori t;
  ComposeOptions opt;
  opt.resolution = 64;
  opt.keep_surface = true;
  SurfaceMesh out;
  const ComposeResult r = compose(t.a, t.left_a(), t.b, t.right_b(), opt, out);
  const MeshReport rep = expect_valid_composition(out, r, t.a, t.b);
  EXPECT_EQ(rep.components, 1u);
  EXPECT_EQ(rep.genus.value_or(-1), 1);
  EXPECT_EQ(r.seam_loops, 2u);
  // The seam lies where the tori meet: its vertices are near both surfaces.
  const SurfaceDistance da(t.a), db(t.b);
  for (auto f : out.faces()) {
    if (r.face_origin[f.idx()] != FaceOrigin::seam) continue;
    for (auto v : CGAL::vertices_around_face(out.halfedge(f), out)) {
      EXPECT_LE(da(out.point(v)), 3 * r.grid.h);
      EXPECT_LE(db(out.point(v)), 3 * r.grid.h);
    }
  }
  // The left of A and the right of B are in, each as given.
  EXPECT_NEAR(rep.bbox_min[0], -1.2, 0.01);
  EXPECT_NEAR(rep.bbox_max[0], 1.25, 0.01);
  EXPECT_GT(r.transition_surface.number_of_faces(), 0u);
}

TEST(Compose, ReversedConstraintsGiveTheOtherHalves) {
  const Tori t;
  ComposeOptions opt;
  opt.resolution = 64;
  SurfaceMesh one, other;
  const ComposeResult r1 = compose(t.a, t.left_a(), t.b, t.right_b(), opt, one);
  const ComposeResult r2 = compose(t.a, t.right_a(), t.b, t.left_b(), opt, other);
  const MeshReport rep = expect_valid_composition(other, r2, t.a, t.b);
  EXPECT_EQ(rep.genus.value_or(-1), 1);
  // Now A gives the right and B the left: the extremes swap models.
  EXPECT_NEAR(rep.bbox_min[0], -1.15, 0.01);
  EXPECT_NEAR(rep.bbox_max[0], 1.2, 0.01);
  // Faces of A in one result are where B's are in the other (complementary halves).
  double xa1 = 0, xa2 = 0;
  std::size_t na1 = 0, na2 = 0;
  for (auto f : one.faces())
    if (r1.face_origin[f.idx()] == FaceOrigin::a) xa1 += one.point(one.target(one.halfedge(f))).x(), ++na1;
  for (auto f : other.faces())
    if (r2.face_origin[f.idx()] == FaceOrigin::a) xa2 += other.point(other.target(other.halfedge(f))).x(), ++na2;
  EXPECT_LT(xa1 / na1, -0.3);
  EXPECT_GT(xa2 / na2, 0.3);
}

TEST(Compose, ResolutionsAgreeUpToTheVoxelSize) {
  const Tori t;
  SurfaceMesh coarse, fine;
  ComposeOptions o1, o2;
  o1.resolution = 40;
  o2.resolution = 64;
  const ComposeResult r1 = compose(t.a, t.left_a(), t.b, t.right_b(), o1, coarse);
  const ComposeResult r2 = compose(t.a, t.left_a(), t.b, t.right_b(), o2, fine);
  expect_valid_composition(coarse, r1, t.a, t.b);
  expect_valid_composition(fine, r2, t.a, t.b);
  const SurfaceDistance dc(coarse), df(fine);
  for (auto v : fine.vertices()) EXPECT_LE(dc(fine.point(v)), 2 * r1.grid.h);
  for (auto v : coarse.vertices()) EXPECT_LE(df(coarse.point(v)), 2 * r1.grid.h);
}

TEST(Compose, ATransitionVolumeHoldsTheSeam) {
  const Tori t;
  ComposeOptions opt;
  opt.resolution = 48;
  opt.volume = std::array<double, 6>{-0.3, -1.5, -0.5, 0.3, 1.5, 0.5};  // a slab across the middle
  SurfaceMesh out;
  const ComposeResult r = compose(t.a, t.left_a(), t.b, t.right_b(), opt, out);
  ASSERT_EQ(r.status, ComposeStatus::composed) << r.message;
  // Outside the slab each side keeps its own model, joined inside it: still one torus.
  const MeshReport rep = expect_valid_composition(out, r, t.a, t.b);
  EXPECT_EQ(rep.genus.value_or(-1), 1);
  EXPECT_EQ(r.seam_loops, 2u);
  for (auto f : out.faces()) {
    if (r.face_origin[f.idx()] != FaceOrigin::seam) continue;
    for (auto v : CGAL::vertices_around_face(out.halfedge(f), out)) {
      const auto& p = out.point(v);
      EXPECT_TRUE(p.x() >= -0.3 - 1e-9 && p.x() <= 0.3 + 1e-9) << p;
    }
  }
}

TEST(Compose, SaysWhenItCannot) {
  const Tori t;
  ComposeOptions opt;
  opt.resolution = 32;
  SurfaceMesh out;
  SurfaceMesh far = t.b;
  for (auto v : far.vertices()) far.point(v) = far.point(v) + Kernel::Vector_3(10, 0, 0);
  // (far apart, the union's box is mostly empty: cut it coarsely)
  EXPECT_EQ(compose(t.a, t.left_a(), far, t.right_b(), opt, out).status, ComposeStatus::no_overlap);
  EXPECT_EQ(out.number_of_faces(), 0u);
  // Both models kept where they cross: the constraints conflict.
  const auto all_a = faces_where(t.a, [](const Point_3&) { return true; });
  const auto all_b = faces_where(t.b, [](const Point_3&) { return true; });
  const ComposeResult c = compose(t.a, all_a, t.b, all_b, opt, out);
  EXPECT_EQ(c.status, ComposeStatus::conflict);
  EXPECT_NE(c.message.find("around ("), std::string::npos);
  test::expect_error([&] { compose(t.a, {}, t.b, t.right_b(), opt, out); }, ErrorCategory::invalid_argument, {"keep"});
  ComposeOptions tiny;
  tiny.memory_budget = 100;  // no grid fits: an error, not a hang
  test::expect_error([&] { compose(t.a, t.left_a(), t.b, t.right_b(), tiny, out); }, ErrorCategory::resource_limit,
                     {"budget"});
  ComposeOptions huge;
  huge.resolution = 5000;
  test::expect_error([&] { compose(t.a, t.left_a(), t.b, t.right_b(), huge, out); }, ErrorCategory::resource_limit,
                     {"MiB"});
}

TEST(Compose, WithoutStitchingGivesTheTwoClippedModels) {
  const Tori t;
  ComposeOptions opt;
  opt.resolution = 64;
  opt.stitch = false;
  SurfaceMesh a, b;
  const ComposeResult r = compose(t.a, t.left_a(), t.b, t.right_b(), opt, a, &b);
  ASSERT_EQ(r.status, ComposeStatus::composed);
  const MeshReport ra = inspect_mesh(a), rb = inspect_mesh(b);
  EXPECT_EQ(ra.border_loops, 2u);
  EXPECT_EQ(rb.border_loops, 2u);
  EXPECT_TRUE(ra.manifold() && rb.manifold());
  // Constrained faces are untouched: each kept face of A and of B is in its clipped model with
  // the same three corners, bit for bit, in the same cyclic order.
  auto corners = [](const SurfaceMesh& m, SurfaceMesh::Face_index f) {
    std::vector<Point_3> c;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) c.push_back(m.point(v));
    std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
    return c;
  };
  auto contains_all = [&](const SurfaceMesh& clipped, const SurfaceMesh& model, const std::vector<std::size_t>& keep) {
    std::set<std::vector<Point_3>> have;
    for (auto f : clipped.faces()) have.insert(corners(clipped, f));
    std::size_t found = 0;
    for (auto f : keep)
      found += have.count(corners(model, SurfaceMesh::Face_index(static_cast<SurfaceMesh::size_type>(f))));
    return found;
  };
  EXPECT_EQ(contains_all(a, t.a, t.left_a()), t.left_a().size());
  EXPECT_EQ(contains_all(b, t.b, t.right_b()), t.right_b().size());
}

namespace {
// Pairs of intersecting faces of a composition that the inputs did not have: any pair with a
// seam face, or a face of A against a face of B.
std::size_t new_self_intersections(const SurfaceMesh& out, const ComposeResult& r) {
  std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> pairs;
  CGAL::Polygon_mesh_processing::self_intersections(out, std::back_inserter(pairs));
  std::size_t fresh = 0;
  for (const auto& [f, g] : pairs) {
    const FaceOrigin a = r.face_origin[f.idx()], b = r.face_origin[g.idx()];
    fresh += a == FaceOrigin::seam || b == FaceOrigin::seam || a != b;
  }
  return fresh;
}
}  // namespace

namespace {
// Composes at `res` voxels along the longest side and checks what compose() guarantees for
// closed inputs that pair up: one closed, manifold, outward piece, nothing left open, no
// self-intersections the inputs did not have. Returns the output's report.
MeshReport expect_one_closed_piece(const SurfaceMesh& a, const std::vector<std::size_t>& keep_a, const SurfaceMesh& b,
                                   const std::vector<std::size_t>& keep_b, std::uint32_t res,
                                   SurfaceMesh* composed = nullptr, ComposeResult* result = nullptr) {
  ComposeOptions opt;
  opt.resolution = res;
  SurfaceMesh out;
  const ComposeResult r = compose(a, keep_a, b, keep_b, opt, out);
  EXPECT_EQ(r.status, ComposeStatus::composed) << r.message;
  const MeshReport rep = inspect_mesh(out);
  EXPECT_TRUE(rep.closed) << res;
  EXPECT_TRUE(rep.manifold()) << res;
  EXPECT_EQ(rep.components, 1u) << res;
  EXPECT_EQ(r.open_loops, 0u) << res;
  EXPECT_TRUE(CGAL::Polygon_mesh_processing::is_outward_oriented(out)) << res;
  EXPECT_EQ(new_self_intersections(out, r), 0u) << res;
  EXPECT_EQ(r.new_self_intersections, 0u) << res;
  if (composed) *composed = out;
  if (result) *result = r;
  return rep;
}

// A face's corners, rotated to start at the smallest: equal for the same triangle, same orientation.
std::vector<Point_3> corners_of(const SurfaceMesh& m, SurfaceMesh::Face_index f) {
  std::vector<Point_3> c;
  for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) c.push_back(m.point(v));
  std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
  return c;
}

// How many of the faces `keep` of `model` are in `out`, corners bit for bit, tagged `origin`.
std::size_t kept_faces_found(const SurfaceMesh& out, const ComposeResult& r, const SurfaceMesh& model,
                             const std::vector<std::size_t>& keep, FaceOrigin origin,
                             std::vector<Point_3>* missing = nullptr) {
  std::set<std::vector<Point_3>> have;
  for (auto f : out.faces())
    if (r.face_origin[f.idx()] == origin) have.insert(corners_of(out, f));
  std::size_t found = 0;
  for (auto f : keep) {
    const auto c = corners_of(model, SurfaceMesh::Face_index(static_cast<SurfaceMesh::size_type>(f)));
    const bool in = have.count(c) > 0;
    found += in;
    if (!in && missing) missing->push_back(CGAL::centroid(c[0], c[1], c[2]));
  }
  return found;
}

// The distance from p to the nearest corner of the faces `keep` of `model`.
double distance_to_kept(const Point_3& p, const SurfaceMesh& model, const std::vector<std::size_t>& keep) {
  double best = std::numeric_limits<double>::infinity();
  for (auto f : keep)
    for (auto v : CGAL::vertices_around_face(model.halfedge(SurfaceMesh::Face_index(static_cast<SurfaceMesh::size_type>(f))), model))
      best = std::min(best, std::sqrt(CGAL::squared_distance(p, model.point(v))));
  return best;
}
}  // namespace

TEST(Compose, ACowsHeadOnABull) {
  SurfaceMesh cow, bull;
  read_mesh(test::sample("cow.off"), cow);
  read_mesh(test::sample("bull.off"), bull);
  const auto head = select_faces(cow, parse_selection("box:0.3,-1,-1,1,1,1"));
  const auto body = select_faces(bull, parse_selection("box:0,-1,-1,1,1,1"));  // its rear, before turning
  transform_mesh(bull, parse_transform("mirror:1,0,0"));                       // now facing +x, as the cow
  // At 96 voxels the cut goes where the bull's chest is far from the cow's neck and the result
  // is `capped` (Compose.FlawedResultsHaveTheirOwnStatus).
  for (std::uint32_t res : {64u}) {
    const MeshReport rep = expect_one_closed_piece(cow, head, bull, body, res);
    EXPECT_EQ(rep.genus.value_or(-1), 0);
    // The head is the cow's and the hind legs are the bull's, where each was.
    EXPECT_NEAR(rep.bbox_max[0], 0.5, 1e-6);
    EXPECT_NEAR(rep.bbox_min[0], -0.5, 1e-6);
  }
}

namespace {
// An indexed triangle set as a mesh; false when it is not a valid polygon mesh.
bool soup_mesh(const std::vector<std::array<double, 3>>& points, const std::vector<std::array<std::uint32_t, 3>>& tris,
               SurfaceMesh& m) {
  std::vector<Point_3> pts;
  for (const auto& p : points) pts.emplace_back(p[0], p[1], p[2]);
  std::vector<std::vector<std::size_t>> polys;
  for (const auto& t : tris) polys.push_back({t[0], t[1], t[2]});
  if (!CGAL::Polygon_mesh_processing::is_polygon_soup_a_polygon_mesh(polys)) return false;
  CGAL::Polygon_mesh_processing::polygon_soup_to_polygon_mesh(pts, polys, m);
  return true;
}

// Labels of a grid split by the plane x = x0 (0 below, 1 above), x0 on a voxel side.
std::vector<std::uint8_t> half_space_labels(const VoxelGrid& g, std::uint32_t x0) {
  std::vector<std::uint8_t> l(g.size());
  for (std::size_t v = 0; v < g.size(); ++v) l[v] = g.coords(v)[0] >= x0;
  return l;
}
}  // namespace

TEST(Clip, CutsAtTheVoxelSideWithOneVertexPerEdge) {
  const SurfaceMesh sphere = test::to_mesh(test::sphere_soup(1.0, {0.013, 0.007, 0.002}, 24, 48));
  VoxelRaster r = make_raster({-1.2, -1.2, -1.2}, {1.2, 1.2, 1.2}, 24);
  const std::uint32_t x0 = 12;  // the plane x = origin + 12 h = 0
  const double plane = r.grid.origin[0] + x0 * r.grid.h;
  const auto labels = half_space_labels(r.grid, x0);
  const ClippedPart low = clip_to_label(sphere, r.grid, labels, 0);
  std::size_t on_plane = 0;
  for (std::size_t i = 0; i < low.points.size(); ++i) {
    if (low.on_cut[i]) {
      EXPECT_NEAR(low.points[i][0], plane, 1e-12);
      ++on_plane;
    } else {
      EXPECT_LT(low.points[i][0], plane + 1e-12);
    }
  }
  // One new vertex per mesh edge that crosses the plane (shared by its two faces).
  std::size_t crossing = 0;
  for (auto e : sphere.edges()) {
    const double xa = sphere.point(sphere.vertex(e, 0)).x(), xb = sphere.point(sphere.vertex(e, 1)).x();
    crossing += (xa < plane) != (xb < plane);
  }
  EXPECT_EQ(on_plane, crossing);
  SurfaceMesh m;
  ASSERT_TRUE(soup_mesh(low.points, low.triangles, m));
  const MeshReport rep = inspect_mesh(m);
  EXPECT_EQ(rep.border_loops, 1u);
  EXPECT_TRUE(rep.manifold());
  // The kept area is that of the zone below the plane: a fraction (1 - 0.013) / 2 of the sphere.
  EXPECT_NEAR(rep.area, inspect_mesh(sphere).area * (1 - 0.013) / 2, 0.01);
}

TEST(Stitch, ZipsTwoHalvesIntoOneClosedMesh) {
  // Two differently meshed spheres of nearly the same size, each clipped to its half.
  const SurfaceMesh a = test::to_mesh(test::sphere_soup(1.0, {0, 0, 0}, 24, 48));
  const SurfaceMesh b = test::to_mesh(test::sphere_soup(1.005, {0.004, 0, 0}, 20, 40));
  VoxelRaster r = make_raster({-1.2, -1.2, -1.2}, {1.2, 1.2, 1.2}, 24);
  const auto labels = half_space_labels(r.grid, 12);
  const ClippedPart ca = clip_to_label(a, r.grid, labels, 0), cb = clip_to_label(b, r.grid, labels, 1);
  StitchOptions so;
  so.pair_distance = 3 * r.grid.h;
  so.smooth_distance = 1.5 * r.grid.h;
  const StitchedMesh s = stitch(ca, cb, so);
  EXPECT_EQ(s.paired_loops, 1u);
  EXPECT_EQ(s.unpaired_loops, 0u);
  SurfaceMesh m;
  ASSERT_TRUE(soup_mesh(s.points, s.triangles, m));
  InspectOptions io;
  io.self_intersections = true;
  const MeshReport rep = inspect_mesh(m, io);
  EXPECT_TRUE(rep.closed);
  EXPECT_EQ(rep.genus.value_or(-1), 0);
  EXPECT_EQ(rep.self_intersections.value_or(1), 0u);
  EXPECT_TRUE(CGAL::Polygon_mesh_processing::is_outward_oriented(m));
  EXPECT_NEAR(rep.volume.value_or(0), 4.0 / 3 * 3.14159265358979, 0.1);
  std::size_t seam = 0, loop_edges = 0;
  for (auto o : s.origin) seam += o == FaceOrigin::seam;
  for (auto c : ca.on_cut) loop_edges += c;
  for (auto c : cb.on_cut) loop_edges += c;
  EXPECT_EQ(seam, loop_edges);  // one triangle per border edge of either loop
}

TEST(MinCut, SurfaceVoxelCutIsAsCheapOnARealPair) {
  SurfaceMesh cow, bull;
  read_mesh(test::sample("cow.off"), cow);
  read_mesh(test::sample("bull.off"), bull);
  transform_mesh(bull, parse_transform("mirror:1,0,0"));
  VoxelRaster r = make_raster({-0.55, -0.4, -0.45}, {0.55, 0.4, 0.45}, 40);
  rasterize_surface(cow, select_faces(cow, parse_selection("box:0.3,-1,-1,1,1,1")), voxel_a, voxel_keep_a, r);
  rasterize_surface(bull, select_faces(bull, parse_selection("box:-1,-1,-1,0,1,1")), voxel_b, voxel_keep_b, r);
  const MinCutResult fast = min_cut(r);
  ASSERT_EQ(fast.status, CutStatus::cut);
  const test::ReferenceCut ref = test::reference_min_cut(r);
  EXPECT_LE(fast.cost, 1.01 * ref.cost);
  EXPECT_GE(fast.cost, (1 - 1e-5) * ref.cost);  // and not below the true minimum
}

TEST(Compose, ACentaurFromTheManAndTheCow) {
  SurfaceMesh man, cow;
  read_mesh(test::sample("man.off"), man);
  read_mesh(test::sample("cow.off"), cow);
  const auto torso = select_faces(man, parse_selection("box:-1,-1,0.1,1,1,1"));      // above his waist
  auto body = select_faces(cow, parse_selection("box:-0.6,-0.4,-0.3,0.1,0.4,0.3"));  // hind half
  const auto legs = select_faces(cow, parse_selection("box:-0.6,-0.4,-0.3,0.6,-0.15,0.3"));
  body.insert(body.end(), legs.begin(), legs.end());
  std::sort(body.begin(), body.end());
  body.erase(std::unique(body.begin(), body.end()), body.end());
  // Stand him up (+y), facing +x like the cow, waist in the cow's back.
  transform_mesh(man, parse_transform("rotate:1,0,0,-90;rotate:0,1,0,90;scale:0.7;translate:0.15,0.16,0"));
  const MeshReport rm = inspect_mesh(man), rc = inspect_mesh(cow);
  ASSERT_GT(rm.bbox_max[1], rc.bbox_max[1] - 0.2);  // his head is about as high as the cow's
  // At 64 voxels the old zipped seam folded (9 crossing pairs); joined on the transition
  // surface it is clean at both resolutions.
  for (std::uint32_t res : {64u, 96u}) {
    SCOPED_TRACE(res);
    SurfaceMesh out;
    ComposeResult r;
    const MeshReport rep = expect_one_closed_piece(man, torso, cow, body, res, &out, &r);
    ASSERT_EQ(r.status, ComposeStatus::composed) << r.message;
    // Both models contribute: every kept face of each is in the result, unchanged and tagged
    // with its model, and the seam joins them.
    std::size_t from_a = 0, from_b = 0, seam = 0;
    for (auto o : r.face_origin) from_a += o == FaceOrigin::a, from_b += o == FaceOrigin::b, seam += o == FaceOrigin::seam;
    EXPECT_GE(from_a, torso.size());
    EXPECT_GE(from_b, body.size());
    EXPECT_GT(seam, 0u);
    EXPECT_EQ(from_a + from_b + seam, out.number_of_faces());
    // Unchanged, except where constrained faces of the two models come within two voxels of
    // each other (at 64 voxels, his waist on the cow's back): there the surface may cut them.
    std::vector<Point_3> missing_a, missing_b;
    kept_faces_found(out, r, man, torso, FaceOrigin::a, &missing_a);
    kept_faces_found(out, r, cow, body, FaceOrigin::b, &missing_b);
    for (const auto& p : missing_a) EXPECT_LE(distance_to_kept(p, cow, body), 2 * std::sqrt(3.0) * r.grid.h);
    for (const auto& p : missing_b) EXPECT_LE(distance_to_kept(p, man, torso), 2 * std::sqrt(3.0) * r.grid.h);
    if (res == 96u) EXPECT_TRUE(missing_a.empty() && missing_b.empty());
    // The top of the man's head is there, and so are the cow's tail and hooves; nothing of
    // the man is below the cow's back (his legs, inside the cow, are cut away).
    double man_top = -1e300, man_bottom = 1e300;
    for (auto f : out.faces())
      if (r.face_origin[f.idx()] == FaceOrigin::a)
        for (auto v : CGAL::vertices_around_face(out.halfedge(f), out))
          man_top = std::max(man_top, out.point(v).y()), man_bottom = std::min(man_bottom, out.point(v).y());
    EXPECT_EQ(man_top, rm.bbox_max[1]);
    EXPECT_GT(man_bottom, rm.bbox_min[1] + 0.2);  // feet at -0.19; he meets the cow's back at about 0.1
    EXPECT_NEAR(rep.bbox_min[0], rc.bbox_min[0], 1e-9);
    EXPECT_NEAR(rep.bbox_min[1], rc.bbox_min[1], 1e-9);
  }
}

// Same input, same output with 1, 2 and 4 threads: Threads.ComposeGivesTheSameMesh (test_pipelines.cpp).

TEST(Compose, KeepIndicesFollowFacesOrderEvenWithRemovedElements) {
  const Tori t;
  // The same torus A with a removed triangle in front of its faces (garbage not collected).
  SurfaceMesh a;
  const auto p0 = a.add_vertex(Point_3(5, 5, 5)), p1 = a.add_vertex(Point_3(6, 5, 5)),
             p2 = a.add_vertex(Point_3(5, 6, 5));
  const auto extra = a.add_face(p0, p1, p2);
  std::vector<SurfaceMesh::Vertex_index> map;
  for (auto v : t.a.vertices()) map.push_back(a.add_vertex(t.a.point(v)));
  for (auto f : t.a.faces()) {
    std::vector<SurfaceMesh::Vertex_index> poly;
    for (auto v : CGAL::vertices_around_face(t.a.halfedge(f), t.a)) poly.push_back(map[v.idx()]);
    a.add_face(poly);
  }
  CGAL::Euler::remove_face(a.halfedge(extra), a);
  ASSERT_TRUE(a.has_garbage());
  ComposeOptions opt;
  opt.resolution = 40;
  SurfaceMesh plain, with_garbage;
  const ComposeResult r1 = compose(t.a, t.left_a(), t.b, t.right_b(), opt, plain);
  const ComposeResult r2 = compose(a, t.left_a(), t.b, t.right_b(), opt, with_garbage);
  ASSERT_EQ(r2.status, ComposeStatus::composed);
  EXPECT_EQ(r1.cut_cost, r2.cut_cost);
  EXPECT_EQ(plain.number_of_faces(), with_garbage.number_of_faces());
  EXPECT_DOUBLE_EQ(inspect_mesh(plain).area, inspect_mesh(with_garbage).area);
}

namespace {
std::size_t crossing_pairs(const SurfaceMesh& m) {
  std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> pairs;
  CGAL::Polygon_mesh_processing::self_intersections(faces(m), m, std::back_inserter(pairs));
  return pairs.size();
}

}  // namespace

// A result that breaks the guarantee is not `composed`: it keeps the result in `out` and says
// what is wrong, with counts an independent check on `out` agrees with.
// The nested capsules composed: B comes out of A's end, as a union would have it; and CGAL's
// hand with a copy turned by 20 degrees (the compose family's case), which eq. 2 cuts between
// the two surfaces where they are a few voxels apart (capped), and the cap weights across.
namespace {
// A sample model and a copy of it turned about an axis through the origin, with the faces of
// each in a box (the compose family's cases: kept at the two ends).
struct TurnedCopy {
  SurfaceMesh a, b;
  std::vector<std::size_t> keep_a, keep_b;
};
TurnedCopy turned_copy(const std::string& file, const std::array<double, 3>& axis, double degrees,
                       const std::string& box_a, const std::string& box_b) {
  TurnedCopy t;
  read_mesh(test::sample(file), t.a);
  t.b = t.a;
  transform_mesh(t.b, Transform::rotation(axis[0], axis[1], axis[2], degrees, {0, 0, 0}));
  t.keep_a = select_faces(t.a, parse_selection(box_a));
  t.keep_b = select_faces(t.a, parse_selection(box_b));
  return t;
}
}  // namespace

TEST(Compose, CutsAcrossWhereEq2SlidesBetweenTheSurfaces) {
  const NestedCapsules scene;
  SurfaceMesh out;
  const MeshReport rep = expect_one_closed_piece(scene.a, scene.keep_a, scene.b, scene.keep_b, 80, &out);
  const double area = CGAL::Polygon_mesh_processing::area(out);
  // A's area and that of B's part outside A (x > 1.229: its cylinder to x = 1.7, then a cap).
  const double a_area = CGAL::Polygon_mesh_processing::area(scene.a);
  const double b_out = 2 * pi * 0.1 * (1.7 - 1.229) + 2 * pi * 0.1 * 0.1, hole = pi * 0.1 * 0.1;
  EXPECT_NEAR(area, a_area + b_out - hole, 0.03 * a_area);
  EXPECT_NEAR(rep.bbox_max[0], 1.8, 1e-3);

  const TurnedCopy t = turned_copy("hand.off", {0.42184870438598021, -0.9066662399184553, 0}, 20,
                                    "box:-0.4542,-0.4147,-0.5156,0.4542,0.4147,-0.2",
                                    "box:-0.4542,-0.4147,0.2,0.4542,0.4147,0.5156");
  const SurfaceMesh &hand = t.a, &turned = t.b;
  const auto &wrist = t.keep_a, &fingers = t.keep_b;
  // The seam as the transition surface's own triangles (points in every voxel it crosses),
  // which is what the cap cost charges for: eq. 2 leaves caps of them over 1% of the vertices.
  ComposeOptions paper;
  paper.cap_cost = 0;
  paper.seam_strips = false;
  const ComposeResult slid = compose(hand, wrist, turned, fingers, paper, out);
  EXPECT_EQ(slid.status, ComposeStatus::capped) << to_string(slid.status) << " " << slid.message;
  ComposeOptions charged;
  charged.seam_strips = false;
  const ComposeResult across = compose(hand, wrist, turned, fingers, charged, out);
  EXPECT_EQ(across.status, ComposeStatus::composed) << across.message;
  EXPECT_LT(across.cap_points, slid.cap_points / 4);
  EXPECT_TRUE(CGAL::is_closed(out));
  EXPECT_EQ(across.new_self_intersections, 0u);
  EXPECT_EQ(new_self_intersections(out, across), 0u);
  ComposeOptions bad;
  bad.cap_cost = -1;
  test::expect_error([&] { compose(scene.a, scene.keep_a, scene.b, scene.keep_b, bad, out); },
                     ErrorCategory::invalid_argument, {"cap_cost"});
}

TEST(Compose, ATurnedCopyIsJoinedWhereTheSurfacesLieBeside) {
  // The blobby with copies of itself turned by about 40 degrees about axes across its length,
  // kept at its two ends: no cut meets both surfaces all round, and where they part the cut
  // crosses the surface of one model only. Charged the same whether the other surface is a
  // voxel away or three, the cut went where the transition surface left caps over 1% of the
  // vertices (54 on the first turn); with a boundary voxel beside the other surface weighing
  // less, the seam follows both models.
  SurfaceMesh blobby;
  read_mesh(test::sample("blobby.off"), blobby);
  const auto left = select_faces(blobby, parse_selection("box:-0.502,-0.236,-0.209,-0.2474,0.246,0.211"));
  const auto right = select_faces(blobby, parse_selection("box:0.0772,-0.236,-0.209,0.331,0.246,0.211"));
  const Point_3 centre(-0.0850875, 0.0049395, 0.0007645);
  for (const auto& [ay, az, deg] : {std::array<double, 3>{-0.42, -0.9075, 40}, std::array<double, 3>{-0.3, -0.954, 36}}) {
    SurfaceMesh turned = blobby, out;
    transform_mesh(turned, Transform::rotation(0, ay, az, deg, {centre.x(), centre.y(), centre.z()}));
    const ComposeResult r = compose(blobby, left, turned, right, ComposeOptions(), out);
    EXPECT_EQ(r.status, ComposeStatus::composed) << deg << ": " << r.message;
    EXPECT_LT(100 * r.cap_points, out.number_of_vertices()) << deg;
    const MeshReport rep = inspect_mesh(out);
    EXPECT_TRUE(rep.closed && rep.manifold()) << deg;
    EXPECT_EQ(rep.components, 1u) << deg;
    EXPECT_EQ(new_self_intersections(out, r), 0u) << deg;
  }
}

TEST(Compose, ANearlyCoincidentCopyGivesOneModel) {
  // The cow with a copy of itself moved by 1e-4, kept at opposite ends: one closed cow, not
  // two layers (the old zipper left 3030 crossing pairs and two pieces).
  SurfaceMesh cow;
  read_mesh(test::sample("cow.off"), cow);
  SurfaceMesh moved = cow;
  transform_mesh(moved, Transform::translation(1e-4, 0, 0));
  const auto head = faces_where(cow, [](const Point_3& p) { return p.x() > 0.2; });
  const auto tail = faces_where(cow, [](const Point_3& p) { return p.x() < -0.2; });
  SurfaceMesh out;
  const ComposeResult r = compose(cow, tail, moved, head, ComposeOptions(), out);
  ASSERT_EQ(r.status, ComposeStatus::composed) << r.message;
  EXPECT_TRUE(r.exact_seam);
  const MeshReport rep = inspect_mesh(out);
  EXPECT_TRUE(rep.closed);
  EXPECT_TRUE(rep.manifold());
  EXPECT_EQ(rep.components, 1u);
  EXPECT_EQ(new_self_intersections(out, r), 0u);
  // One layer: the area is the cow's (two layers would double it).
  namespace PMP = CGAL::Polygon_mesh_processing;
  EXPECT_NEAR(PMP::area(out), PMP::area(cow), 1e-3 * PMP::area(cow));
  EXPECT_TRUE(CGAL::Polygon_mesh_processing::is_outward_oriented(out));
}

TEST(Compose, CutsAwayFromWhereAModelCrossesItself) {
  // The man crosses himself in 848 pairs of faces (his arms go into his hips). With a copy
  // turned by 20 or 30 degrees about an axis across him, kept at his two ends, the first cut
  // goes through such a place, where CGAL's corefinement cannot cut him; the cut made again
  // round those places is joined exactly: one closed piece, no crossing the man did not have.
  SurfaceMesh man;
  read_mesh(test::sample("man.off"), man);
  const auto feet = faces_where(man, [](const Point_3& p) { return p.z() < -0.2; });
  const auto head_end = faces_where(man, [](const Point_3& p) { return p.z() > 0.2; });
  ASSERT_GT(crossing_pairs(man), 0u);
  for (const auto& [ax, ay, deg] : {std::array<double, 3>{0.11709623279494111, 0.99312057287382427, 20},
                                    std::array<double, 3>{-0.46598425848416497, 0.88479301016958933, 30}}) {
    SurfaceMesh turned = man, out;
    transform_mesh(turned, Transform::rotation(ax, ay, 0, deg, {0, 0, 0}));
    const ComposeResult r = compose(man, feet, turned, head_end, ComposeOptions(), out);
    EXPECT_EQ(r.status, ComposeStatus::composed) << deg << ": " << r.message;
    EXPECT_TRUE(r.exact_seam) << deg;
    EXPECT_TRUE(r.cut_avoided_crossings) << deg;
    EXPECT_GT(r.crossing_input_faces, 0u) << deg;
    const MeshReport rep = inspect_mesh(out);
    EXPECT_TRUE(rep.closed && rep.manifold()) << deg;
    EXPECT_EQ(rep.components, 1u) << deg;
    EXPECT_EQ(new_self_intersections(out, r), 0u) << deg;
    EXPECT_EQ(r.new_self_intersections, 0u) << deg;
  }
}

TEST(Compose, TwoSheetsOfAModelTouchingStayApart) {
  // diplodocus.off is closed and manifold, but two of its sheets touch at two places, each
  // sheet with its own vertex there. Composed with a copy turned by 20 degrees, kept at its two
  // ends, the result keeps those vertices apart (merged by their place, the surface was pinched
  // and came out with two open loops).
  SurfaceMesh d;
  read_mesh(test::sample("diplodocus.off"), d);
  const MeshReport in = inspect_mesh(d);
  ASSERT_TRUE(in.closed && in.manifold());
  std::map<std::array<double, 3>, int> at;
  for (auto v : d.vertices()) ++at[{d.point(v).x(), d.point(v).y(), d.point(v).z()}];
  std::size_t shared = 0;
  for (const auto& [p, n] : at) shared += n > 1;
  ASSERT_EQ(shared, 2u);  // the two places
  const auto tail = faces_where(d, [](const Point_3& p) { return p.x() < -0.2; });
  const auto head = faces_where(d, [](const Point_3& p) { return p.x() > 0.2; });
  SurfaceMesh turned = d, out;
  transform_mesh(turned, Transform::rotation(0, -0.35307821509154869, 0.93559380824573979, 20, {0, 0, 0}));
  const ComposeResult r = compose(d, tail, turned, head, ComposeOptions(), out);
  EXPECT_EQ(r.status, ComposeStatus::composed) << r.message;
  EXPECT_TRUE(r.exact_seam);
  const MeshReport rep = inspect_mesh(out);
  EXPECT_TRUE(rep.closed && rep.manifold()) << rep.border_edges << " border edges";
  EXPECT_EQ(rep.components, 1u);
  EXPECT_EQ(new_self_intersections(out, r), 0u);
}

TEST(Compose, FlawedResultsHaveTheirOwnStatus) {
  SurfaceMesh out;
  SurfaceMesh cow;
  read_mesh(test::sample("cow.off"), cow);
  SurfaceMesh bull;
  read_mesh(test::sample("bull.off"), bull);
  const auto bull_body = select_faces(bull, parse_selection("box:0,-1,-1,1,1,1"));
  transform_mesh(bull, parse_transform("mirror:1,0,0"));
  const auto cow_head = select_faces(cow, parse_selection("box:0.3,-1,-1,1,1,1"));
  // With a user transition volume the models are clipped at the voxel labels and zipped, and
  // that path's flaws have statuses. Open: the man (who crosses himself) with a copy turned by
  // 20 degrees about an axis across him, kept at his two ends.
  SurfaceMesh man;
  read_mesh(test::sample("man.off"), man);
  const auto feet = faces_where(man, [](const Point_3& p) { return p.z() < -0.2; });
  const auto head_end = faces_where(man, [](const Point_3& p) { return p.z() > 0.2; });
  SurfaceMesh man20 = man;
  transform_mesh(man20, Transform::rotation(0.11709623279494111, 0.99312057287382427, 0, 20, {0, 0, 0}));
  ComposeOptions in_volume;
  in_volume.volume = std::array<double, 6>{-0.3, -0.25, -0.6, 0.3, 0.25, 0.6};
  const ComposeResult open = compose(man, feet, man20, head_end, in_volume, out);
  ASSERT_EQ(open.status, ComposeStatus::open_seam) << to_string(open.status) << " " << open.message;
  EXPECT_FALSE(open.exact_seam);
  EXPECT_TRUE(is_flawed(open.status));
  EXPECT_FALSE(CGAL::is_closed(out));
  EXPECT_EQ(open.open_loops, inspect_mesh(out).border_loops);
  EXPECT_NE(open.message.find("open"), std::string::npos);

  // Crossings: the cow's head on the bull in the volume of the Compose benchmark, voxels of
  // 0.01: the zipped seam folds. The count is every intersecting pair of `out` with a new face.
  ComposeOptions bench;
  bench.volume = std::array<double, 6>{-0.52, -0.38, -0.46, 0.52, 0.38, 0.46};
  bench.voxel_size = 0.01;
  const ComposeResult folded = compose(cow, cow_head, bull, bull_body, bench, out);
  ASSERT_EQ(folded.status, ComposeStatus::self_intersecting) << to_string(folded.status) << " " << folded.message;
  EXPECT_FALSE(folded.exact_seam);
  EXPECT_GT(folded.new_self_intersections, 0u);
  EXPECT_GE(folded.new_self_intersections, new_self_intersections(out, folded));
  EXPECT_TRUE(CGAL::is_closed(out));

  // eight.off with a copy turned by 10 degrees folded the zipped seam; joined on the transition
  // surface it is clean.
  SurfaceMesh eight;
  read_mesh(test::sample("eight.off"), eight);
  SurfaceMesh turned = eight;
  transform_mesh(turned, Transform::rotation(1, 0, 0, 10, {0, 0, 0}));
  const auto lo = faces_where(eight, [](const Point_3& p) { return p.z() < -0.2; });
  const auto hi = faces_where(eight, [](const Point_3& p) { return p.z() > 0.2; });
  ASSERT_EQ(crossing_pairs(eight), 0u);
  const ComposeResult clean = compose(eight, lo, turned, hi, ComposeOptions(), out);
  EXPECT_EQ(clean.status, ComposeStatus::composed) << clean.message;
  EXPECT_TRUE(clean.exact_seam);
  EXPECT_EQ(crossing_pairs(out), 0u);
  EXPECT_TRUE(CGAL::is_closed(out));

  // Capped: the knot with a copy turned by 40 degrees, kept at its two ends: the cut goes
  // through a part of the tube that only one copy has, and the piece of the transition surface
  // that closes it (beside one model only, so the seam's strips leave it) lies farther than a
  // voxel from both models (cap_points, over 1% of the vertices).
  const TurnedCopy knot = turned_copy("knot.off", {0, -0.33935122548371288, 0.94065973963102212}, 40,
                                       "box:-0.515,-0.515,-0.257,-0.2,0.515,0.257",
                                       "box:0.2,-0.515,-0.257,0.515,0.515,0.257");
  const ComposeResult capped = compose(knot.a, knot.keep_a, knot.b, knot.keep_b, ComposeOptions(), out);
  ASSERT_EQ(capped.status, ComposeStatus::capped) << to_string(capped.status) << " " << capped.message;
  EXPECT_GT(100 * capped.cap_points, out.number_of_vertices());
  EXPECT_GT(capped.seam_strips.caps, 0u);
  EXPECT_TRUE(CGAL::is_closed(out));
  EXPECT_EQ(capped.new_self_intersections, 0u);

  // The cow's head on the bull at 96 voxels, where the cut goes under the cow's neck, a few
  // voxels from the bull's chest: the transition surface's own triangles there were a cap over
  // 1% of the vertices; the seam's strips (thinned where a strip would cross the chest) join
  // the two with a point of their own at most.
  ComposeOptions fine;
  fine.resolution = 96;
  const ComposeResult joined = compose(cow, cow_head, bull, bull_body, fine, out);
  EXPECT_EQ(joined.status, ComposeStatus::composed) << to_string(joined.status) << " " << joined.message;
  EXPECT_GT(joined.seam_strips.rebuilt, 0u);
  EXPECT_TRUE(CGAL::is_closed(out));
  EXPECT_EQ(new_self_intersections(out, joined), 0u);
  fine.seam_strips = false;
  const ComposeResult surface = compose(cow, cow_head, bull, bull_body, fine, out);
  EXPECT_EQ(surface.status, ComposeStatus::capped) << to_string(surface.status) << " " << surface.message;
}

namespace {
// The share of `m`'s area farther than `h` from both A and B, by 15 samples per face, and the
// farthest sample's distance.
std::pair<double, double> area_away(const SurfaceMesh& m, const SurfaceMesh& a, const SurfaceMesh& b, double h) {
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, CGAL::AABB_face_graph_triangle_primitive<SurfaceMesh>>>;
  Tree ta(faces(a).first, faces(a).second, a), tb(faces(b).first, faces(b).second, b);
  ta.accelerate_distance_queries();
  tb.accelerate_distance_queries();
  double away = 0, total = 0, farthest = 0;
  for (auto f : m.faces()) {
    std::vector<Point_3> c;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) c.push_back(m.point(v));
    const double area = std::sqrt(CGAL::squared_area(c[0], c[1], c[2]));
    int n = 0, out = 0;
    for (int i = 0; i <= 4; ++i)
      for (int j = 0; i + j <= 4; ++j, ++n) {
        const double u = i / 4.0, v = j / 4.0, w = 1 - u - v;
        const Point_3 p(u * c[0].x() + v * c[1].x() + w * c[2].x(), u * c[0].y() + v * c[1].y() + w * c[2].y(),
                        u * c[0].z() + v * c[1].z() + w * c[2].z());
        const double d = std::sqrt(std::min(ta.squared_distance(p), tb.squared_distance(p)));
        farthest = std::max(farthest, d);
        out += d > h;
      }
    away += area * out / n, total += area;
  }
  return {away / total, farthest};
}
}  // namespace

TEST(SeamSlivers, ACapOfNoAreaIsFlippedAway) {
  // An octahedron whose edge q-r (q = +x, r = +y) carries a point p at its middle: the face
  // q-r-s1 beside it is split at p, and a seam triangle q-r-p of no area closes the gap (as where
  // two cut curves lie on top of each other). The pass flips q-r with the face r-q-s2 beyond:
  // the sliver goes, that face is split at p, and the soup stays closed and oriented.
  StitchedMesh s;
  s.points = {{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0.5, 0.5, 0}};
  const std::uint32_t q = 0, r = 1, top = 4, bottom = 5, p = 6;
  // Outward: the top faces (i, i+1, top), the bottom ones (i+1, i, bottom); q-r-top is split at p.
  s.triangles = {{q, p, top}, {p, r, top}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4},
                 {r, q, bottom}, {2, 1, 5}, {3, 2, 5}, {0, 3, 5}, {q, r, p}};
  s.origin.assign(s.triangles.size(), FaceOrigin::a);
  s.origin.back() = FaceOrigin::seam;
  s.origin[5] = FaceOrigin::b;
  std::vector<std::uint8_t> fixed(s.triangles.size(), 0);
  fixed[5] = 1;
  EXPECT_EQ(internal::remove_seam_slivers(s, fixed, 1e-9), 1u);
  ASSERT_EQ(s.triangles.size(), 10u);
  std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const auto& tr = s.triangles[t];
    const Point_3 a(s.points[tr[0]][0], s.points[tr[0]][1], s.points[tr[0]][2]);
    const Point_3 b(s.points[tr[1]][0], s.points[tr[1]][1], s.points[tr[1]][2]);
    const Point_3 c(s.points[tr[2]][0], s.points[tr[2]][1], s.points[tr[2]][2]);
    EXPECT_FALSE(CGAL::collinear(a, b, c)) << t;
    EXPECT_NE(s.origin[t], FaceOrigin::seam) << t;
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(edges.insert({tr[k], tr[(k + 1) % 3]}).second) << t;
  }
  for (const auto& [u, v] : edges) EXPECT_TRUE(edges.count({v, u})) << u << " " << v;  // closed
  // The two halves of the bottom face took its origin and flag; nothing else changed.
  std::size_t of_b = 0;
  for (std::size_t t = 0; t < s.triangles.size(); ++t) of_b += s.origin[t] == FaceOrigin::b && fixed[t];
  EXPECT_EQ(of_b, 2u);
  double volume = 0;  // the octahedron's: 4/3
  for (const auto& tr : s.triangles) {
    const auto &a = s.points[tr[0]], &b = s.points[tr[1]], &c = s.points[tr[2]];
    volume += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])) / 6;
  }
  EXPECT_NEAR(volume, 4.0 / 3, 1e-12);
}

TEST(SeamStrips, TheSeamSpansFromOneModelToTheOther) {
  // The hand with a copy of itself turned by 30 degrees, kept at its two ends (the compose
  // family's hand/turn30): the two cut curves lie up to about two voxels apart. Closed by the
  // transition surface's own triangles, the seam has 120 points of its own farther than a voxel
  // from both models (capped); triangulated again from the curves' points, it has none, and
  // covers no more area away from the models than the surface did.
  const TurnedCopy t = turned_copy("hand.off", {-0.24844172470617848, -0.96864684453366157, 0}, 30,
                                    "box:-0.4542,-0.4147,-0.5156,0.4542,0.4147,-0.2",
                                    "box:-0.4542,-0.4147,0.2,0.4542,0.4147,0.5156");
  const SurfaceMesh &hand = t.a, &turned = t.b;
  const auto &wrist = t.keep_a, &fingers = t.keep_b;
  ComposeOptions surface;
  surface.seam_strips = false;
  SurfaceMesh before, out, again;
  const ComposeResult capped = compose(hand, wrist, turned, fingers, surface, before);
  ASSERT_EQ(capped.status, ComposeStatus::capped) << to_string(capped.status) << " " << capped.message;
  EXPECT_EQ(capped.seam_strips.regions, 0u);
  const ComposeResult r = compose(hand, wrist, turned, fingers, ComposeOptions(), out);
  ASSERT_EQ(r.status, ComposeStatus::composed) << to_string(r.status) << " " << r.message;
  EXPECT_EQ(r.cap_points, 0u);
  EXPECT_GT(r.seam_strips.rebuilt, 10u);
  EXPECT_EQ(r.seam_strips.rebuilt, r.seam_strips.regions);
  EXPECT_GT(r.seam_strips.removed_points, capped.cap_points);
  const MeshReport rep = inspect_mesh(out);
  EXPECT_TRUE(rep.closed && rep.manifold());
  EXPECT_EQ(rep.components, 1u);
  EXPECT_EQ(r.new_self_intersections, 0u);
  EXPECT_EQ(new_self_intersections(out, r), 0u);
  EXPECT_TRUE(CGAL::Polygon_mesh_processing::is_outward_oriented(out));
  // Every point lies on A or B (the curves' points are on both models' faces).
  const double h = r.grid.h;
  {
    using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, CGAL::AABB_face_graph_triangle_primitive<SurfaceMesh>>>;
    Tree ta(faces(hand).first, faces(hand).second, hand), tb(faces(turned).first, faces(turned).second, turned);
    double worst = 0;
    for (auto v : out.vertices())
      worst = std::max(worst, std::sqrt(std::min(ta.squared_distance(out.point(v)), tb.squared_distance(out.point(v)))));
    EXPECT_LT(worst, 1e-6 * h);
  }
  const auto [away_before, farthest_before] = area_away(before, hand, turned, h);
  const auto [away, farthest] = area_away(out, hand, turned, h);
  EXPECT_GT(away_before, 0);
  EXPECT_LE(away, away_before);
  EXPECT_LE(farthest, farthest_before * 1.001);
  // Same input, same output.
  const ComposeResult r2 = compose(hand, wrist, turned, fingers, ComposeOptions(), again);
  EXPECT_EQ(r2.status, r.status);
  ASSERT_EQ(again.number_of_faces(), out.number_of_faces());
  bool same = true;
  for (auto v : out.vertices()) same = same && out.point(v) == again.point(v);
  EXPECT_TRUE(same);
}

TEST(SeamStrips, TrianglesCrossAsCGALSaysForFacesOfAMesh) {
  // internal::triangles_cross decides by shared corner indices what CGAL's self-intersection
  // test decides for faces sharing vertices.
  const std::vector<std::array<double, 3>> P{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0.2, 0.2, 0},
                                             {0.2, 0.2, 1}, {0.3, 0.3, -1}, {0.5, -0.5, 0}, {0.3, 0.3, 0}, {2, 0, 0.5}};
  using T = std::array<std::uint32_t, 3>;
  // Two faces on one edge: folded flat onto each other (coplanar, one side) cross; a hinge does not.
  EXPECT_TRUE(internal::triangles_cross(P, T{0, 1, 2}, T{1, 0, 8}));
  EXPECT_FALSE(internal::triangles_cross(P, T{0, 1, 2}, T{1, 0, 7}));
  EXPECT_FALSE(internal::triangles_cross(P, T{0, 1, 2}, T{1, 0, 5}));
  // One shared corner: a face through the other's interior crosses; one beside it does not.
  EXPECT_TRUE(internal::triangles_cross(P, T{0, 1, 2}, T{0, 5, 6}));
  EXPECT_FALSE(internal::triangles_cross(P, T{0, 1, 2}, T{1, 7, 9}));
  // None shared: a face piercing the other crosses.
  EXPECT_TRUE(internal::triangles_cross(P, T{0, 1, 2}, T{5, 6, 3}));
  EXPECT_FALSE(internal::triangles_cross(P, T{0, 1, 4}, T{3, 5, 9}));
  // The same triangle twice.
  EXPECT_TRUE(internal::triangles_cross(P, T{0, 1, 2}, T{2, 0, 1}));
  // Against CGAL's self_intersections on the mesh of the pairs that share corners.
  for (const auto& [t, u] : {std::pair<T, T>{T{0, 1, 2}, T{1, 0, 8}}, std::pair<T, T>{T{0, 1, 2}, T{1, 0, 7}},
                             std::pair<T, T>{T{0, 1, 2}, T{0, 5, 6}}, std::pair<T, T>{T{0, 1, 2}, T{1, 7, 9}}}) {
    std::vector<Point_3> pts;
    for (const auto& p : P) pts.emplace_back(p[0], p[1], p[2]);
    std::vector<std::vector<std::size_t>> polys{{t[0], t[1], t[2]}, {u[0], u[1], u[2]}};
    SurfaceMesh m;
    CGAL::Polygon_mesh_processing::polygon_soup_to_polygon_mesh(pts, polys, m);
    std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> pairs;
    CGAL::Polygon_mesh_processing::self_intersections(m, std::back_inserter(pairs));
    EXPECT_EQ(internal::triangles_cross(P, t, u), !pairs.empty()) << t[0] << t[1] << t[2] << " " << u[0] << u[1] << u[2];
  }
}
