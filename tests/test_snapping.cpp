// SPDX-License-Identifier: GPL-3.0-or-later
// Soft-ICP snapping and merging (SnapPaste §3-6) on real and generated meshes.
#include "test_support.h"
#include "support/snap_scenes.h"

#include <graft/core/mesh_report.h>
#include <graft/core/transform.h>
#include <graft/io/read_mesh.h>
#include <graft/snapping/snap.h>

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Polygon_mesh_processing/distance.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polyhedron_3.h>
#include <CGAL/boost/graph/copy_face_graph.h>
#include <CGAL/boost/graph/graph_traits_Polyhedron_3.h>
#include <CGAL/boost/graph/helpers.h>

#include <cmath>
#include <limits>
#include <random>

namespace graft::test {
namespace {

using scenes::faces_where;
using scenes::move;

double diagonal(const SurfaceMesh& m) {
  const auto b = CGAL::Polygon_mesh_processing::bbox(m);
  return std::sqrt(CGAL::square(b.xmax() - b.xmin()) + CGAL::square(b.ymax() - b.ymin()) +
                   CGAL::square(b.zmax() - b.zmin()));
}

// A closed sample mesh split across axis `axis` at fraction f into two parts sharing a band
// of 2 * band of the extent.
struct Split {
  SurfaceMesh original, lower, upper;
  double diag = 0, z0 = 0, lo = 0, hi = 0;
  int axis = 0;
  double frac(const Point_3& p) const { return (p[axis] - lo) / (hi - lo); }
};
Split split(const SurfaceMesh& m, int axis, double f, double band) {
  Split s;
  s.original = m;
  s.axis = axis;
  const auto b = CGAL::Polygon_mesh_processing::bbox(s.original);
  s.lo = b.min(axis), s.hi = b.max(axis);
  s.z0 = s.lo + f * (s.hi - s.lo);
  const double d = band * (s.hi - s.lo);
  s.lower = faces_where(s.original, [&](const Point_3& c) { return c[axis] < s.z0 + d; });
  s.upper = faces_where(s.original, [&](const Point_3& c) { return c[axis] > s.z0 - d; });
  s.diag = diagonal(s.original);
  return s;
}
Split split(const char* name, int axis, double f, double band) {
  SurfaceMesh m;
  read_mesh(sample(name), m);
  return split(m, axis, f, band);
}

std::array<double, 3> centre_of(const SurfaceMesh& m) {
  const auto c = CGAL::Polygon_mesh_processing::bbox(m);
  return {0.5 * (c.xmin() + c.xmax()), 0.5 * (c.ymin() + c.ymax()), 0.5 * (c.zmin() + c.zmax())};
}

// The upper part of `s` put down off its place: turned by `degrees` about (0.3, 1, 0.2)
// through its centre, then moved by (dx, dy, dz) times the diagonal.
SurfaceMesh put_down_off(const Split& s, double degrees, double dx = 0, double dy = 0, double dz = 0) {
  SurfaceMesh moved = s.upper;
  move(moved, Transform::rotation(0.3, 1, 0.2, degrees, centre_of(s.upper))
                  .then(Transform::translation(dx * s.diag, dy * s.diag, dz * s.diag)));
  return moved;
}


// Pairs of intersecting faces among those with a vertex within `reach` of the plane at s.z0.
std::size_t intersections_near_cut(const SurfaceMesh& m, const Split& s, double reach) {
  std::vector<SurfaceMesh::Face_index> near;
  for (auto f : m.faces()) {
    bool in = false;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) in = in || std::abs(m.point(v)[s.axis] - s.z0) < reach;
    if (in) near.push_back(f);
  }
  std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> pairs;
  CGAL::Polygon_mesh_processing::self_intersections(near, m, std::back_inserter(pairs));
  return pairs.size();
}

// The largest relative change of distance between vertex pairs of `before` and `after` (same
// vertices in order), among vertices chosen by `far`, after removing one common scale factor,
// which goes into `scale`.
template <class Far>
double rigidity_error(const SurfaceMesh& before, const SurfaceMesh& after, Far far, double& scale) {
  std::vector<Point_3> p, q;
  auto it = after.vertices().begin();
  for (auto v : before.vertices()) {
    if (far(before.point(v))) p.push_back(before.point(v)), q.push_back(after.point(*it));
    ++it;
  }
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::size_t> pick(0, p.size() - 1);
  std::vector<std::pair<double, double>> d;
  for (int i = 0; i < 400; ++i) {
    const std::size_t a = pick(rng), b = pick(rng);
    const double x = std::sqrt(CGAL::squared_distance(p[a], p[b]));
    if (x > 0) d.push_back({x, std::sqrt(CGAL::squared_distance(q[a], q[b]))});
  }
  double sx = 0, sy = 0;
  for (const auto& [x, y] : d) sx += x, sy += y;
  scale = sy / sx;
  double worst = 0;
  for (const auto& [x, y] : d) worst = std::max(worst, std::abs(y / scale - x) / x);
  return worst;
}

void expect_valid_merge(const SnapResult& r, const SurfaceMesh& merged, const Split& s) {
  EXPECT_EQ(r.seam_loops, 1u);
  EXPECT_EQ(r.open_loops, 0u);
  EXPECT_TRUE(CGAL::is_closed(merged));
  EXPECT_TRUE(CGAL::is_valid_polygon_mesh(merged));
  EXPECT_TRUE(CGAL::is_triangle_mesh(merged));
  const MeshReport rep = inspect_mesh(merged);
  EXPECT_EQ(rep.components, 1u);
  EXPECT_EQ(r.new_self_intersections, 0u);
  // The inputs' own intersections (the cow has some) stay out of this: only around the cut.
  EXPECT_EQ(intersections_near_cut(s.original, s, 0.2 * (s.hi - s.lo)), 0u);
  EXPECT_EQ(intersections_near_cut(merged, s, 0.2 * (s.hi - s.lo)), 0u);
}

// The scenario: a closed mesh in two overlapping parts, one moved a little; snapping
// puts it back, the merged mesh is one closed manifold close to the original, and the far
// parts moved rigidly.
TEST(Snap, SplitCowSnapsBackAndMerges) {
  const Split s = split("cow.off", 0, 0.5, 0.06);
  SurfaceMesh moved = s.upper;
  const Transform motion = Transform::rotation(0.3, 1, 0.2, 3, centre_of(s.upper))
                               .then(Transform::translation(0.02 * s.diag, -0.01 * s.diag, 0.01 * s.diag));
  move(moved, motion);
  SnapOptions opt;
  opt.anchor_a = true;
  opt.rigid_distance = 1;  // rigid beyond 2 R: beyond about 30% of the length from the cut
  SurfaceMesh oa, ob, merged;
  const SnapResult r = snap(s.lower, moved, opt, oa, ob, &merged);
  ASSERT_EQ(r.status, SnapStatus::snapped) << r.message;
  ASSERT_EQ(r.pairs.size(), 1u);
  // The region fit took B back (the same surface on both sides: to rounding), Soft-ICP had
  // nothing left to blend.
  EXPECT_LT(r.fit_after, 1e-6 * r.fit_before);
  EXPECT_LT(r.mean_after, 0.1 * r.mean_before);
  EXPECT_LT(r.mean_after, 0.002 * s.diag);
  expect_valid_merge(r, merged, s);
  EXPECT_LT(hausdorff_distance(merged, s.original), 0.005 * s.diag);
  // The parts share the band's triangles: joined on them, the result is the cow again.
  EXPECT_GT(r.shared_triangles, 0u);
  EXPECT_EQ(merged.number_of_faces(), s.original.number_of_faces());
  EXPECT_LT(hausdorff_distance(merged, s.original), 1e-9 * s.diag);
  // The merge's own figures of how far it strays from the snapped parts near the overlap.
  EXPECT_EQ(r.lost_points, 0u);
  EXPECT_LT(r.lost_distance, 0.005 * s.diag);
  EXPECT_LT(r.added_distance, 0.005 * s.diag);
  // A is the anchor: untouched. B's far half moved rigidly, back to where it was.
  auto ia = oa.vertices().begin();
  for (auto v : s.lower.vertices()) ASSERT_EQ(s.lower.point(v), oa.point(*ia++));
  double scale;
  const double e = rigidity_error(
      moved, ob, [&](const Point_3& p) { return s.frac(p) > 0.9; }, scale);
  EXPECT_LT(e, 1e-9);
  EXPECT_NEAR(scale, 1.0, 0.01);
  double far_error = 0;
  auto iu = s.upper.vertices().begin();
  for (auto v : ob.vertices()) {
    const Point_3 o = s.upper.point(*iu++);
    if (s.frac(o) > 0.9) far_error = std::max(far_error, std::sqrt(CGAL::squared_distance(o, ob.point(v))));
  }
  EXPECT_LT(far_error, 0.003 * s.diag);
}

// The paper's symmetric snap: both parts move; up to A's rigid motion the result is the original.
TEST(Snap, SymmetricSnapMovesBothPartsRigidlyFarAway) {
  const Split s = split("cow.off", 0, 0.5, 0.06);
  SurfaceMesh moved = s.upper;
  move(moved,
       Transform::rotation(1, 0.2, 0.1, 3, centre_of(s.upper)).then(Transform::translation(0, 0.015 * s.diag, 0)));
  SnapOptions opt;
  opt.allow_scale = false;
  opt.rigid_distance = 1;
  SurfaceMesh oa, ob, merged;
  const SnapResult r = snap(s.lower, moved, opt, oa, ob, &merged);
  ASSERT_EQ(r.status, SnapStatus::snapped) << r.message;
  EXPECT_LT(r.mean_after, 0.1 * r.mean_before);
  expect_valid_merge(r, merged, s);
  double scale;
  EXPECT_LT(rigidity_error(
                s.lower, oa, [&](const Point_3& p) { return s.frac(p) < 0.1; }, scale),
            1e-9);
  EXPECT_NEAR(scale, 1.0, 1e-9);
  EXPECT_LT(rigidity_error(
                moved, ob, [&](const Point_3& p) { return s.frac(p) > 0.9; }, scale),
            1e-9);
  EXPECT_NEAR(scale, 1.0, 1e-9);
  SurfaceMesh where = s.original;  // where A's rigid motion took the original
  move(where, r.rigid_a);
  EXPECT_LT(hausdorff_distance(merged, where), 0.005 * s.diag);
}

// A 5% scale on top of the motion: the similarity recovers it.
TEST(Snap, RecoversAScaledPart) {
  const Split s = split("cow.off", 0, 0.5, 0.06);
  SurfaceMesh moved = s.upper;
  move(moved, Transform::scaling(1.05, centre_of(s.upper)).then(Transform::rotation(0, 1, 0, 2, centre_of(s.upper))));
  SnapOptions opt;
  opt.anchor_a = true;
  opt.rigid_distance = 1;
  SurfaceMesh oa, ob, merged;
  const SnapResult r = snap(s.lower, moved, opt, oa, ob, &merged);
  ASSERT_EQ(r.status, SnapStatus::snapped) << r.message;
  expect_valid_merge(r, merged, s);
  double scale;
  EXPECT_LT(rigidity_error(
                moved, ob, [&](const Point_3& p) { return s.frac(p) > 0.9; }, scale),
            1e-9);
  EXPECT_NEAR(scale, 1 / 1.05, 0.01);
  EXPECT_LT(hausdorff_distance(merged, s.original), 0.01 * s.diag);
}

TEST(Snap, PartsThatDoNotOverlapAreLeftAlone) {
  const Split s = split("cow.off", 0, 0.5, 0.06);
  SurfaceMesh far = s.upper;
  move(far, Transform::translation(0.6 * s.diag, 0, 0));
  SurfaceMesh oa, ob, merged;
  const SnapResult r = snap(s.lower, far, SnapOptions(), oa, ob, &merged);
  EXPECT_EQ(r.status, SnapStatus::not_enough_overlap);
  EXPECT_FALSE(r.message.empty());
  EXPECT_TRUE(oa.is_empty() && ob.is_empty() && merged.is_empty());
  // Touching ends without overlap: the parts of a split with no shared band.
  const Split t = split("cow.off", 0, 0.5, 0.0);
  EXPECT_EQ(snap(t.lower, t.upper, SnapOptions(), oa, ob, &merged).status, SnapStatus::not_enough_overlap);
}

TEST(Snap, APartWithoutBoundaryIsReported) {
  SurfaceMesh closed;
  read_mesh(sample("cow.off"), closed);
  const Split s = split("cow.off", 0, 0.5, 0.06);
  SurfaceMesh oa, ob;
  const SnapResult r = snap(s.lower, closed, SnapOptions(), oa, ob);
  EXPECT_EQ(r.status, SnapStatus::no_boundary_loop);
  EXPECT_NE(r.message.find("part B has no boundary loop"), std::string::npos) << r.message;
  SnapOptions bad;
  bad.elasticity = 0.5;
  expect_error([&] { snap(s.lower, s.upper, bad, oa, ob); }, ErrorCategory::invalid_argument, {"elasticity"});
  bad = SnapOptions();
  bad.loop_a = 3, bad.loop_b = 0;
  EXPECT_EQ(snap(s.lower, s.upper, bad, oa, ob).status, SnapStatus::no_boundary_loop);
  SurfaceMesh quads = to_mesh(cube_soup(true));
  expect_error([&] { snap(s.lower, quads, SnapOptions(), oa, ob); }, ErrorCategory::invalid_mesh, {"part B"});
  EXPECT_TRUE(boundary_loops(quads).empty());  // any polygon mesh: a closed cube of quads has none
  Soup open_box = cube_soup(true);
  open_box.faces.pop_back();
  const auto loops = boundary_loops(to_mesh(open_box));
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_EQ(loops[0].size(), 4u);
}

// A torus (genus 1) cut by a plane: each half has two loops, and both pairs snap together in
// the same iterations (Fig. 12), though one half is bent so that no rigid motion fits both.
SurfaceMesh torus(double R, double r, int nu, int nv) {
  Soup s;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * M_PI * i / nu, v = 2 * M_PI * j / nv;
      s.points.push_back({(R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v)});
    }
  auto id = [&](int i, int j) { return static_cast<std::size_t>(((i + nu) % nu) * nv + (j + nv) % nv); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      s.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      s.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return to_mesh(s);
}

TEST(Snap, TwoLoopPairsSnapAtOnce) {
  const Split s = split(torus(1.0, 0.3, 160, 40), 0, 0.5, 0.06);
  ASSERT_EQ(boundary_loops(s.lower).size(), 2u);
  ASSERT_EQ(boundary_loops(s.upper).size(), 2u);
  // Bend the right half: each point turns about the z axis by an angle growing with y, so the
  // two ends move differently.
  SurfaceMesh bent = s.upper;
  for (auto v : bent.vertices()) {
    const Point_3 p = bent.point(v);
    const double a = 0.06 * p.y();
    bent.point(v) =
        Point_3(p.x() * std::cos(a) - p.y() * std::sin(a) + 0.04, p.x() * std::sin(a) + p.y() * std::cos(a), p.z());
  }
  SnapOptions opt;
  opt.anchor_a = true;
  SurfaceMesh oa, ob, merged;
  const SnapResult r = snap(s.lower, bent, opt, oa, ob, &merged);
  ASSERT_EQ(r.status, SnapStatus::snapped) << r.message;
  ASSERT_EQ(r.pairs.size(), 2u);
  // Matches are vertex to vertex, so what is left is a fraction of an edge (0.05 here).
  EXPECT_LT(r.mean_after, 0.5 * r.mean_before);
  EXPECT_LT(r.mean_after, 0.005);
  EXPECT_EQ(r.seam_loops, 2u);
  EXPECT_EQ(r.open_loops, 0u);
  EXPECT_TRUE(CGAL::is_closed(merged));
  EXPECT_TRUE(CGAL::is_valid_polygon_mesh(merged));
  EXPECT_EQ(r.new_self_intersections, 0u);
  EXPECT_FALSE(CGAL::Polygon_mesh_processing::does_self_intersect(merged));
  // Still a torus: Euler characteristic 0.
  EXPECT_EQ(static_cast<long>(merged.number_of_vertices()) - static_cast<long>(merged.number_of_edges()) +
                static_cast<long>(merged.number_of_faces()),
            0);
  // The bend stays (far from the seams the parts move rigidly), so the reference is the
  // snapped parts: the merged surface lies on them.
  SurfaceMesh both = oa;
  CGAL::copy_face_graph(ob, both);
  EXPECT_LT((CGAL::Polygon_mesh_processing::approximate_Hausdorff_distance<CGAL::Sequential_tag>(
                merged, both,
                CGAL::parameters::number_of_points_per_area_unit(20000 / CGAL::Polygon_mesh_processing::area(merged)))),
            0.005 * s.diag);
}

// A loop pair named by the caller: only that one snaps.
TEST(Snap, AGivenLoopPairIsTheOnlyOne) {
  const Split s = split(torus(1.0, 0.3, 160, 40), 0, 0.5, 0.06);
  SnapOptions opt;
  opt.loop_a = 0, opt.loop_b = 0;
  opt.merge = false;
  const auto la = boundary_loops(s.lower), lb = boundary_loops(s.upper);
  // Loop 0 of each part: the one with the smallest vertex; make sure they face each other.
  const auto ca = s.lower.point(SurfaceMesh::Vertex_index(static_cast<std::uint32_t>(la[0][0])));
  double best = 1e30;
  int partner = 0;
  for (int j = 0; j < 2; ++j) {
    const auto cb = s.upper.point(SurfaceMesh::Vertex_index(static_cast<std::uint32_t>(lb[j][0])));
    if (CGAL::squared_distance(ca, cb) < best) best = CGAL::squared_distance(ca, cb), partner = j;
  }
  opt.loop_b = partner;
  SurfaceMesh oa, ob;
  const SnapResult r = snap(s.lower, s.upper, opt, oa, ob);
  ASSERT_EQ(r.status, SnapStatus::snapped) << r.message;
  ASSERT_EQ(r.pairs.size(), 1u);
  EXPECT_EQ(r.pairs[0].loop_a, 0);
  EXPECT_EQ(r.pairs[0].loop_b, partner);
}

// Centroid of each face, in the order of faces(m).
template <class Mesh>
std::vector<Point_3> face_centroids(const Mesh& m) {
  std::vector<Point_3> c;
  for (auto f : faces(m)) {
    double x = 0, y = 0, z = 0, n = 0;
    for (auto v : CGAL::vertices_around_face(halfedge(f, m), m)) {
      const auto& p = get(CGAL::vertex_point, m, v);
      x += p.x(), y += p.y(), z += p.z(), n += 1;
    }
    c.emplace_back(x / n, y / n, z / n);
  }
  return c;
}

// The largest distance between same-numbered face centroids (infinity when the counts differ).
double largest_gap(const std::vector<Point_3>& x, const std::vector<Point_3>& y) {
  if (x.size() != y.size()) return std::numeric_limits<double>::infinity();
  double worst = 0;
  for (std::size_t i = 0; i < x.size(); ++i) worst = std::max(worst, std::sqrt(CGAL::squared_distance(x[i], y[i])));
  return worst;
}

// (Snapping on Polyhedron_3 against the cow: Generic.SnapPutsTheTurnedHalfBackOnTheCow.)
// snap.h: the outputs have "faces and vertices in the input order", and boundary_loops gives
// "vertex indices (in the order of vertices(mesh))", for any FaceGraph. With A anchored, A's
// output is A itself, vertex for vertex and face for face; every index of its loop is a
// border vertex of the polyhedron.
TEST(Snap, PolyhedronKeepsFacesAndVerticesInOrder) {
  const Split s = split("cow.off", 0, 0.5, 0.06);
  using Poly = CGAL::Polyhedron_3<Kernel>;
  Poly pa, pb, oa, ob;
  CGAL::copy_face_graph(s.lower, pa);
  CGAL::copy_face_graph(s.upper, pb);
  std::vector<bool> border;
  for (auto v : vertices(pa)) border.push_back(static_cast<bool>(CGAL::is_border(v, pa)));
  const auto loops = boundary_loops(pa);
  ASSERT_EQ(loops.size(), 1u);
  std::size_t off_border = 0;
  for (auto i : loops[0]) off_border += !border[i];
  EXPECT_EQ(off_border, 0u) << "of " << loops[0].size() << " loop vertices";
  EXPECT_EQ(loops[0].size(), static_cast<std::size_t>(std::count(border.begin(), border.end(), true)));
  SnapOptions opt;
  opt.anchor_a = true;
  opt.merge = false;
  const SnapResult r = snap(pa, pb, opt, oa, ob);
  ASSERT_EQ(r.status, SnapStatus::snapped) << r.message;
  ASSERT_EQ(num_vertices(oa), num_vertices(pa));
  auto it = vertices(oa).begin();
  std::size_t moved = 0;
  for (auto v : vertices(pa)) moved += v->point() != (*it++)->point();
  EXPECT_EQ(moved, 0u) << "of " << num_vertices(pa) << " vertices of the anchored part";
  EXPECT_LT(largest_gap(face_centroids(oa), face_centroids(pa)), 1e-12);
  // B did move, faces in order: each of its faces is near where it was (the motion is small).
  EXPECT_LT(largest_gap(face_centroids(ob), face_centroids(pb)), 0.05 * diagonal(s.original));
}

// Two runs of the same snap give the same meshes, bit for bit; the snap must have succeeded
// and moved the part (two failed snaps would give two equal empty meshes).
TEST(Snap, SameInputSameOutput) {
  const Split s = split("cow.off", 0, 0.5, 0.06);
  const SurfaceMesh moved = put_down_off(s, 3);
  SurfaceMesh oa1, ob1, m1, oa2, ob2, m2;
  const SnapResult r1 = snap(s.lower, moved, SnapOptions(), oa1, ob1, &m1);
  const SnapResult r2 = snap(s.lower, moved, SnapOptions(), oa2, ob2, &m2);
  ASSERT_EQ(r1.status, SnapStatus::snapped) << r1.message;
  ASSERT_EQ(r2.status, SnapStatus::snapped) << r2.message;
  EXPECT_LT(r1.mean_after, 0.2 * r1.mean_before);
  EXPECT_GT(m1.number_of_faces(), s.lower.number_of_faces());
  EXPECT_GT(largest_gap(face_centroids(moved), face_centroids(ob1)), 0.005 * s.diag);
  const std::pair<const SurfaceMesh*, const SurfaceMesh*> runs[] = {{&oa1, &oa2}, {&ob1, &ob2}, {&m1, &m2}};
  for (const auto& run : runs) {
    const SurfaceMesh &x = *run.first, &y = *run.second;
    ASSERT_EQ(x.number_of_vertices(), y.number_of_vertices());
    ASSERT_EQ(x.number_of_faces(), y.number_of_faces());
    auto it = y.vertices().begin();
    for (auto v : x.vertices()) ASSERT_EQ(x.point(v), y.point(*it++));
    EXPECT_EQ(face_centroids(x), face_centroids(y));
  }
  EXPECT_EQ(r1.mean_after, r2.mean_after);
  EXPECT_EQ(r1.rigid_b.matrix(), r2.rigid_b.matrix());
}

// A coarse part whose band is thinner than two edges (refined for the snap until 2026-12-25,
// when the region fit began to sample the faces): the user's own parts, put where the snap put
// them, share the band exactly and are joined on it: the outputs are the user's parts (their
// vertices, in order), the merged mesh the helmet itself.
TEST(Snap, ACoarsePartRefinedForTheSnapIsJoinedUnrefined) {
  const Split s = split("helmet.off", 0, 0.65, 0.02);
  SurfaceMesh moved = s.upper;
  move(moved, Transform::rotation(0.3, 1, 0.2, 3, {s.z0, 0, 0}).then(Transform::translation(0.004 * s.diag, 0, 0)));
  SnapOptions opt;
  opt.anchor_a = true;
  SurfaceMesh oa, ob, merged;
  const SnapResult r = snap(s.lower, moved, opt, oa, ob, &merged);
  ASSERT_EQ(r.status, SnapStatus::snapped) << r.message;
  EXPECT_GT(r.shared_triangles, 0u);
  EXPECT_EQ(oa.number_of_vertices(), s.lower.number_of_vertices());
  EXPECT_EQ(ob.number_of_vertices(), moved.number_of_vertices());
  EXPECT_EQ(merged.number_of_faces(), s.original.number_of_faces());
  EXPECT_TRUE(CGAL::is_closed(merged));
  EXPECT_EQ(inspect_mesh(merged).components, 1u);
  EXPECT_LT(test::hausdorff_distance(merged, s.original), 1e-6 * s.diag);
}

// The puppet of Table 1 at the sample meshes' own size: a camel's head and neck dragged into a
// hand's open wrist; the two ends differ in shape, so the snap has to bend both.
TEST(Snap, PuppetHandAndCamel) {
  const scenes::Puppet p = scenes::puppet(GRAFT_SAMPLE_DATA_DIR, 0, 0);
  ASSERT_EQ(boundary_loops(p.hand).size(), 1u);
  ASSERT_EQ(boundary_loops(p.head).size(), 1u);
  SurfaceMesh oa, ob, merged;
  const SnapResult r = snap(p.hand, p.head, SnapOptions(), oa, ob, &merged);
  ASSERT_EQ(r.status, SnapStatus::snapped) << r.message;
  EXPECT_LT(r.mean_after, 0.3 * r.mean_before);
  EXPECT_EQ(r.seam_loops, 1u);
  EXPECT_EQ(r.open_loops, 0u);
  EXPECT_TRUE(CGAL::is_closed(merged));
  EXPECT_TRUE(CGAL::is_valid_polygon_mesh(merged));
  EXPECT_EQ(inspect_mesh(merged).components, 1u);
  // The snap folds the hand's region where it is pressed onto the narrower neck; the merge
  // smooths where faces cross until none do.
  EXPECT_EQ(r.new_self_intersections, 0u);
  EXPECT_FALSE(CGAL::Polygon_mesh_processing::does_self_intersect(merged));
  EXPECT_GE(r.unfold_rounds, 1);
}

// Fewer samples than leaves of leaf_size would give (what a dense region gets): larger leaves,
// fewer transforms, the same snap within a little.
TEST(Snap, FewerSamplesSnapAlike) {
  const scenes::Puppet p = scenes::puppet(GRAFT_SAMPLE_DATA_DIR, 1, 1);
  SurfaceMesh a1, b1, a2, b2, merged;
  const SnapResult fine = snap(p.hand, p.head, SnapOptions(), a1, b1);
  SnapOptions few;
  few.max_samples = 16;
  const SnapResult coarse = snap(p.hand, p.head, few, a2, b2, &merged);
  ASSERT_EQ(coarse.status, SnapStatus::snapped) << coarse.message;
  EXPECT_LT(coarse.mean_after, 0.3 * coarse.mean_before);
  EXPECT_NE(coarse.mean_after, fine.mean_after);  // the leaves did grow
  EXPECT_LT(coarse.mean_after, 1.5 * fine.mean_after);
  EXPECT_EQ(coarse.open_loops, 0u);
  EXPECT_EQ(coarse.new_self_intersections, 0u);
  EXPECT_TRUE(CGAL::is_closed(merged));
  test::expect_error(
      [&] {
        SnapOptions bad;
        bad.max_samples = 3;
        snap(p.hand, p.head, bad, a2, b2);
      },
      ErrorCategory::invalid_argument, {"max_samples"});
  test::expect_error([&] { snap(p.hand, p.head, SnapOptions(), a2, a2); }, ErrorCategory::invalid_argument,
                     {"distinct"});
  SurfaceMesh hand = p.hand;
  test::expect_error([&] { snap(hand, p.head, SnapOptions(), hand, b2); }, ErrorCategory::invalid_argument,
                     {"distinct"});
  EXPECT_EQ(hand.number_of_faces(), p.hand.number_of_faces());  // left as it was
}

// §9: refining the parts far from their loops leaves the snapping regions as they were, and
// the snap lands the parts' vertices about where it did (the cost follows the regions:
// Snap/1M). The mean edge length, a tolerance of the snap, is the part's, so it is not exact.
TEST(Snap, RefiningFarAwayKeepsTheRegionsAndTheSnap) {
  const scenes::Puppet p = scenes::puppet(GRAFT_SAMPLE_DATA_DIR, 0, 0);
  const scenes::Puppet q = scenes::puppet_refined_beyond(GRAFT_SAMPLE_DATA_DIR, 0, 0, 4.75, 1);
  ASSERT_GT(q.head.number_of_faces(), 2 * p.head.number_of_faces());
  SurfaceMesh pa, pb, qa, qb;
  const SnapResult rp = snap(p.hand, p.head, SnapOptions(), pa, pb);
  const SnapResult rq = snap(q.hand, q.head, SnapOptions(), qa, qb);
  ASSERT_EQ(rp.status, SnapStatus::snapped) << rp.message;
  ASSERT_EQ(rq.status, SnapStatus::snapped) << rq.message;
  ASSERT_EQ(rq.pairs.size(), 1u);
  EXPECT_EQ(rq.pairs[0].region_vertices_a, rp.pairs[0].region_vertices_a);
  EXPECT_EQ(rq.pairs[0].region_vertices_b, rp.pairs[0].region_vertices_b);
  EXPECT_NEAR(rq.pairs[0].region_b, rp.pairs[0].region_b, 1e-9);
  EXPECT_NEAR(rq.mean_after, rp.mean_after, 0.05 * rp.mean_after);
  // The original vertices (they keep their numbers) land near where they did.
  double worst = 0;
  for (int part = 0; part < 2; ++part) {
    const SurfaceMesh& x = part ? pb : pa;
    const SurfaceMesh& y = part ? qb : qa;
    for (auto v : x.vertices()) worst = std::max(worst, std::sqrt(CGAL::squared_distance(x.point(v), y.point(v))));
  }
  EXPECT_LT(worst, 0.1 * rp.pairs[0].region_b);
}

}  // namespace
// Coarse parts split with an overlap thinner than two of their edges: the hand (about 1000
// faces), B put down 3 degrees off, and the bull, B put down 4 degrees and 1% of the diagonal
// off. Until 2026-12-25 so few of B's vertices lay on A that the region fit found almost no
// pair: the first try was refused as thin (the hand) or merged flawed (the bull), and the snap
// split the edges near both borders and tried again. The region fit now samples the faces, so
// the first try holds it, with or without that retry: each comes back whole, unrefined.
TEST(Snap, AThinOverlapOnACoarsePartIsFittedAtOnce) {
  struct Scene {
    const char* file;
    int axis;
    double at, deg, push, push2;
  };
  for (const Scene& c : {Scene{"hand.off", 2, 0.35, 3, 0.004, 0}, Scene{"bull.off", 0, 0.65, 4, 0.01, 0.005}}) {
    const Split s = split(c.file, c.axis, c.at, 0.01);
    const SurfaceMesh moved = put_down_off(s, c.deg, c.push, c.push2);
    std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> own;
    CGAL::Polygon_mesh_processing::self_intersections(s.original, std::back_inserter(own));
    for (bool refine : {false, true}) {
      SCOPED_TRACE(std::string(c.file) + (refine ? " refine" : ""));
      SnapOptions opt;
      opt.anchor_a = true;
      opt.refine_thin_overlap = refine;
      SurfaceMesh oa, ob, merged;
      const SnapResult r = snap(s.lower, moved, opt, oa, ob, &merged);
      ASSERT_EQ(r.status, SnapStatus::snapped) << r.message;
      EXPECT_EQ(r.refined_points, 0u);
      EXPECT_GE(r.fit_pairs, 12u);
      EXPECT_LT(r.fit_after, 1e-3 * r.fit_before);  // B put back, to rounding on these
      EXPECT_TRUE(CGAL::is_closed(merged));
      EXPECT_EQ(inspect_mesh(merged).components, 1u);
      // No crossing the model does not have already (CGAL's bull crosses itself at a few places).
      std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> now;
      CGAL::Polygon_mesh_processing::self_intersections(merged, std::back_inserter(now));
      EXPECT_LE(now.size(), own.size());
      EXPECT_LT(test::hausdorff_distance(merged, s.original), 0.01 * s.diag);
    }
  }
}

