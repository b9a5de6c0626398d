// SPDX-License-Identifier: GPL-3.0-or-later
// Snapping stage "region fit": the rigid motion that lays part B's snapping regions onto
// part A's, found before Soft-ICP starts (internal; included by snap_pipeline_impl.h).
//
// Soft-ICP's neighbourhoods start large, so its first steps move a part nearly rigidly, but
// they shrink after a dozen iterations whether or not the parts have reached each other: a
// part put down a few degrees off kept most of that error far from the seam. Here the
// regions are registered first by a trimmed point-to-plane ICP (graft::icp, the registration
// module's solver), so that Soft-ICP only has to blend. The fit is kept only when it brings
// the regions closer.
#pragma once

#include <graft/registration/icp.h>
#include <graft/snapping/snap_impl.h>

#include <algorithm>
#include <cmath>
#include <tuple>
#include <vector>

namespace graft {
namespace internal {
namespace snapping {

struct RegionFit {
  Affine motion;               ///< moves B onto A; identity unless `improved`
  double before = 0;           ///< median distance of B's region points to A's region, before
  double after = 0;            ///< and with `motion` applied
  std::size_t source_points = 0;
  std::size_t pairs = 0;  ///< source points with a pair on A, at the placement or after the fit (the more)
  int iterations = 0;
  double reach = 0;  ///< the farthest pairs the ICP takes (1.5 times the first distances' 90th percentile, at least 3 edges)
  bool improved = false;
};

inline Affine to_affine(const Transform& t) {
  Affine a;
  const auto& m = t.matrix();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) a.A(i, j) = m[4 * i + j];
    a.b[i] = m[4 * i + 3];
  }
  return a;
}

inline Affine inverse(const Affine& t) {
  Affine r;
  r.A = t.A.inverse();
  r.b = -(r.A * t.b);
  return r;
}

/// The rigid motion H with H(H(x)) = t(x), for a rigid t turning by less than half a turn:
/// the rotation by half the angle about the same axis, and the translation that makes two
/// of them compose to t's.
inline Affine half_of(const Affine& t) {
  const Eigen::AngleAxisd aa(Eigen::Matrix3d(t.A));
  Affine h;
  h.A = Eigen::AngleAxisd(0.5 * aa.angle(), aa.axis()).toRotationMatrix();
  h.b = (h.A + Eigen::Matrix3d::Identity()).colPivHouseholderQr().solve(t.b);
  return h;
}

/// Median distance, before and after `t`, from the points of `source` that overlap `target`
/// once moved by `t`: their nearest target point is within `limit` and not a border point.
inline std::pair<double, double> overlap_gaps(const KdTree& target, const std::vector<char>& border,
                                              const PointCloud& source, const Affine& t, double limit) {
  std::vector<double> before, after;
  for (std::size_t i = 0; i < source.size(); ++i) {
    double d2;
    const auto j = target.nearest(t(source.points[i]), limit * limit, d2);
    if (j == KdTree::none || border[j]) continue;
    after.push_back(std::sqrt(d2));
    target.nearest(source.points[i], inf, d2);
    before.push_back(std::sqrt(d2));
  }
  if (after.empty()) return {inf, inf};
  auto median = [](std::vector<double>& d) {
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    return d[d.size() / 2];
  };
  return {median(before), median(after)};
}

/// The rigid, trimmed, point-to-plane ICP of `source` (B's points) onto `target` (A's, with
/// its border points flagged) that fit_regions() runs on each of its samplings; `motion`
/// applied only when `improved`.
inline RegionFit fit_clouds(const PointCloud& target, const PointCloud& source, double edge) {
  RegionFit fit;
  fit.source_points = source.size();
  if (source.size() < 6 || target.size() < 6) return fit;
  const KdTree tree(target.points, false);
  std::vector<double> first(source.size());
  for (std::size_t i = 0; i < source.size(); ++i) {
    double d2;
    tree.nearest(source.points[i], inf, d2);
    first[i] = std::sqrt(d2);
  }
  std::nth_element(first.begin(), first.begin() + first.size() / 2, first.end());
  fit.before = first[first.size() / 2];
  std::nth_element(first.begin(), first.begin() + (first.size() * 9) / 10, first.end());
  const double p90 = first[(first.size() * 9) / 10];
  fit.reach = std::max(1.5 * p90, 3 * edge);
  if (!(fit.before > 1e-3 * edge)) {  // already in place: the pairs are the points on A
    fit.after = fit.before;
    for (std::size_t i = 0; i < source.size(); ++i) {
      double d2;
      const auto j = tree.nearest(source.points[i], 1e-4 * edge * edge, d2);
      fit.pairs += j != KdTree::none && !target.border[j];
    }
    return fit;
  }
  IcpOptions o;
  o.max_correspondence_distance = fit.reach;
  o.max_normal_angle = 45;
  o.trim_fraction = 0.9;
  o.max_iterations = 60;
  o.relative_rmse = 1e-7;
  o.relative_fitness = 1e-7;
  // The pairs at the placement as given: B's points near A, off A's border, normals agreeing.
  const double cos_limit = std::cos(o.max_normal_angle * pi / 180);
  for (std::size_t i = 0; i < source.size(); ++i) {
    double d2;
    const auto j = tree.nearest(source.points[i], o.max_correspondence_distance * o.max_correspondence_distance, d2);
    fit.pairs += j != KdTree::none && !target.border[j] && dot(source.normals[i], target.normals[j]) >= cos_limit;
  }
  IcpResult res;
  try {
    res = icp(IcpTarget(target), source, Transform(), o);
  } catch (const Error&) {
    return fit;  // too few pairs: no fit, Soft-ICP starts from the placement
  }
  const Affine t = to_affine(res.transform);
  fit.iterations = res.iterations;
  fit.pairs = std::max<std::size_t>(
      fit.pairs, static_cast<std::size_t>(std::lround(res.fitness * static_cast<double>(source.size()))));
  std::tie(fit.before, fit.after) = overlap_gaps(tree, target.border, source, t, o.max_correspondence_distance);
  // A turn of more than 30 degrees is not a correction of a placement but a slide into some
  // other fit.
  const double angle = Eigen::AngleAxisd(Eigen::Matrix3d(t.A)).angle();
  if (fit.after < 0.99 * fit.before && angle < pi / 6) {
    fit.motion = t;
    fit.improved = true;
  } else {
    fit.after = fit.before;
  }
  return fit;
}

/// Registers B's points near its loops (`gb`: the probe's growth from them, labelled by pair;
/// within 1.5 R_b, at least four edges, off its border) onto A with a rigid, trimmed,
/// point-to-plane ICP (fit_clouds); a point of B whose nearest point of A is on A's border has
/// no pair. Pairs farther apart than 1.5 times the 90th percentile of the first distances (at
/// least 3 mean edges) or with normals more than 45 degrees apart are not used. Three samplings
/// are fitted: the vertices (area-weighted vertex normals; A: all of them); the vertices with
/// points inside the faces and on the edges (face normals; A: its faces near B's points, its
/// border edges sampled as border), which a thin overlap on a coarse mesh needs (it holds one
/// ring of vertices, or none, but its faces overlap A's all the same); and that with B's faces
/// along its border too. The motion kept is the one that leaves the fullest sampling's
/// overlapping points closest (medians), a denser sampling's only when it lays B on A to a
/// tenth of an edge; a denser fit's `before` and `after` are measured there (the vertices' fit
/// keeps its own), `pairs` are the kept fit's. The denser fits are not run when the vertices' fit lays B on
/// A exactly, or when more than 12000 faces of A lie within twice its farthest pairs of B's
/// points (the faces sampled; the vertices are plenty there). `improved` when the points of B that
/// overlap A after the fit are closer by more than 1% (medians) than they were before it.
/// Cost: O(iterations * n log m) for n and m sample points.
inline RegionFit fit_regions(const Part& a, const Part& b,
                             const Growth& gb, const std::vector<double>& Rb, double edge) {
  PointCloud target, source, dense_target, dense_source;
  // B: its points within 1.5 R of its loops along the edges (the probe's growth), and at least
  // four edges (a thin overlap on a coarse mesh holds one ring of points). A: all its points,
  // its border standing for surface the target does not hold, so that B's points nearest to it
  // (beyond A's border) have no pair. (A strip of A along its loops as wide as B's was too
  // narrow when B was put down farther off than the strip is wide: B's points all met its far
  // edge, and the fit found no pair.)
  std::vector<char> in_source(b.size(), 0);
  for (auto v : gb.order) {
    const int k = gb.label[v];
    if (k < 0 || !(gb.dist[v] <= std::max(1.5 * Rb[k], 4 * b.mean_edge))) continue;
    in_source[v] = 1;  // (faces along B's border are sampled too: their inner points lie on A)
    if (b.on_border[v]) continue;
    source.points.push_back(b.pos[v]);
    source.normals.push_back(vertex_normal(b, v));
  }
  for (std::size_t v = 0; v < a.size(); ++v) {
    target.points.push_back(a.pos[v]);
    target.normals.push_back(vertex_normal(a, static_cast<std::uint32_t>(v)));
    target.border.push_back(a.on_border[v]);
  }
  // The vertices' fit first: when it lays B on A exactly there is nothing more to find.
  const RegionFit coarse = fit_clouds(target, source, edge);
  if (coarse.improved && coarse.after <= 1e-9 * edge) return coarse;
  dense_source = source, dense_target = target;
  // The denser sampling: three points inside each face (B: faces of the set; A: faces near
  // them) and the middle of each inner edge; three points on each border edge of A.
  auto face_points = [](const Part& p, std::uint32_t t, auto&& add) {
    const auto& tr = p.tris[t];
    const V3 &x = p.pos[tr[0]], &y = p.pos[tr[1]], &z = p.pos[tr[2]];
    V3 n = cross(sub(y, x), sub(z, x));
    const double l = norm(n);
    if (!(l > 0)) return;
    for (int k = 0; k < 3; ++k) n[k] /= l;
    auto at = [&](double u, double v, double w) {
      return V3{u * x[0] + v * y[0] + w * z[0], u * x[1] + v * y[1] + w * z[1], u * x[2] + v * y[2] + w * z[2]};
    };
    add(at(0.5, 0.25, 0.25), n, false), add(at(0.25, 0.5, 0.25), n, false), add(at(0.25, 0.25, 0.5), n, false);
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t u = tr[k], v = tr[(k + 1) % 3];
      bool border = p.on_border[u] && p.on_border[v];
      if (border) {  // a border edge has no triangle with v -> u
        for (std::uint32_t i = p.vt_off[v]; i < p.vt_off[v + 1] && border; ++i) {
          const auto& o = p.tris[p.vt[i]];
          for (int j = 0; j < 3; ++j) border = border && !(o[j] == v && o[(j + 1) % 3] == u);
        }
      }
      const V3 &pu = p.pos[u], &pv = p.pos[v];
      auto on_edge = [&](double s) { return V3{pu[0] + s * (pv[0] - pu[0]), pu[1] + s * (pv[1] - pu[1]), pu[2] + s * (pv[2] - pu[2])}; };
      if (border) {
        add(on_edge(0.25), n, true), add(on_edge(0.5), n, true), add(on_edge(0.75), n, true);
      } else if (u < v) {
        add(on_edge(0.5), n, false);
      }
    }
  };
  double lo[3] = {inf, inf, inf}, hi[3] = {-inf, -inf, -inf};
  PointCloud rim_source = dense_source;  // also the faces along B's border
  for (std::uint32_t t = 0; t < b.tris.size(); ++t) {
    const auto& tr = b.tris[t];
    if (!in_source[tr[0]] || !in_source[tr[1]] || !in_source[tr[2]]) continue;
    const bool on_rim = b.on_border[tr[0]] || b.on_border[tr[1]] || b.on_border[tr[2]];
    face_points(b, t, [&](const V3& q, const V3& n, bool border) {
      if (border) return;  // (B's border edges: off the overlap)
      rim_source.points.push_back(q), rim_source.normals.push_back(n);
      if (!on_rim) dense_source.points.push_back(q), dense_source.normals.push_back(n);
      for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], q[k]), hi[k] = std::max(hi[k], q[k]);
    });
  }
  if (lo[0] <= hi[0]) {
    // A's faces that B's points can reach: twice the farthest pairs of the vertices' fit (B
    // moves by less than that), at least six edges.
    const double reach = std::max(6 * edge, 2 * coarse.reach);
    std::vector<std::uint32_t> near_faces;
    for (std::uint32_t t = 0; t < a.tris.size(); ++t) {
      bool near = false;
      for (auto v : a.tris[t]) {
        bool inside = true;
        for (int k = 0; k < 3; ++k) inside = inside && a.pos[v][k] >= lo[k] - reach && a.pos[v][k] <= hi[k] + reach;
        near = near || inside;
      }
      if (near) near_faces.push_back(t);
    }
    // The denser samplings are for coarse parts, whose overlap holds few vertices: with more
    // of A's faces in reach than kDenseFaces the vertices are plenty, and sampling them would
    // cost more than the snap (a loosely placed head on the 130k-face puppet hand: 0.4 s).
    constexpr std::size_t kDenseFaces = 12000;
    if (near_faces.size() > kDenseFaces) return coarse;
    for (auto t : near_faces)
      face_points(a, t, [&](const V3& q, const V3& n, bool border) {
        dense_target.points.push_back(q), dense_target.normals.push_back(n), dense_target.border.push_back(border);
      });
  }
  // Three fits: on the vertices, on the denser sampling without B's faces along its border,
  // and with them (each sampling mends the others' failures on the scoreboard's thin and CAD
  // cases: too few pairs, or pairs that hold B a little off); the one kept leaves the fullest
  // sampling's overlapping points closest to A's.
  if (rim_source.size() < 6 || dense_target.size() < 6) return coarse;
  RegionFit fits[3] = {coarse, fit_clouds(dense_target, dense_source, edge), fit_clouds(dense_target, rim_source, edge)};
  const KdTree tree(dense_target.points, false);
  double reach = 3 * edge;
  for (const auto& f : fits) reach = std::max(reach, f.reach);
  int best = -1;
  double before = inf, best_after = inf;
  for (int i = 0; i < 3; ++i) {
    if (!fits[i].improved) continue;
    const auto gaps = overlap_gaps(tree, dense_target.border, rim_source, fits[i].motion, reach);
    before = gaps.first;
    // The denser samplings are for parts that share their surface: their fit counts only when
    // it lays B on A (to a tenth of an edge). Parts that only resemble each other (a head put
    // on another's neck) keep the vertices' fit, as before 2026-12-25: a denser one slid them.
    if (i > 0 && !(gaps.second <= 0.1 * edge)) continue;
    if (gaps.second < best_after) best = i, best_after = gaps.second;
  }
  if (best <= 0) return fits[0];  // the vertices' fit as it judged itself
  RegionFit fit = fits[best];
  fit.before = before, fit.after = best_after, fit.source_points = rim_source.size();
  fit.improved = best_after < 0.99 * before;
  if (!fit.improved) fit.motion = Affine(), fit.after = before;
  return fit;
}

}  // namespace snapping
}  // namespace internal
}  // namespace graft
