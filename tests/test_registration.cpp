// SPDX-License-Identifier: GPL-3.0-or-later
#include "test_support.h"

#include <graft/core/mesh_report.h>
#include <graft/core/selection.h>
#include <graft/core/transform_mesh.h>
#include <graft/io/read_mesh.h>
#include <graft/registration/align.h>
#include <graft/registration/internal/plane_moments.h>
#include <graft/registration/kd_tree.h>

#include <CGAL/Polygon_mesh_processing/remesh.h>

#include <cmath>
#include <random>

using namespace graft;

namespace {

constexpr double pi = 3.14159265358979323846;

// How far `c` (which should be the identity) is from it.
struct Residual {
  double degrees, translation, scale;
};
Residual residual(const Transform& c, const std::array<double, 3>& at) {
  const auto& m = c.matrix();
  const double s = std::cbrt(std::abs(c.determinant()));
  const double tr = (m[0] + m[5] + m[10]) / s;
  const double degrees = std::acos(std::clamp((tr - 1) / 2, -1.0, 1.0)) * 180 / pi;
  const auto q = c.apply(at);
  const double t =
      std::sqrt((q[0] - at[0]) * (q[0] - at[0]) + (q[1] - at[1]) * (q[1] - at[1]) + (q[2] - at[2]) * (q[2] - at[2]));
  return {degrees, t, std::abs(s - 1)};
}

Transform random_placement(std::mt19937& rng, double diag, double max_degrees, double scale_lo, double scale_hi) {
  std::uniform_real_distribution<double> u(-1, 1), deg(0, max_degrees), sc(std::log(scale_lo), std::log(scale_hi));
  double ax[3] = {u(rng), u(rng), u(rng)};
  if (std::abs(ax[0]) + std::abs(ax[1]) + std::abs(ax[2]) < 1e-3) ax[0] = 1;
  std::array<double, 3> t{u(rng), u(rng), u(rng)};
  const double len = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
  const double d = std::uniform_real_distribution<double>(0, diag)(rng);
  const double s = std::exp(sc(rng));
  return Transform::scaling(s)
      .then(Transform::rotation(ax[0], ax[1], ax[2], deg(rng)))
      .then(Transform::translation(d * t[0] / len, d * t[1] / len, d * t[2] / len));
}

std::array<double, 3> centroid(const PointCloud& c) {
  std::array<double, 3> s{0, 0, 0};
  for (const auto& p : c.points)
    for (int k = 0; k < 3; ++k) s[k] += p[k] / static_cast<double>(c.size());
  return s;
}

SurfaceMesh load(const char* name) {
  SurfaceMesh m;
  read_mesh(test::sample(name), m);
  return m;
}

}  // namespace