// The scoreboard's snap case man/axis2_at65_band2, rebuilt: the man split across his second
// principal axis at 65% with a band of 2% of that extent, B moved by the motion the scoreboard
// drew (written in the case's motion.txt). The fit puts B back to rounding and the parts are
// joined on the triangles they share, the man himself; the regions' correspondence distances
// stay high (his arms lie against his hips: matches between those sheets), which is not a gap
// the merge bridged, since the shared join adds no triangle: the result is `snapped`.
// A scoreboard snap case rebuilt: the model split across its principal axis `axis` (0: the
// longest) at `at` of its extent, the parts sharing a band of 2 * half_band of it (A below its
// upper edge, B above its lower one), as benchmarks/quality/corpus.cpp makes them; B then moved
// by `motion` (rows of a 3x4 matrix).
struct ScoreboardSplit {
  SurfaceMesh a, b;
};
ScoreboardSplit scoreboard_split(const SurfaceMesh& m, int axis, double at, double half_band,
                                 const Transform::Matrix& motion) {
  // Principal axes of the area-weighted face centroids, longest first, largest component > 0.
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double total = 0;
  auto centroid_area = [&](SurfaceMesh::Face_index f, Eigen::Vector3d& g) {
    std::array<Eigen::Vector3d, 3> p;
    int i = 0;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m))
      p[i++] = Eigen::Vector3d(m.point(v).x(), m.point(v).y(), m.point(v).z());
    g = (p[0] + p[1] + p[2]) / 3;
    return 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm();
  };
  for (auto f : m.faces()) {
    Eigen::Vector3d g;
    const double w = centroid_area(f, g);
    c += w * g, total += w;
  }
  c /= total;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (auto f : m.faces()) {
    Eigen::Vector3d g;
    const double w = centroid_area(f, g);
    cov += w * (g - c) * (g - c).transpose();
  }
  Eigen::Vector3d e = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(2 - axis);
  int big = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(e[i]) > std::abs(e[big])) big = i;
  if (e[big] < 0) e = -e;
  auto along = [&](const Point_3& p) { return (Eigen::Vector3d(p.x(), p.y(), p.z()) - c).dot(e); };
  double lo = 1e300, hi = -1e300;
  for (auto v : m.vertices()) lo = std::min(lo, along(m.point(v))), hi = std::max(hi, along(m.point(v)));
  const double cut = lo + at * (hi - lo), half = half_band * (hi - lo);
  ScoreboardSplit sp{faces_where(m, [&](const Point_3& g) { return along(g) <= cut + half; }),
                     faces_where(m, [&](const Point_3& g) { return along(g) >= cut - half; })};
  // As graft reads the case's files: a vertex where two parts of a side touch is split in two.
  CGAL::Polygon_mesh_processing::duplicate_non_manifold_vertices(sp.a);
  CGAL::Polygon_mesh_processing::duplicate_non_manifold_vertices(sp.b);
  move(sp.b, Transform::from_matrix(motion));  // the motion the case drew (its motion.txt)
  return sp;
}

