// SPDX-License-Identifier: GPL-3.0-or-later
// The snapping pipeline's stages on their own (internal headers): the loop pairing
// (snapping/internal/loop_pairing.h), the snapping region (snapping/internal/snap_region.h),
// the correspondence (snapping/internal/correspondence.h), the merge
// (snapping/internal/snap_merge.h), Soft-ICP (snapping/internal/soft_icp.h), the region fit (snapping/internal/region_fit.h), the
// overlap cut (snapping/internal/overlap_cut.h) and the shared join
// (snapping/internal/shared_join.h), on
// the cow cut across its middle into two parts that share a band, against what the cut made:
// the band's middle, and the motion the test applied.
#include "support/snap_scenes.h"
#include "test_support.h"

#include <graft/core/mesh_report.h>
#include <graft/io/read_mesh.h>
#include <graft/snapping/snap_impl.h>
#include <graft/snapping/internal/correspondence.h>
#include <graft/snapping/internal/loop_pairing.h>
#include <graft/snapping/internal/overlap_cut.h>
#include <graft/snapping/internal/region_fit.h>
#include <graft/snapping/internal/shared_join.h>
#include <graft/snapping/internal/snap_merge.h>
#include <graft/snapping/internal/snap_region.h>
#include <graft/snapping/internal/soft_icp.h>

#include <CGAL/Polygon_mesh_processing/bbox.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>

#include <cmath>
#include <map>
#include <numeric>
#include <set>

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

// The cow split with a band a third of an edge wide, about one row of faces: A and B share
// those faces but hardly a vertex off their borders, so the vertices alone give the fit next to
// no pairs (the snap family's coarse thin cases: the figure eight, the helmet, the coupling).
// The points inside the faces hold it: the motion is undone exactly.
TEST(SnapStages, RegionFitHoldsAThinOverlapOfACoarseMesh) {
  SurfaceMesh cow;
  read_mesh(sample("cow.off"), cow);
  const Band& s = band();
  const Part whole = make_part(cow);
  const double d = whole.mean_edge / 3;
  const SurfaceMesh ma = scenes::faces_where(cow, [&](const Point_3& c) { return c.x() < s.x0 + d; });
  const SurfaceMesh mb = scenes::faces_where(cow, [&](const Point_3& c) { return c.x() > s.x0 - d; });
  const Part a = make_part(ma);
  Part b = make_part(mb);
  ASSERT_EQ(a.loops.size(), 1u);
  ASSERT_EQ(b.loops.size(), 1u);
  std::size_t shared_inner = 0;  // vertices of B off its border that A holds off its own
  {
    std::set<std::array<double, 3>> inner_a;
    for (std::size_t v = 0; v < a.size(); ++v)
      if (!a.on_border[v]) inner_a.insert(a.rest[v]);
    for (std::size_t v = 0; v < b.size(); ++v) shared_inner += !b.on_border[v] && inner_a.count(b.rest[v]);
  }
  std::printf("thin band: %zu inner vertices shared\n", shared_inner);
  ASSERT_LT(shared_inner, 12u);  // too few for the fit on vertices alone
  const double edge = 0.5 * (a.mean_edge + b.mean_edge), R = 4 * edge;
  const Affine t = motion(3, {s.x0, 0, 0}, {0.008 * s.diag, -0.006 * s.diag, 0.004 * s.diag});
  for (auto& p : b.pos) p = t(p);
  const RegionFit fit = fit_regions(a, b, border_distance(b, 1.5 * R), {R}, edge);
  std::printf("thin band fit: %zu pairs, median gap %.3g -> %.3g\n", fit.pairs, fit.before, fit.after);
  ASSERT_TRUE(fit.improved);
  EXPECT_GE(fit.pairs, 12u);  // the driver takes the overlap as holding B (held)
  EXPECT_LT(fit.after, 1e-6 * s.diag);
  std::vector<V3> at;
  for (std::size_t i = 0; i < b.rest.size(); i += 97) at.push_back(b.rest[i]);
  EXPECT_LT(largest_gap(t.then(fit.motion), Affine(), at), 1e-6 * s.diag);
}