TEST(KdTree, IsExactAgainstBruteForce) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<KdTree::Point> pts(5000);
  for (auto& p : pts) p = {u(rng), u(rng), 0.1 * u(rng)};
  pts.push_back(pts[17]);  // a duplicate: ties go to the smaller index
  const KdTree tree(pts);
  auto brute_force = [&](const KdTree::Point& p, double& bd) {  // first index of the least distance
    std::uint32_t best = 0;
    bd = 1e300;
    for (std::uint32_t i = 0; i < pts.size(); ++i) {
      const double d = (p[0] - pts[i][0]) * (p[0] - pts[i][0]) + (p[1] - pts[i][1]) * (p[1] - pts[i][1]) +
                       (p[2] - pts[i][2]) * (p[2] - pts[i][2]);
      if (d < bd) bd = d, best = i;
    }
    return best;
  };
  for (int q = 0; q < 500; ++q) {
    const KdTree::Point p{1.2 * u(rng), 1.2 * u(rng), 0.3 * u(rng)};
    double bd = 0;
    const std::uint32_t best = brute_force(p, bd);
    double d2 = 0;
    EXPECT_EQ(tree.nearest(p, 1e300, d2), best);
    EXPECT_EQ(d2, bd);
    EXPECT_EQ(tree.nearest(p, 1e300, d2, static_cast<std::uint32_t>(q)), best);  // a hint changes nothing
    EXPECT_EQ(tree.nearest(p, 0.5 * bd, d2), KdTree::none);                      // beyond the radius
  }
  double d2 = 0;
  EXPECT_EQ(tree.nearest(pts[17], 1e300, d2), 17u);
  // Hinted by the answer for a nearby query, as ICP does: the neighbour-list shortcut must
  // agree with brute force, also when the hint is no longer the nearest.
  std::size_t changed = 0;
  for (int q = 0; q < 2000; ++q) {
    const KdTree::Point p{u(rng), u(rng), 0.1 * u(rng)};
    const KdTree::Point p2{p[0] + 0.01 * u(rng), p[1] + 0.01 * u(rng), p[2] + 0.01 * u(rng)};
    const std::uint32_t hint = tree.nearest(p, 1e300, d2);
    double bd = 0;
    const std::uint32_t best = brute_force(p2, bd);
    changed += best != hint;
    EXPECT_EQ(tree.nearest(p2, 1e300, d2, hint), best);
    EXPECT_EQ(d2, bd);
    EXPECT_EQ(tree.nearest(p2, 0.99 * bd, d2, hint), KdTree::none);
  }
  EXPECT_GT(changed, 100u);  // the test does exercise hints that are not the answer
  // The runner-up bounds that let ICP skip queries: nearest_two() and nearest_certified()
  // return the brute-force nearest, and `second` never exceeds the true second distance.
  auto brute_two = [&](const KdTree::Point& p, double& d1, double& d2nd) {
    d1 = d2nd = 1e300;
    std::uint32_t best = KdTree::none;
    for (std::uint32_t i = 0; i < pts.size(); ++i) {
      const double d = (p[0] - pts[i][0]) * (p[0] - pts[i][0]) + (p[1] - pts[i][1]) * (p[1] - pts[i][1]) +
                       (p[2] - pts[i][2]) * (p[2] - pts[i][2]);
      if (d < d1)
        d2nd = d1, d1 = d, best = i;
      else if (d < d2nd)
        d2nd = d;
    }
    return best;
  };
  std::size_t certified = 0, walked = 0;
  for (int q = 0; q < 2000; ++q) {
    const KdTree::Point p{u(rng), u(rng), 0.1 * u(rng)};
    const KdTree::Point p2{p[0] + 0.03 * u(rng), p[1] + 0.03 * u(rng), p[2] + 0.03 * u(rng)};
    const std::uint32_t hint = tree.nearest(p, 1e300, d2);
    double b1 = 0, b2 = 0, second = 0;
    const std::uint32_t best = brute_two(p2, b1, b2);
    EXPECT_EQ(tree.nearest_two(p2, 1e300, d2, second, hint), best);
    EXPECT_EQ(d2, b1);
    EXPECT_NEAR(second, std::sqrt(b2), 1e-12);
    EXPECT_EQ(tree.nearest_two(p2, 1e300, d2, second), best);  // no hint
    const double limit = 0.5 * (b1 + b2);                      // between the two: the runner-up is out of reach
    EXPECT_EQ(tree.nearest_two(p2, limit, d2, second, hint), best);
    EXPECT_LE(second, std::sqrt(b2));
    EXPECT_GE(second, std::sqrt(b1));
    const std::uint32_t c = tree.nearest_certified(p2, hint, d2, second);
    if (c == KdTree::none) continue;
    ++certified;
    walked += c != hint;
    EXPECT_EQ(c, best);
    EXPECT_EQ(d2, b1);
    EXPECT_LE(second, std::sqrt(b2) + 1e-12);
    EXPECT_GE(second, std::sqrt(b1) - 1e-12);
  }
  EXPECT_GT(certified, 1000u);
  EXPECT_GT(walked, 100u);  // answers found by walking from a hint that was not the nearest
  // Fewer points than a neighbour list holds.
  const std::vector<KdTree::Point> few{{0, 0, 0}, {1, 0, 0}, {0, 2, 0}};
  const KdTree small(few);
  EXPECT_EQ(small.nearest({0.9, 0.1, 0}, 1e300, d2, 2), 1u);
  EXPECT_EQ(small.nearest({0.1, 1.5, 0}, 1e300, d2, 0), 2u);
}