// Snaps a scoreboard split with --anchor-a and expects the model back whole: snapped, the
// fit laying B on A to 1e-6 of the diagonal, one closed piece, no crossing pair beyond the
// model's own, within 1% of the diagonal of it. Returns the result for further checks.
SnapResult expect_snapped_whole(const SurfaceMesh& model, const ScoreboardSplit& sp) {
  SnapOptions opt;
  opt.anchor_a = true;
  SurfaceMesh oa, ob, merged;
  const SnapResult r = snap(sp.a, sp.b, opt, oa, ob, &merged);
  EXPECT_EQ(r.status, SnapStatus::snapped) << r.message;
  if (r.status != SnapStatus::snapped) return r;
  EXPECT_LT(r.fit_after, 1e-6 * diagonal(model));
  EXPECT_TRUE(CGAL::is_closed(merged));
  EXPECT_EQ(inspect_mesh(merged).components, 1u);
  std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> own, now;
  CGAL::Polygon_mesh_processing::self_intersections(model, std::back_inserter(own));
  CGAL::Polygon_mesh_processing::self_intersections(merged, std::back_inserter(now));
  EXPECT_LE(now.size(), own.size());
  EXPECT_LT(test::hausdorff_distance(merged, model), 0.01 * diagonal(model));
  return r;
}

