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

/// Registers B's points near its loops (`gb`: the probe's growth from them, labelled by pair;
/// within 1.5 R_b, at least four edges, off its border) onto all of A with a rigid, trimmed,
/// point-to-plane ICP; a point of B whose nearest point of A is on A's border has no pair. Pairs farther apart than 1.5 times the 90th percentile of the first
/// distances (at least 3 mean edges) or with normals more than 45 degrees apart are not
/// used. Normals are area-weighted vertex normals at the current positions.
/// `improved` when the points of B that overlap A after the fit are closer by more than 1%
/// (medians) than they were before it.
/// Cost: O(iterations * n log m) for n and m region points.
inline RegionFit fit_regions(const Part& a, const Part& b,
                             const Growth& gb, const std::vector<double>& Rb, double edge) {
  RegionFit fit;
  PointCloud target, source;
  // B: its points within 1.5 R of its loops along the edges (the probe's growth), and at least
  // four edges (a thin overlap on a coarse mesh holds one ring of points). A: all its points,
  // its border standing for surface the target does not hold, so that B's points nearest to it
  // (beyond A's border) have no pair. (A strip of A along its loops as wide as B's was too
  // narrow when B was put down farther off than the strip is wide: B's points all met its far
  // edge, and the fit found no pair.)
  for (auto v : gb.order) {
    const int k = gb.label[v];
    if (k < 0 || !(gb.dist[v] <= std::max(1.5 * Rb[k], 4 * b.mean_edge)) || b.on_border[v]) continue;
    source.points.push_back(b.pos[v]);
    source.normals.push_back(vertex_normal(b, v));
  }
  for (std::size_t v = 0; v < a.size(); ++v) {
    target.points.push_back(a.pos[v]);
    target.normals.push_back(vertex_normal(a, static_cast<std::uint32_t>(v)));
    target.border.push_back(a.on_border[v]);
  }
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
  o.max_correspondence_distance = std::max(1.5 * p90, 3 * edge);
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

}  // namespace snapping
}  // namespace internal
}  // namespace graft