TEST(Icp, PrincipalFrameOfABox) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  PointCloud c;
  for (int i = 0; i < 20000; ++i) c.points.push_back({1 + 3 * u(rng), 2 + 0.2 * u(rng), 3 + u(rng)});
  const PrincipalFrame f = principal_frame(c);
  EXPECT_NEAR(f.centroid[0], 1, 0.05);
  EXPECT_NEAR(f.centroid[1], 2, 0.01);
  EXPECT_NEAR(std::abs(f.axes[0][0]), 1, 1e-3);  // longest: x
  EXPECT_NEAR(std::abs(f.axes[1][2]), 1, 1e-3);  // then z
  EXPECT_NEAR(std::abs(f.axes[2][1]), 1, 1e-3);  // then y
  EXPECT_NEAR(f.spread[0], 3 / std::sqrt(3.0), 0.03);
  const auto& x = f.axes[0];
  const auto& y = f.axes[1];
  const auto& z = f.axes[2];
  EXPECT_NEAR(x[1] * y[2] - x[2] * y[1], z[0], 1e-12);  // right-handed
  EXPECT_THROW(principal_frame(PointCloud{}), Error);
}

TEST(Align, RecoversRandomPlacementsOfSampleParts) {
  std::mt19937 rng(11);
  for (const char* name : {"camel.off", "elephant.off"}) {
    const SurfaceMesh a = load(name);
    const MeshReport ra = inspect_mesh(a);
    // The front half of the model (its own coordinates), on both.
    BoxSelection front{ra.bbox_min, ra.bbox_max};
    front.min[2] = 0.5 * (ra.bbox_min[2] + ra.bbox_max[2]);
    const auto part = select_faces(a, front);
    const auto at = centroid(part_cloud(a, part));
    for (int trial = 0; trial < 3; ++trial) {
      for (bool with_scale : {false, true}) {
        const Transform t = random_placement(rng, ra.bbox_diagonal, 180, with_scale ? 0.5 : 1, with_scale ? 2 : 1);
        const SurfaceMesh b = transformed_copy(a, t);
        AlignOptions opt;
        opt.with_scale = with_scale;
        const AlignResult r = align_parts(a, part, b, part, opt);
        const Residual e = residual(t.then(r.transform), at);
        EXPECT_LT(e.degrees, 0.5) << name << " trial " << trial << " scale " << with_scale;
        EXPECT_LT(e.translation, 0.002 * ra.bbox_diagonal) << name << " trial " << trial;
        EXPECT_LT(e.scale, 0.005) << name << " trial " << trial;
        EXPECT_GT(r.fitness, 0.95) << name;
        EXPECT_FALSE(r.mirrored);
        EXPECT_EQ(r.status, AlignStatus::aligned) << name << " trial " << trial;
        EXPECT_GT(r.surface_fit, 0.99) << name;
      }
    }
  }
}

TEST(Align, RemeshedNoisyCopyAndDeterminism) {
  const SurfaceMesh a = load("camel.off");
  const MeshReport ra = inspect_mesh(a);
  SurfaceMesh copy = a;
  CGAL::Polygon_mesh_processing::isotropic_remeshing(faces(copy), 0.012, copy,
                                                     CGAL::parameters::number_of_iterations(2));
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(0, 0.001 * ra.bbox_diagonal / std::sqrt(3.0));
  for (auto v : copy.vertices()) {
    const auto& p = copy.point(v);
    copy.point(v) = Point_3(p.x() + noise(rng), p.y() + noise(rng), p.z() + noise(rng));
  }
  ASSERT_NE(copy.number_of_vertices(), a.number_of_vertices());  // other vertices, same shape
  BoxSelection head{ra.bbox_min, ra.bbox_max};
  head.min[2] = 0.2;  // the neck and head
  const auto part_a = select_faces(a, head), part_b = select_faces(copy, head);
  const auto at = centroid(part_cloud(a, part_a));
  for (int trial = 0; trial < 3; ++trial) {
    const Transform t = random_placement(rng, ra.bbox_diagonal, 180, 1, 1);
    const SurfaceMesh b = transformed_copy(copy, t);
    const AlignResult r = align_parts(a, part_a, b, part_b);
    const Residual e = residual(t.then(r.transform), at);
    EXPECT_LT(e.degrees, 0.5) << "trial " << trial;
    EXPECT_LT(e.translation, 0.002 * ra.bbox_diagonal) << "trial " << trial;
    EXPECT_GT(r.fitness, 0.9);
    EXPECT_TRUE(r.converged);
    EXPECT_EQ(r.status, AlignStatus::aligned) << "trial " << trial;
    if (trial == 0) {
      const AlignResult again = align_parts(a, part_a, b, part_b);
      EXPECT_EQ(again.transform.matrix(), r.transform.matrix());  // bit for bit
    }
  }
}