// The one loop pair of two parts, their zones as the driver builds them, the match scales and
// A's normals (B's are the caller's: it moves).
struct OnePair {
  Plan plan;
  Zone za, zb;
  MatchScales sc;
};
OnePair one_pair(Part& pa, Part& pb, const SnapOptions& opt) {
  OnePair o;
  o.plan = pair_loops(pa, pb, opt);
  EXPECT_EQ(o.plan.loop_a.size(), 1u);
  if (o.plan.loop_a.size() != 1) return o;
  const Probe qa = probe(pa, o.plan.loop_a, pb, o.plan.loop_b, opt), qb = probe(pb, o.plan.loop_b, pa, o.plan.loop_a, opt);
  build_zone(pa, o.plan.loop_a, qa, opt, o.za);
  build_zone(pb, o.plan.loop_b, qb, opt, o.zb);
  o.sc = match_scales(o.za, o.zb);
  vertex_normals(pa, o.za, o.za.normal);
  return o;
}

// The snapping region of each part is the band the parts share: from A's loop (at x0 + d)
// it reaches B's loop (at x0 - d), a geodesic size R of about the band's width 2d; each of its
// points' distances from the loop lies between the straight distance to the nearest loop
// vertex and the path along the edges, and none lies beyond B's loop; the same for B from the
// other side.
TEST(SnapStages, TheRegionIsTheBandThePartsShare) {
  const Band& s = band();
  const Part pa = make_part(s.a), pb = make_part(s.b);
  const SnapOptions opt;
  const Plan plan = pair_loops(pa, pb, opt);
  ASSERT_EQ(plan.loop_a.size(), 1u);
  const double edge = 0.5 * (pa.mean_edge + pb.mean_edge);
  for (int side = 0; side < 2; ++side) {
    const Part& x = side ? pb : pa;
    const Part& y = side ? pa : pb;
    const std::vector<int>& lx = side ? plan.loop_b : plan.loop_a;
    const std::vector<int>& ly = side ? plan.loop_a : plan.loop_b;
    const Probe pr = probe(x, lx, y, ly, opt);
    ASSERT_FALSE(pr.closest[0].empty()) << side;
    Zone z;
    build_zone(x, lx, pr, opt, z);
    ASSERT_EQ(z.R.size(), 1u);
    EXPECT_GT(z.R[0], 2 * s.d - 2 * edge) << side;
    EXPECT_LT(z.R[0], 1.5 * 2 * s.d) << side;
    const double far_x = side ? s.x0 + s.d : s.x0 - s.d;
    const auto& loop = x.loops[lx[0]];
    std::size_t inside = 0;
    for (std::uint32_t i = 0; i < z.vertex.size(); ++i) {
      if (!(z.d[i] <= z.R[0])) continue;
      ++inside;
      const V3& p = x.pos[z.vertex[i]];
      // Between the straight distance to the loop and the path along the edges. Known short:
      // the unfolding (BoundedDijkstra's fast-marching update) places one virtual point source
      // per triangle from two corners' distances, which, from a loop's many sources, can fall
      // below even the straight distance (by up to 16% here); the bound says how far.
      double straight = 1e300;  // to the loop's polyline
      for (std::size_t j = 0; j < loop.size(); ++j) {
        const V3 &u = x.pos[loop[j]], &w = x.pos[loop[(j + 1) % loop.size()]];
        const V3 e = sub(w, u);
        const double t = std::clamp(dot(sub(p, u), e) / std::max(dot(e, e), 1e-300), 0.0, 1.0);
        straight = std::min(straight, dist(p, V3{u[0] + t * e[0], u[1] + t * e[1], u[2] + t * e[2]}));
      }
      EXPECT_GE(z.d[i], 0.8 * straight) << side << " vertex " << z.vertex[i];
      const double along_edges = pr.growth.dist[z.vertex[i]];
      if (std::isfinite(along_edges)) EXPECT_LE(z.d[i], along_edges + 1e-9) << side << " vertex " << z.vertex[i];
      // not past the other loop (whose faces reach an edge beyond x0 -+ d) by more than two edges
      EXPECT_LE(side ? p[0] - far_x : far_x - p[0], 3 * edge) << side << " vertex " << z.vertex[i];
    }
    EXPECT_GT(inside, 50u) << side;
  }
}

