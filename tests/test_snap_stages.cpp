// SPDX-License-Identifier: GPL-3.0-or-later
// The snapping pipeline's stages on their own (internal headers): the region fit
// (snapping/internal/region_fit.h), the overlap cut (snapping/internal/overlap_cut.h) and the
// shared join (snapping/internal/shared_join.h), on
// the cow cut across its middle into two parts that share a band, against what the cut made:
// the band's middle, and the motion the test applied.
#include "support/snap_scenes.h"
#include "test_support.h"

#include <graft/io/read_mesh.h>
#include <graft/snapping/snap_impl.h>  // the stages, through the pipeline it includes
#include <graft/snapping/internal/overlap_cut.h>
#include <graft/snapping/internal/region_fit.h>
#include <graft/snapping/internal/shared_join.h>

#include <CGAL/Polygon_mesh_processing/bbox.h>

#include <cmath>
#include <map>

namespace graft::test {
namespace {

using namespace graft::internal::snapping;

// The cow's faces with centroid x below x0 + d (A) and above x0 - d (B): A and B share the band
// |x - x0| < d vertex for vertex.
struct Band {
  SurfaceMesh a, b;
  double x0 = 0, d = 0, diag = 0;
  Band() {
    SurfaceMesh cow;
    read_mesh(sample("cow.off"), cow);
    const auto box = CGAL::Polygon_mesh_processing::bbox(cow);
    x0 = 0.5 * (box.xmin() + box.xmax()), d = 0.06 * (box.xmax() - box.xmin());
    diag = std::sqrt(std::pow(box.xmax() - box.xmin(), 2) + std::pow(box.ymax() - box.ymin(), 2) +
                     std::pow(box.zmax() - box.zmin(), 2));
    a = scenes::faces_where(cow, [&](const Point_3& c) { return c.x() < x0 + d; });
    b = scenes::faces_where(cow, [&](const Point_3& c) { return c.x() > x0 - d; });
  }
};
const Band& band() {
  static const Band s;
  return s;
}

Affine motion(double degrees, const V3& centre, const V3& shift) {
  Affine t;
  t.A = Eigen::AngleAxisd(degrees * 3.14159265358979323846 / 180, Eigen::Vector3d(0.3, 1, 0.2).normalized())
            .toRotationMatrix();
  const Eigen::Vector3d c(centre[0], centre[1], centre[2]);
  t.b = c - t.A * c + Eigen::Vector3d(shift[0], shift[1], shift[2]);
  return t;
}

double largest_gap(const Affine& x, const Affine& y, const std::vector<V3>& at) {
  double worst = 0;
  for (const auto& p : at) {
    const V3 u = x(p), v = y(p);
    worst = std::max(worst, std::sqrt(dot(sub(u, v), sub(u, v))));
  }
  return worst;
}

TEST(SnapStages, SharedJoinGivesTheMeshBack) {
  const Band& s = band();
  SurfaceMesh cow;
  read_mesh(sample("cow.off"), cow);
  const Part a = make_part(s.a), b = make_part(s.b);
  std::vector<std::uint32_t> all_a(a.size()), all_b(b.size());
  for (std::uint32_t v = 0; v < a.size(); ++v) all_a[v] = v;
  for (std::uint32_t v = 0; v < b.size(); ++v) all_b[v] = v;
  SurfaceMesh out;
  SnapResult r;
  ASSERT_TRUE(merge_shared(a, b, all_a, all_b, false, out, r));
  // The band's triangles once: the cow's faces, each of its points where it was, closed.
  EXPECT_GT(r.shared_triangles, 100u);
  EXPECT_EQ(out.number_of_faces(), cow.number_of_faces());
  EXPECT_EQ(out.number_of_vertices(), cow.number_of_vertices());
  EXPECT_TRUE(CGAL::is_closed(out));
  EXPECT_EQ(r.open_loops, 0u);
  EXPECT_EQ(r.new_self_intersections, 0u);
  std::map<std::array<double, 3>, int> at;
  for (auto v : cow.vertices()) at[{cow.point(v).x(), cow.point(v).y(), cow.point(v).z()}] = 1;
  std::size_t moved = 0;
  for (auto v : out.vertices()) moved += !at.count({out.point(v).x(), out.point(v).y(), out.point(v).z()});
  EXPECT_EQ(moved, 0u);
  // B moved by a thousandth of the diagonal shares nothing: no join, nothing written.
  SurfaceMesh shifted = s.b;
  for (auto v : shifted.vertices()) shifted.point(v) = shifted.point(v) + Kernel::Vector_3(1e-3 * s.diag, 0, 0);
  const Part c = make_part(shifted);
  std::vector<std::uint32_t> all_c(c.size());
  for (std::uint32_t v = 0; v < c.size(); ++v) all_c[v] = v;
  SurfaceMesh none_out;
  SnapResult q;
  EXPECT_FALSE(merge_shared(a, c, all_a, all_c, false, none_out, q));
  EXPECT_TRUE(none_out.is_empty());
}

}  // namespace

// half_of(t) done twice is t, for rigid motions up to large angles.
TEST(SnapStages, HalfOfAMotionTwiceIsTheMotion) {
  const std::vector<V3> at{{0, 0, 0}, {1, 0, 0}, {0, 2, -1}, {-3, 1, 5}};
  for (double degrees : {0.0, 3.0, 40.0, 170.0}) {
    SCOPED_TRACE(degrees);
    const Affine t = motion(degrees, {0.5, -1, 2}, {0.1, 0.2, -0.3});
    const Affine h = half_of(t);
    EXPECT_LT(largest_gap(h.then(h), t, at), 1e-9);
    EXPECT_NEAR(std::abs(h.A.determinant()), 1.0, 1e-12);
  }
}

// The region fit registers B's strip onto A's: a turn of 3 degrees and a push of 1% of the
// diagonal are undone to rounding; parts that do not meet get no motion.
TEST(SnapStages, RegionFitUndoesTheMotionOfB) {
  const Band& s = band();
  const Part a = make_part(s.a);
  Part b = make_part(s.b);
  ASSERT_EQ(a.loops.size(), 1u);
  ASSERT_EQ(b.loops.size(), 1u);
  const double edge = 0.5 * (a.mean_edge + b.mean_edge), R = 3 * s.d;
  const Affine t = motion(3, {s.x0, 0, 0}, {0.01 * s.diag, -0.005 * s.diag, 0});
  for (auto& p : b.pos) p = t(p);
  const Growth gb = border_distance(b, 1.5 * R);
  const RegionFit fit = fit_regions(a, b, gb, {R}, edge);
  std::printf("region fit: %zu pairs, median gap %.3g -> %.3g (edge %.3g), %d iterations\n", fit.pairs, fit.before,
              fit.after, edge, fit.iterations);
  ASSERT_TRUE(fit.improved);
  EXPECT_GT(fit.pairs, 50u);
  EXPECT_GT(fit.before, 0.1 * edge);
  EXPECT_LT(fit.after, 1e-6 * s.diag);
  // The fit is the inverse of t: t, then the fit, leaves B's points where they were.
  std::vector<V3> at;
  for (std::size_t i = 0; i < b.rest.size(); i += 97) at.push_back(b.rest[i]);
  EXPECT_LT(largest_gap(t.then(fit.motion), Affine(), at), 1e-6 * s.diag);

  // A thin measured overlap (two edges) and B put down farther off than that strip is wide (a
  // push of 3% of the diagonal, a turn of 5 degrees): still undone.
  {
    Part b2 = make_part(s.b);
    const double thin = 2 * edge;
    const Affine t2 = motion(5, {s.x0, 0, 0}, {0.01 * s.diag, 0.02 * s.diag, -0.02 * s.diag});
    for (auto& p : b2.pos) p = t2(p);
    const RegionFit fit2 = fit_regions(a, b2, border_distance(b2, 1.5 * thin), {thin}, edge);
    std::printf("thin: %zu pairs, median gap %.3g -> %.3g\n", fit2.pairs, fit2.before, fit2.after);
    ASSERT_TRUE(fit2.improved);
    EXPECT_LT(fit2.after, 1e-6 * s.diag);
    EXPECT_LT(largest_gap(t2.then(fit2.motion), Affine(), at), 1e-6 * s.diag);
  }

  // B moved away by twice its size: nothing to register.
  Part far = make_part(s.b);
  for (auto& p : far.pos) p[1] += s.diag;
  const RegionFit none = fit_regions(a, far, border_distance(far, 1.5 * R), {R}, edge);
  EXPECT_FALSE(none.improved);
  EXPECT_LT(largest_gap(none.motion, Affine(), at), 1e-12);
}

// The overlap cut keeps each point of the shared band on the part it lies deeper in: A keeps
// the band's points before its middle, B those after it, each point by one part only (ties to
// A), and the points away from the band are not decided (f = 1e30).
TEST(SnapStages, OverlapCutSplitsTheBandAtItsMiddle) {
  const Band& s = band();
  const Part a = make_part(s.a), b = make_part(s.b);
  const double edge = 0.5 * (a.mean_edge + b.mean_edge);
  PartCut ca, cb;
  overlap_cut(a, b, 8 * s.d, 0.5 * edge, ca, cb);
  ASSERT_EQ(ca.f.size(), a.size());
  ASSERT_EQ(cb.f.size(), b.size());
  // The band's vertices, shared by position.
  std::map<std::array<double, 3>, std::uint32_t> in_b;
  for (std::uint32_t v = 0; v < b.size(); ++v) in_b[{b.pos[v][0], b.pos[v][1], b.pos[v][2]}] = v;
  std::size_t shared = 0, both = 0, neither = 0, wrong_side = 0;
  for (std::uint32_t v = 0; v < a.size(); ++v) {
    const auto it = in_b.find({a.pos[v][0], a.pos[v][1], a.pos[v][2]});
    if (it == in_b.end()) {
      EXPECT_GT(ca.f[v], 0) << "A's own vertex " << v << " is cut away";
      continue;
    }
    if (a.on_border[v] || b.on_border[it->second]) continue;  // a border point lies on no surface of the other
    ++shared;
    const bool keep_a = ca.f[v] > 0, keep_b = cb.f[it->second] > 0;
    both += keep_a && keep_b;
    neither += !keep_a && !keep_b;
    // More than an edge from the middle, the side is clear.
    const double x = a.pos[v][0] - s.x0;
    if (std::abs(x) > 1.5 * edge) wrong_side += keep_a != (x < 0);
  }
  std::printf("overlap cut: %zu shared band points, covered %zu of A and %zu of B\n", shared, ca.covered, cb.covered);
  EXPECT_GT(shared, 50u);
  EXPECT_EQ(both, 0u);
  EXPECT_EQ(neither, 0u);
  EXPECT_EQ(wrong_side, 0u);
  EXPECT_GE(ca.covered, shared);
  EXPECT_GE(cb.covered, shared);
  // Away from the band, B's vertices are its own.
  for (std::uint32_t v = 0; v < b.size(); ++v)
    if (b.pos[v][0] > s.x0 + s.d + 2 * edge) EXPECT_GT(cb.f[v], 0);
}

}  // namespace graft::test