TEST(Align, PartInWholeFindsThePlaceOfThePart) {
  const SurfaceMesh a = load("camel.off");
  const MeshReport ra = inspect_mesh(a);
  // The head, selected on the camel, moved far away: aligned back onto the whole camel.
  Point_3 tip = a.point(*a.vertices().begin());
  for (auto v : a.vertices())
    if (a.point(v).z() > tip.z()) tip = a.point(v);
  const auto head = select_faces(a, SphereSelection{{tip.x(), tip.y(), tip.z()}, 0.12});
  ASSERT_LT(head.size(), a.number_of_faces() / 8);
  std::mt19937 rng(4);
  const auto at = centroid(part_cloud(a, head));
  for (int trial = 0; trial < 2; ++trial) {
    const Transform t = random_placement(rng, ra.bbox_diagonal, 180, 1, 1);
    const SurfaceMesh b = transformed_copy(a, t);
    AlignOptions opt;
    const AlignResult r = align_parts(a, {}, b, head, opt);  // A's part: all of A
    const Residual e = residual(t.then(r.transform), at);
    EXPECT_LT(e.degrees, 0.5) << "trial " << trial;
    EXPECT_LT(e.translation, 0.002 * ra.bbox_diagonal) << "trial " << trial;
    EXPECT_GT(r.hypotheses, 24);  // regions of A were tried
    EXPECT_EQ(r.status, AlignStatus::aligned) << "trial " << trial;
  }
  // At an unknown scale: the head of a copy half or twice as large, turned and moved anywhere,
  // is found on the whole camel with its size.
  for (const double scale : {0.55, 1.8}) {
    const Transform t = random_placement(rng, ra.bbox_diagonal, 180, scale, scale);
    const SurfaceMesh b = transformed_copy(a, t);
    AlignOptions opt;
    opt.with_scale = true;
    const AlignResult r = align_parts(a, {}, b, head, opt);
    const Residual e = residual(t.then(r.transform), at);
    EXPECT_LT(e.degrees, 0.5) << "scale " << scale;
    EXPECT_LT(e.translation, 0.002 * ra.bbox_diagonal) << "scale " << scale;
    EXPECT_LT(e.scale, 0.005) << "scale " << scale;
    EXPECT_NEAR(r.scale * scale, 1.0, 0.005);
    EXPECT_EQ(r.status, AlignStatus::aligned) << "scale " << scale;
  }
}

TEST(Align, AShapeThatIsNotOnAIsRough) {
  // A ball has no place on the camel where all of it lies on the camel's surface.
  const SurfaceMesh camel = load("camel.off");
  const SurfaceMesh ball = test::to_mesh(test::sphere_soup(0.08, {3, 0, 0}, 16, 32));
  AlignOptions opt;
  opt.with_scale = true;
  const AlignResult r = align_parts(camel, {}, ball, {}, opt);
  EXPECT_EQ(r.status, AlignStatus::rough);
  EXPECT_LT(r.surface_fit, 0.8);
  EXPECT_GT(r.score, 0.1);
  // Bad options are errors, not statuses.
  AlignOptions bad;
  bad.fit_tolerance = 0;
  test::expect_error([&] { align_parts(camel, {}, ball, {}, bad); }, ErrorCategory::invalid_argument,
                     {"fit_tolerance"});
  AlignOptions no_region;
  no_region.min_region = 0;  // would never reach a radius
  test::expect_error([&] { align_parts(camel, {}, ball, {}, no_region); }, ErrorCategory::invalid_argument,
                     {"min_region"});
}