// The correspondence on a known displacement: B moved by a tenth of an edge across the band,
// each of its region points that has a counterpart in A's region (the band's points are
// shared) is matched to that counterpart, at the displacement's length; matches with no
// counterpart (beyond A's border) carry no weight or are rejected as far.
TEST(SnapStages, CorrespondenceFindsTheKnownDisplacement) {
  const Band& s = band();
  Part pa = make_part(s.a), pb = make_part(s.b);
  const double edge = 0.5 * (pa.mean_edge + pb.mean_edge);
  const V3 shift{0, 0.1 * edge, 0.05 * edge};
  const std::vector<V3> home_of = pb.pos;  // where B's points were: A's, in the band
  for (auto& p : pb.pos) p = {p[0] + shift[0], p[1] + shift[1], p[2] + shift[2]};
  pb.rest = pb.pos;
  const SnapOptions opt;
  OnePair o = one_pair(pa, pb, opt);
  ASSERT_EQ(o.plan.loop_a.size(), 1u);
  const Zone &za = o.za, &zb = o.zb;
  const MatchScales& sc = o.sc;
  vertex_normals(pb, o.zb, o.zb.normal);
  Matches m;
  match(pb, zb, pa, za, region_tree(pa, za), opt.weights, sc.length, sc.curvature, m);
  reject_far(m, 3.0, edge);
  std::map<std::array<double, 3>, std::uint32_t> in_a;  // A's region points by position
  for (auto r : za.region) {
    const V3& p = pa.pos[za.vertex[r]];
    in_a[{p[0], p[1], p[2]}] = za.vertex[r];
  }
  std::size_t twins = 0, found = 0;
  for (std::size_t r = 0; r < zb.region.size(); ++r) {
    if (!zb.inner[r]) continue;
    const V3& home = home_of[zb.vertex[zb.region[r]]];
    const auto it = in_a.find({home[0], home[1], home[2]});
    if (it == in_a.end() || pa.on_border[it->second]) continue;
    ++twins;
    if (m.weight[r] > 0 && dist(m.target[r], home) < 1e-12) {
      ++found;
      EXPECT_NEAR(m.distance[r], norm(shift), 1e-12 + 1e-9 * norm(shift));
    }
  }
  std::printf("correspondence: %zu of %zu counterparts found\n", found, twins);
  EXPECT_GT(twins, 50u);
  EXPECT_GE(found, twins * 95 / 100);
}

// Soft-ICP steps on the band's two parts, B turned by 3 degrees and shifted by 1% of the
// diagonal, A held (as with anchor_a): every step brings B's matches on A closer (each moves a
// share of the way, the share growing with the iteration), and the steps of a whole run bring
// them to a fifth of where they started.
TEST(SnapStages, SoftIcpStepsBringThePartsCloser) {
  const Band& s = band();
  const V3 centre{s.x0, 0, 0};
  const Affine m = motion(3, centre, {0.01 * s.diag, 0, 0});
  SurfaceMesh moved = s.b;
  for (auto v : moved.vertices()) {
    const auto& q = moved.point(v);
    const V3 x = m(V3{q.x(), q.y(), q.z()});
    moved.point(v) = Point_3(x[0], x[1], x[2]);
  }
  Part pa = make_part(s.a), pb = make_part(moved);
  const SnapOptions opt;
  OnePair o = one_pair(pa, pb, opt);
  ASSERT_EQ(o.plan.loop_a.size(), 1u);
  const Zone& za = o.za;
  Zone& zb = o.zb;
  const MatchScales& sc = o.sc;
  const double edge = 0.5 * (pa.mean_edge + pb.mean_edge);
  std::vector<double> mean;
  for (int it = 1; it <= opt.iterations; ++it) {
    vertex_normals(pb, zb, zb.normal);
    Matches mt;
    match(pb, zb, pa, za, region_tree(pa, za), opt.weights, sc.length, sc.curvature, mt);
    reject_far(mt, 3.0, edge);
    const Stats st = stats_of(mt);
    ASSERT_GT(st.count, 50u) << "iteration " << it;
    mean.push_back(st.mean);
    if (it > 1) EXPECT_LT(mean[it - 1], mean[it - 2]) << "iteration " << it;
    if (st.median <= opt.tolerance * edge) break;
    soft_icp_step(pb, zb, mt, static_cast<double>(it) / opt.iterations, opt.elasticity, opt);
  }
  std::printf("soft-icp: mean distance %g at the start, %g after %zu steps\n", mean.front(), mean.back(),
              mean.size() - 1);
  EXPECT_LT(mean.back(), 0.2 * mean.front());
}