TEST(Snap, ASharedJoinIsNotFlawedByTheRegionsOtherSheets) {
  SurfaceMesh man;
  read_mesh(sample("man.off"), man);
  const ScoreboardSplit sp =
      scoreboard_split(man, 1, 0.65, 0.01,
                       {0.99898198580513242, -0.013547898326136728, 0.043028438128509136, -0.0039749805706980118,
                        0.012146110083508455, 0.99939224993608178, 0.032674191306528759, -0.0065188257137912976,
                        -0.043444954214195822, -0.032118300369742593, 0.99853940870387559, 0.0075496139196463991});
  const SurfaceMesh &a = sp.a, &b = sp.b;
  SnapOptions opt;
  opt.anchor_a = true;
  SurfaceMesh oa, ob, merged;
  const SnapResult r = snap(a, b, opt, oa, ob, &merged);
  std::printf("status %s, fit %.3g -> %.3g, regions %.4g -> %.4g, shared %zu\n", to_string(r.status), r.fit_before,
              r.fit_after, r.mean_before, r.mean_after, r.shared_triangles);
  ASSERT_EQ(r.status, SnapStatus::snapped) << r.message;
  EXPECT_GT(r.shared_triangles, 0u);
  EXPECT_GT(r.mean_after, 0.3 * r.mean_before);  // what the gap check measures
  EXPECT_LT(test::hausdorff_distance(merged, man), 1e-6 * diagonal(man));
  EXPECT_EQ(merged.number_of_faces(), man.number_of_faces());
}