TEST(Align, PartialOverlapOfTheParts) {
  const SurfaceMesh a = load("camel.off");
  const MeshReport ra = inspect_mesh(a);
  BoxSelection back{ra.bbox_min, ra.bbox_max}, front{ra.bbox_min, ra.bbox_max};
  back.max[2] = 0.3;    // A's part: z <= 0.3
  front.min[2] = -0.3;  // B's part: z >= -0.3; they share -0.3..0.3
  const auto part_a = select_faces(a, back), part_b = select_faces(a, front);
  std::mt19937 rng(9);
  const Transform t = random_placement(rng, ra.bbox_diagonal, 60, 1, 1);
  const SurfaceMesh b = transformed_copy(a, t);
  AlignOptions opt;
  opt.trim_fraction = 0.6;
  const AlignResult r = align_parts(a, part_a, b, part_b, opt);
  const Residual e = residual(t.then(r.transform), {0, 0, 0});
  EXPECT_LT(e.degrees, 0.5);
  EXPECT_LT(e.translation, 0.002 * ra.bbox_diagonal);
  EXPECT_GT(r.fitness, 0.55);
  EXPECT_LT(r.fitness, 0.95);  // the part of B beyond A's part has no partner
  EXPECT_EQ(r.status, AlignStatus::aligned);  // as much of B's part on A as trim_fraction expects
}

TEST(Align, DegeneratePartsAndMirrors) {
  // A plane: in-plane placement is arbitrary, but the plane must land on the plane.
  test::Soup grid;
  const int n = 30;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) grid.points.push_back({i / double(n), j / double(n), 0});
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const std::size_t v = i * (n + 1) + j;
      grid.faces.push_back({v, v + n + 1, v + 1});
      grid.faces.push_back({v + 1, v + n + 1, v + n + 2});
    }
  const SurfaceMesh plane = test::to_mesh(grid);
  const Transform t = parse_transform("rotate:1,2,3,50;translate:0.3,-2,1");
  const SurfaceMesh moved = transformed_copy(plane, t);
  const AlignResult r = align_parts(plane, {}, moved, {});
  const Transform back = t.then(r.transform);
  for (const auto& p : grid.points) EXPECT_NEAR(back.apply(p)[2], 0.0, 1e-3);
  EXPECT_GT(r.fitness, 0.8);
  EXPECT_EQ(r.status, AlignStatus::ambiguous);  // it fits as well turned or slid in its plane

  // A sphere: the centre is recovered, the turn is arbitrary.
  const SurfaceMesh ball = test::to_mesh(test::sphere_soup(1.0, {0, 0, 0}, 24, 48));
  const SurfaceMesh ball2 = transformed_copy(ball, parse_transform("rotate:0,1,0,33;translate:2,3,4"));
  const AlignResult rb = align_parts(ball, {}, ball2, {});
  const auto c = rb.transform.apply({2, 3, 4});
  EXPECT_LT(std::abs(c[0]) + std::abs(c[1]) + std::abs(c[2]), 1e-3);
  EXPECT_GT(rb.surface_fit, 0.99);  // on the sphere (its vertices need not meet the other's)
  EXPECT_EQ(rb.status, AlignStatus::ambiguous);  // every turn about the centre fits as well

  // A mirrored copy is only matched when mirrors are allowed. The reference is the known
  // transform: with mirrors, every vertex of the copy goes back onto its own original.
  const SurfaceMesh camel = load("camel.off");
  const MeshReport rc = inspect_mesh(camel);
  const Transform mirror = parse_transform("mirror:0,0,1;rotate:1,0,0,20");
  const SurfaceMesh mirrored = transformed_copy(camel, mirror);
  auto largest_vertex_gap = [&](const Transform& back) {
    double worst = 0;
    auto it = mirrored.vertices().begin();
    for (auto v : camel.vertices()) {
      const auto& p = camel.point(v);
      const auto& q = mirrored.point(*it++);
      const auto b = back.apply({q.x(), q.y(), q.z()});
      worst = std::max(worst, std::sqrt(CGAL::square(b[0] - p.x()) + CGAL::square(b[1] - p.y()) + CGAL::square(b[2] - p.z())));
    }
    return worst;
  };
  ASSERT_GT(largest_vertex_gap(Transform()), 0.3 * rc.bbox_diagonal);  // the copy is elsewhere
  AlignOptions mo;
  mo.allow_mirror = true;
  const AlignResult rm = align_parts(camel, {}, mirrored, {}, mo);
  EXPECT_TRUE(rm.mirrored);
  EXPECT_EQ(rm.status, AlignStatus::aligned);
  EXPECT_LT(rm.transform.determinant(), 0);
  EXPECT_LT(rm.rms, 0.002 * rc.bbox_diagonal);
  EXPECT_LT(largest_vertex_gap(rm.transform), 0.002 * rc.bbox_diagonal);
  // Without mirrors: only rotations are tried and returned, so the copy cannot go back vertex
  // for vertex (the camel is nearly symmetric left to right, so a turn can still lay it close
  // to the original, but with its left and right swapped).
  const AlignResult rr = align_parts(camel, {}, mirrored, {});
  EXPECT_FALSE(rr.mirrored);
  EXPECT_GT(rr.transform.determinant(), 0);
  EXPECT_NEAR(rr.scale, 1.0, 1e-12);
  EXPECT_GT(largest_vertex_gap(rr.transform), 0.05 * rc.bbox_diagonal);
  EXPECT_GT(rr.rms, 2 * rm.rms);

  test::expect_error([&] { align_parts(camel, {999999}, camel, {}); }, ErrorCategory::invalid_argument,
                     {"out of range"});
  test::expect_error([&] { align_parts(SurfaceMesh(), {}, camel, {}); }, ErrorCategory::invalid_mesh,
                     {"mesh A", "no faces"});
}