// The cow cut across its four legs: A is the four feet (the faces below y0 + d), B the rest
// (above y0 - d), with a hole opened at B's top as well. Each foot's loop is paired with the
// loop of its own leg on B (the two loops 2d apart, one above the other), the hole's loop with
// none, each loop at most once; a pair named in the options is that pair alone.
TEST(SnapStages, EachLoopIsPairedWithTheOneFacingIt) {
  SurfaceMesh cow;
  read_mesh(sample("cow.off"), cow);
  const auto box = CGAL::Polygon_mesh_processing::bbox(cow);
  const double h = box.ymax() - box.ymin(), y0 = box.ymin() + 0.15 * h, d = 0.03 * h;
  const SurfaceMesh feet = scenes::faces_where(cow, [&](const Point_3& c) { return c.y() < y0 + d; });
  Point_3 top = cow.point(*cow.vertices().begin());
  for (auto v : cow.vertices())
    if (cow.point(v).y() > top.y()) top = cow.point(v);
  const SurfaceMesh rest = scenes::faces_where(cow, [&](const Point_3& c) {
    return c.y() > y0 - d && CGAL::squared_distance(c, top) > 0.05 * 0.05;
  });
  const Part a = make_part(feet), b = make_part(rest);
  ASSERT_EQ(a.loops.size(), 4u);
  ASSERT_EQ(b.loops.size(), 5u);
  const Plan plan = pair_loops(a, b, SnapOptions());
  ASSERT_EQ(plan.loop_a.size(), 4u);
  ASSERT_EQ(plan.loop_b.size(), 4u);
  std::vector<int> used_a(a.loops.size(), 0), used_b(b.loops.size(), 0);
  for (std::size_t k = 0; k < plan.loop_a.size(); ++k) {
    const int i = plan.loop_a[k], j = plan.loop_b[k];
    ++used_a[i], ++used_b[j];
    // The same leg: the centres differ by about 2d, upwards, and no other loop of B is nearer.
    const V3 ca = a.loop_centre[i], cb = b.loop_centre[j];
    EXPECT_NEAR(cb[1] - ca[1], -2 * d, 0.5 * d) << "pair " << k;
    EXPECT_LT(std::hypot(cb[0] - ca[0], cb[2] - ca[2]), a.loop_radius[i]) << "pair " << k;
    for (std::size_t o = 0; o < b.loops.size(); ++o)
      if (static_cast<int>(o) != j) EXPECT_GT(dist(ca, b.loop_centre[o]), dist(ca, cb)) << "pair " << k;
  }
  for (int u : used_a) EXPECT_EQ(u, 1);
  int unpaired = 0;
  for (std::size_t j = 0; j < b.loops.size(); ++j) {
    EXPECT_LE(used_b[j], 1);
    if (!used_b[j]) {
      ++unpaired;
      EXPECT_LT(dist(b.loop_centre[j], {top.x(), top.y(), top.z()}), 0.05);  // the hole at the top
    }
  }
  EXPECT_EQ(unpaired, 1);
  SnapOptions given;
  given.loop_a = plan.loop_a[1], given.loop_b = plan.loop_b[1];
  const Plan one = pair_loops(a, b, given);
  ASSERT_EQ(one.loop_a.size(), 1u);
  EXPECT_EQ(one.loop_a[0], given.loop_a);
  EXPECT_EQ(one.loop_b[0], given.loop_b);
}