// The scoreboard's snap case cow/axis2_at35_band2, rebuilt: the cow split across its second
// axis at 35% (five loops: the legs and the body) with a band of 2%, B moved by the case's
// motion. At one loop the region is under an edge wide; the fit lays B on A to rounding, so
// the parts share that overlap as they lie and are joined on it (refused as not overlapping
// until 2026-12-25): one closed piece, the cow again.
TEST(Snap, AThinRegionTheFitHoldsIsJoined) {
  SurfaceMesh cow;
  read_mesh(sample("cow.off"), cow);
  const ScoreboardSplit sp = scoreboard_split(cow, 1, 0.35, 0.01,
                                              {0.99852833225306781, -0.051005652930578203, -0.018428050820213294, -0.0062238621458903945,
                            0.051548793463198551, 0.99821040665167338,  0.030310162401237222,  0.0016249951579354303,
                            0.01684908247933585,  -0.031215499698487543, 0.99937065245992607,  -0.0023162026744249662});
  expect_snapped_whole(cow, sp);
}

// A loop small beside the placement's error: the scoreboard's snap case cactus/axis2_at65_band2
// rebuilt (the cactus split across its second axis at 65%, a band of 2%, B moved by the case's
// motion: 2.7% of the diagonal and 1.4 degrees). The arm's loops (radius 0.056) lie 0.029
// apart, more than max_gap (half a radius); until 2026-12-25 the pair was refused before the
// region fit was tried (not_enough_overlap). The fit is now given pairs up to twice max_gap, and
// after it the pair passes max_gap itself: B comes back to rounding and the merge is whole.
TEST(Snap, ALoopSmallBesideThePlacementsErrorIsFittedFirst) {
  SurfaceMesh cactus;
  read_mesh(sample("cactus.off"), cactus);
  const ScoreboardSplit sp = scoreboard_split(cactus, 1, 0.65, 0.01,
                                              {0.99996593242524123, 0.0042918043192308108, -0.0070508442475625535, 0.014261385035142984,
                            -0.0041256166917646607, 0.99971725488543917, 0.023417719172341464, -0.0067419536404581164,
                            0.0071493549240883971, -0.023387832306724109, 0.99970090328265793, 0.022551133478466066});
  const SnapResult r = expect_snapped_whole(cactus, sp);
  EXPECT_GT(r.fit_before, 0.01 * diagonal(cactus));
}