TEST(Icp, WholeMeshFromANearbyStart) {
  const SurfaceMesh a = load("elephant.off");
  const Transform t = parse_transform("rotate:1,1,0,8;translate:0.02,0.01,0");
  const SurfaceMesh b = transformed_copy(a, t);
  IcpOptions opt;
  opt.max_correspondence_distance = 0.2;
  opt.max_iterations = 50;
  const IcpResult r = icp_meshes(a, b, Transform(), opt);
  const Residual e = residual(t.then(r.transform), {0, 0, 0});
  EXPECT_TRUE(r.converged);
  EXPECT_LT(e.degrees, 0.01);
  EXPECT_LT(e.translation, 1e-4);
  EXPECT_GT(r.fitness, 0.99);
  EXPECT_LT(r.rms, 1e-4);
  test::expect_error([&] { icp(IcpTarget(part_cloud(a)), PointCloud{}, Transform(), opt); },
                     ErrorCategory::invalid_argument, {"source point set is empty"});
  opt.max_correspondence_distance = 0;
  test::expect_error([&] { icp_meshes(a, b, Transform(), opt); }, ErrorCategory::invalid_argument,
                     {"max_correspondence_distance"});
}

// The point-to-plane system from pair moments equals the sum of the pairs' rows, at any
// rigid transform (the moments are made once, the transforms vary).
TEST(Icp, PlaneMomentsGiveTheRowSums) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  struct Pair {
    std::array<double, 3> s, n;
    double qn, w;
  };
  std::vector<Pair> pairs(200);
  internal::PairMoments m;
  for (auto& p : pairs) {
    p.s = {50 * u(rng), 50 * u(rng), 50 * u(rng)};
    Eigen::Vector3d n(u(rng), u(rng), u(rng));
    n.normalize();
    p.n = {n[0], n[1], n[2]};
    p.qn = 10 * u(rng);
    p.w = 1 + u(rng) * 0.5;
    m.add(p.w, p.s, p.n, p.qn);
  }
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Matrix3d M =
        Eigen::AngleAxisd(2 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
    const Eigen::Vector3d t(10 * u(rng), 10 * u(rng), 10 * u(rng));
    std::array<double, 35> direct{}, moments{};
    for (const auto& p : pairs) {
      const Eigen::Vector3d s(p.s[0], p.s[1], p.s[2]), n(p.n[0], p.n[1], p.n[2]);
      const Eigen::Vector3d x = M * s + t, c = x.cross(n);
      const double row[6] = {c[0], c[1], c[2], n[0], n[1], n[2]};
      const double r = p.qn - x.dot(n);
      int k = 0;
      for (int i = 0; i < 6; ++i)
        for (int j = i; j < 6; ++j) direct[k++] += p.w * row[i] * row[j];
      for (int i = 0; i < 6; ++i) direct[28 + i] += p.w * r * row[i];
    }
    internal::plane_system(m, M, t, moments.data());
    for (std::size_t i = 0; i < direct.size(); ++i)
      EXPECT_NEAR(moments[i], direct[i], 1e-9 * (1 + std::abs(direct[i]))) << "entry " << i << ", trial " << trial;
  }
}