// The merge of the band's two parts where they lie (the band shared point for point): the cow
// again, one closed manifold piece with no crossing pair the cow did not have, its area the
// cow's and every point on the cow's surface.
TEST(SnapStages, TheMergeOfPartsSharingABandIsTheModel) {
  const Band& s = band();
  Part pa = make_part(s.a), pb = make_part(s.b);
  const SnapOptions opt;
  OnePair o = one_pair(pa, pb, opt);
  ASSERT_EQ(o.plan.loop_a.size(), 1u);
  vertex_normals(pb, o.zb, o.zb.normal);
  SnapResult r;
  SurfaceMesh out;
  const MergeFlaws f = merge(pa, o.za, pb, o.zb, opt, true, false, out, r);
  EXPECT_FALSE(f.flawed) << f.message;
  const MeshReport rep = inspect_mesh(out);
  EXPECT_TRUE(rep.closed && rep.manifold()) << rep.border_edges << " border edges";
  EXPECT_EQ(rep.components, 1u);
  // No crossing pair the cow (101 of its own) did not have: a pair of two unchanged faces of
  // the cow, told by their corners' positions, is its own.
  SurfaceMesh cow;
  read_mesh(sample("cow.off"), cow);
  auto corners_of = [](const SurfaceMesh& m, SurfaceMesh::Face_index f) {
    std::array<std::array<double, 3>, 3> c;
    int i = 0;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) c[i++] = {m.point(v).x(), m.point(v).y(), m.point(v).z()};
    std::sort(c.begin(), c.end());
    return c;
  };
  std::set<std::array<std::array<double, 3>, 3>> cow_faces;
  for (auto f : cow.faces()) cow_faces.insert(corners_of(cow, f));
  std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> pairs;
  CGAL::Polygon_mesh_processing::self_intersections(out, std::back_inserter(pairs));
  std::size_t fresh = 0;
  for (const auto& [f, g] : pairs) fresh += !cow_faces.count(corners_of(out, f)) || !cow_faces.count(corners_of(out, g));
  EXPECT_EQ(fresh, 0u) << pairs.size() << " crossing pairs in all";
  EXPECT_EQ(r.new_self_intersections, 0u);
  namespace PMP = CGAL::Polygon_mesh_processing;
  EXPECT_NEAR(PMP::area(out), PMP::area(cow), 0.01 * PMP::area(cow));
  EXPECT_LT(one_sided_distance(out, cow), 0.25 * 0.5 * (pa.mean_edge + pb.mean_edge));
}

// The shared join adds no triangle: a crossing between a triangle of A's and one of B's that
// both kept their part's placement was there where the parts were put, and is not counted as
// the join's; one with a corner Soft-ICP bent is. Here a point of B next to the band is pushed
// across it along the surface, so that B's triangles round it fold over A's band triangles.
TEST(SnapStages, TheSharedJoinCountsTheCrossingsOfBentPointsOnly) {
  const Band& s = band();
  const Part pa = make_part(s.a);
  Part pb = make_part(s.b);
  const double h = 0.5 * (pa.mean_edge + pb.mean_edge);
  // A point of B's own (not one of A's) just past the band, the farthest in y (on the cow's
  // flank); pushed by two edges towards -x, over the band.
  const std::set<V3> of_a(pa.pos.begin(), pa.pos.end());
  std::uint32_t w = none;
  for (std::uint32_t v = 0; v < pb.size(); ++v) {
    const double x = pb.pos[v][0];
    if (!of_a.count(pb.pos[v]) && x < s.x0 + s.d + 2 * h && (w == none || pb.pos[v][1] > pb.pos[w][1])) w = v;
  }
  ASSERT_NE(w, none);
  pb.pos[w][0] -= 2 * h;
  std::vector<std::uint32_t> all_a(pa.size()), all_b(pb.size());
  std::iota(all_a.begin(), all_a.end(), 0u);
  std::iota(all_b.begin(), all_b.end(), 0u);
  const std::vector<char> still_a(pa.size(), 0), still_b(pb.size(), 0);
  std::vector<char> bent_b(pb.size(), 0);
  bent_b[w] = 1;
  SurfaceMesh kept, bent, unknown;
  SnapResult rk, rb, ru;
  ASSERT_TRUE(merge_shared(pa, pb, all_a, all_b, false, kept, rk, &still_a, &still_b));
  ASSERT_TRUE(merge_shared(pa, pb, all_a, all_b, false, bent, rb, &still_a, &bent_b));
  ASSERT_TRUE(merge_shared(pa, pb, all_a, all_b, false, unknown, ru));
  // The fold is there: the joined mesh crosses itself more than the cow does.
  std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> pairs, own;
  CGAL::Polygon_mesh_processing::self_intersections(kept, std::back_inserter(pairs));
  SurfaceMesh cow;
  read_mesh(sample("cow.off"), cow);
  CGAL::Polygon_mesh_processing::self_intersections(cow, std::back_inserter(own));
  std::printf("crossing pairs: %zu (the cow's own: %zu); counted: %zu kept, %zu bent, %zu with no flags\n",
              pairs.size(), own.size(), rk.new_self_intersections, rb.new_self_intersections,
              ru.new_self_intersections);
  ASSERT_GT(pairs.size(), own.size());
  EXPECT_EQ(rk.new_self_intersections, 0u);
  EXPECT_GT(rb.new_self_intersections, 0u);
  EXPECT_EQ(rb.new_self_intersections, ru.new_self_intersections);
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