// A merge that does not give one clean mesh says so: the scoreboard's snap case
// man/axis2_at65_band5, rebuilt (the man split across his second axis at 65%, a band of 5%, B
// moved by the case's motion; until 2026-12-25 this test used the cow split at half its height,
// which snaps cleanly since the region fit samples the faces). The merge is one closed piece
// but its seam crosses faces where his arms lie against his hips in the overlap: the merged
// mesh is written, status merge_flawed, with counts that are the mesh's own.
TEST(Snap, AFlawedMergeHasItsOwnStatus) {
  SurfaceMesh man;
  read_mesh(sample("man.off"), man);
  const ScoreboardSplit sp = scoreboard_split(man, 1, 0.65, 0.025,
                                              {0.99852966424625322,  0.050606179054145765,  -0.01942998357705223, 0.0022020472245259035,
                            -0.050325566875771062, 0.99862512464673181,  0.014669619726891722, 0.0025814628034348482,
                            0.020145643174073039, -0.013670225522611337, 0.99970359506969053,  -0.001486454660579221});
  SnapOptions opt;
  opt.anchor_a = true;
  SurfaceMesh oa, ob, merged;
  const SnapResult r = snap(sp.a, sp.b, opt, oa, ob, &merged);
  ASSERT_EQ(r.status, SnapStatus::merge_flawed) << to_string(r.status) << " " << r.message;
  EXPECT_TRUE(is_flawed(r.status));
  ASSERT_GT(merged.number_of_faces(), 0u);
  const MeshReport rep = inspect_mesh(merged);
  EXPECT_EQ(rep.border_loops, r.open_loops);
  EXPECT_EQ(rep.components, r.pieces);
  EXPECT_GT(r.new_self_intersections, 0u);
  std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> own, now;
  CGAL::Polygon_mesh_processing::self_intersections(man, std::back_inserter(own));
  CGAL::Polygon_mesh_processing::self_intersections(merged, std::back_inserter(now));
  EXPECT_LE(now.size(), own.size() + r.new_self_intersections);
  EXPECT_NE(r.message.find("crossing faces"), std::string::npos);
  // The same parts without merging are snapped: the flaw is the merge's.
  opt.merge = false;
  EXPECT_EQ(snap(sp.a, sp.b, opt, oa, ob).status, SnapStatus::snapped);
}

}  // namespace graft::test
