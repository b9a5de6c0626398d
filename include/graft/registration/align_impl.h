// SPDX-License-Identifier: GPL-3.0-or-later
// Definitions for align.h.
#pragma once

#include <graft/registration/align.h>
#include <graft/core/internal/index_maps.h>
#include <graft/core/internal/parallel.h>
#include <graft/core/mesh_report.h>
#include <graft/registration/internal/surface_fit.h>

#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/iterator.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>

namespace graft {
namespace internal {

inline double cloud_diagonal(const PointCloud& c) {
  std::array<double, 3> lo = c.points[0], hi = lo;
  for (const auto& p : c.points)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
  return std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                   (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

inline PointCloud subsample(const PointCloud& c, std::size_t at_most) {
  if (c.size() <= at_most) return c;
  PointCloud s;
  const double stride = static_cast<double>(c.size()) / static_cast<double>(at_most);
  for (std::size_t k = 0; k < at_most; ++k) {
    const std::size_t i = static_cast<std::size_t>(k * stride);
    s.points.push_back(c.points[i]);
    if (!c.normals.empty()) s.normals.push_back(c.normals[i]);
    if (!c.weights.empty()) s.weights.push_back(c.weights[i]);
  }
  return s;
}

// `count` points of c spread by farthest-point sampling from point 0 (deterministic).
inline std::vector<std::size_t> farthest_points(const PointCloud& c, std::size_t count) {
  std::vector<std::size_t> out;
  std::vector<double> d(c.size(), std::numeric_limits<double>::infinity());
  std::size_t next = 0;
  for (std::size_t s = 0; s < std::min(count, c.size()); ++s) {
    out.push_back(next);
    const auto& q = c.points[next];
    std::size_t far = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      const auto& p = c.points[i];
      d[i] =
          std::min(d[i], (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]));
      if (d[i] > d[far]) far = i;
    }
    next = far;
  }
  return out;
}


}  // namespace internal

template <class FaceGraph>
PointCloud part_cloud(const FaceGraph& mesh, const std::vector<std::size_t>& part) {
  using GT = boost::graph_traits<FaceGraph>;
  const auto vpm = get(CGAL::vertex_point, mesh);
  std::vector<typename GT::face_descriptor> fds(faces(mesh).begin(), faces(mesh).end());
  std::vector<char> chosen(fds.size(), part.empty() ? 1 : 0);
  for (std::size_t f : part) {
    if (f >= fds.size())
      throw Error(ErrorCategory::invalid_argument, "part: face index " + std::to_string(f) + " is out of range (" +
                                                       std::to_string(fds.size()) + " faces)");
    chosen[f] = 1;
  }
  const internal::Dense_index<FaceGraph, typename GT::vertex_descriptor> vid(mesh, vertices(mesh));
  std::vector<std::uint32_t> slot(vid.size(), KdTree::none);
  PointCloud c;
  for (std::size_t i = 0; i < fds.size(); ++i) {
    if (!chosen[i]) continue;
    const auto h = halfedge(fds[i], mesh);
    const auto& p = get(vpm, source(h, mesh));
    const auto& q = get(vpm, target(h, mesh));
    const auto& r = get(vpm, target(next(h, mesh), mesh));
    const double u[3] = {q.x() - p.x(), q.y() - p.y(), q.z() - p.z()};
    const double v[3] = {r.x() - p.x(), r.y() - p.y(), r.z() - p.z()};
    const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    const double area = 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (auto vd : CGAL::vertices_around_face(h, mesh)) {
      std::uint32_t& s = slot[vid(vd)];
      if (s == KdTree::none) {
        s = static_cast<std::uint32_t>(c.points.size());
        const auto& pt = get(vpm, vd);
        c.points.push_back({pt.x(), pt.y(), pt.z()});
        c.normals.push_back({0, 0, 0});
        c.weights.push_back(0);
      }
      for (int k = 0; k < 3; ++k) c.normals[s][k] += 0.5 * n[k];  // area-weighted
      c.weights[s] += area / 3;
    }
  }
  double total = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    auto& nn = c.normals[i];
    const double len = std::sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
    if (len > 0) nn = {nn[0] / len, nn[1] / len, nn[2] / len};
    total += c.weights[i];
  }
  if (!(total > 0))
    throw Error(ErrorCategory::invalid_mesh, "part: the selected faces have no area",
                "select faces of a surface, not degenerate ones");
  return c;
}

namespace internal {

// The triangles of the faces `part` of `mesh` (every face when `part` is empty), for sampling.
template <class FaceGraph>
std::vector<SampleTriangle> part_triangles(const FaceGraph& mesh, const std::vector<std::size_t>& part) {
  using GT = boost::graph_traits<FaceGraph>;
  const auto vpm = get(CGAL::vertex_point, mesh);
  std::vector<typename GT::face_descriptor> fds(faces(mesh).begin(), faces(mesh).end());
  std::vector<SampleTriangle> out;
  auto add = [&](typename GT::face_descriptor f) {
    const auto h = halfedge(f, mesh);
    auto pt = [&](typename GT::vertex_descriptor v) {
      const auto& p = get(vpm, v);
      return V3{CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())};
    };
    SampleTriangle t;
    if (make_triangle(pt(source(h, mesh)), pt(target(h, mesh)), pt(target(next(h, mesh), mesh)), t)) out.push_back(t);
  };
  if (part.empty())
    for (auto f : fds) add(f);
  else
    for (std::size_t f : part) add(fds[f]);  // part_cloud() has checked the indices
  return out;
}

// The points on the border of the faces `part` of `mesh` (every face when empty): the
// sources of the halfedges whose opposite face is not in the part (or is none).
template <class FaceGraph>
std::vector<V3> part_border(const FaceGraph& mesh, const std::vector<std::size_t>& part) {
  using GT = boost::graph_traits<FaceGraph>;
  const auto vpm = get(CGAL::vertex_point, mesh);
  const Dense_index<FaceGraph, typename GT::face_descriptor> fid(mesh, faces(mesh));
  std::vector<typename GT::face_descriptor> fds(faces(mesh).begin(), faces(mesh).end());
  std::vector<char> chosen(fid.size(), part.empty() ? 1 : 0);  // by the faces' own index (a mesh
  for (std::size_t f : part) chosen[fid(fds[f])] = 1;           // may have removed ones); part_cloud() has checked f
  std::vector<V3> out;
  for (std::size_t i = 0; i < fds.size(); ++i) {
    if (!chosen[fid(fds[i])]) continue;
    for (auto h : CGAL::halfedges_around_face(halfedge(fds[i], mesh), mesh)) {
      const auto g = face(opposite(h, mesh), mesh);
      if (g != GT::null_face() && chosen[fid(g)]) continue;
      const auto& p = get(vpm, source(h, mesh));
      out.push_back({CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())});
    }
  }
  return out;
}

// A part sampled evenly by area, with what the search compares: its principal frame; its
// centre (the sample deepest inside it: farthest from its border, or, for a part without a
// border, the one whose farthest sample is nearest) and radius (that distance: the ball in
// which the part is whole); the frame and area of its samples in that ball.
struct SampledPart {
  PointCloud samples;
  std::unique_ptr<IcpTarget> target;  // of the samples
  double area = 0, spacing = 0, diagonal = 0;
  PrincipalFrame frame;
  V3 centre{};
  double radius = 0;
  PrincipalFrame ball_frame;
  double ball_area = 0;
};

inline SampledPart sampled_part(const std::vector<SampleTriangle>& tris, std::size_t n, std::uint64_t seed,
                                const std::vector<V3>& border) {
  SampledPart s;
  s.samples = sample_surface(tris, n, seed, [](const V3&) { return true; });
  s.area = total_area(tris);
  s.spacing = std::sqrt(s.area / static_cast<double>(std::max<std::size_t>(1, s.samples.size())));
  s.diagonal = cloud_diagonal(s.samples);
  s.frame = principal_frame(s.samples);
  const auto& pts = s.samples.points;
  const std::size_t tries = std::min<std::size_t>(256, pts.size());
  if (border.empty()) {
    s.radius = std::numeric_limits<double>::infinity();
    for (std::size_t t = 0; t < tries; ++t) {
      const V3& c = pts[t * pts.size() / tries];
      double far = 0;
      for (const auto& p : pts) far = std::max(far, dot3(sub3(p, c), sub3(p, c)));
      if (far < s.radius) s.radius = far, s.centre = c;
    }
  } else {
    const std::size_t step = std::max<std::size_t>(1, border.size() / 2048);
    s.radius = -1;
    for (std::size_t t = 0; t < tries; ++t) {
      const V3& c = pts[t * pts.size() / tries];
      double near = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < border.size(); i += step) near = std::min(near, dot3(sub3(border[i], c), sub3(border[i], c)));
      if (near > s.radius) s.radius = near, s.centre = c;
    }
  }
  s.radius = std::sqrt(s.radius);
  PointCloud ball;
  for (const auto& p : pts)
    if (dot3(sub3(p, s.centre), sub3(p, s.centre)) <= s.radius * s.radius) ball.points.push_back(p);
  s.ball_frame = ball.points.size() >= 3 ? principal_frame(ball) : s.frame;
  s.ball_area = s.area * static_cast<double>(ball.points.size()) / static_cast<double>(std::max<std::size_t>(1, pts.size()));
  s.target = std::make_unique<IcpTarget>(s.samples);
  return s;
}

// A scale-free description of a region of radius r (spreads, area): the spreads' ratios, and
// the root of the area and the largest spread as fractions of r.
inline std::array<double, 4> shape_descriptor(const std::array<double, 3>& spread, double area, double r) {
  const double s0 = std::max(spread[0], 1e-300);
  return {spread[1] / s0, spread[2] / s0, std::sqrt(area) / r, s0 / r};
}
inline double descriptor_gap(const std::array<double, 4>& a, const std::array<double, 4>& b) {
  const double l2 = std::log(std::max(a[2], 1e-300) / std::max(b[2], 1e-300));
  const double l3 = std::log(std::max(a[3], 1e-300) / std::max(b[3], 1e-300));
  return (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + l2 * l2 + l3 * l3;
}

// A region of A's part that looks like B's part: the samples of A within `radius` of a site.
struct MatchingRegion {
  double gap = std::numeric_limits<double>::infinity();
  std::size_t site = 0;
  double radius = 0;
  double area = 0;
  PrincipalFrame frame;
};

// For each of `sites` sites spread over `samples` of A's samples, the radius (among `radii`, ascending) at
// which the region around it is most like B's part by shape_descriptor; the best `keep`
// regions, at most one per site, none whose site lies within half the radius of a better one's
// at a similar radius. Prefix moments of the samples sorted by distance make each radius O(log n).
inline std::vector<MatchingRegion> matching_regions(const SampledPart& a, std::size_t samples, const SampledPart& b,
                                                    const std::vector<double>& radii, std::size_t sites,
                                                    std::size_t keep) {
  const PointCloud some = subsample(a.samples, samples);
  const auto& pts = some.points;
  const double per_sample = a.area / static_cast<double>(pts.size());
  const auto want = shape_descriptor(b.ball_frame.spread, b.ball_area, b.radius);
  const std::vector<std::size_t> at = farthest_points(some, sites);
  std::vector<MatchingRegion> found(at.size());
  for_blocks(at.size(), 1, [&](std::size_t begin, std::size_t end) {
    std::vector<std::pair<double, std::uint32_t>> order(pts.size());
    std::vector<std::array<double, 10>> prefix(pts.size() + 1);  // count, sum (3), products (6)
    for (std::size_t s = begin; s < end; ++s) {
      const V3& c = pts[at[s]];
      for (std::size_t i = 0; i < pts.size(); ++i)
        order[i] = {dot3(sub3(pts[i], c), sub3(pts[i], c)), static_cast<std::uint32_t>(i)};
      std::sort(order.begin(), order.end());
      prefix[0] = {};
      for (std::size_t i = 0; i < pts.size(); ++i) {
        const V3 d = sub3(pts[order[i].second], c);
        auto& q = prefix[i + 1];
        q = prefix[i];
        q[0] += 1;
        for (int k = 0; k < 3; ++k) q[1 + k] += d[k];
        q[4] += d[0] * d[0], q[5] += d[0] * d[1], q[6] += d[0] * d[2];
        q[7] += d[1] * d[1], q[8] += d[1] * d[2], q[9] += d[2] * d[2];
      }
      MatchingRegion best;
      best.site = at[s];
      for (double r : radii) {
        const std::size_t k = static_cast<std::size_t>(
            std::upper_bound(order.begin(), order.end(), std::make_pair(r * r, std::uint32_t(-1))) - order.begin());
        if (k < 24) continue;
        const auto& q = prefix[k];
        const PrincipalFrame f = principal_frame(q[0], {q[1], q[2], q[3]}, {q[4], q[5], q[6], q[7], q[8], q[9]}, c);
        const double area = per_sample * static_cast<double>(k);
        const double gap = descriptor_gap(shape_descriptor(f.spread, area, r), want);
        if (gap < best.gap) best.gap = gap, best.radius = r, best.area = area, best.frame = f;
        if (k == pts.size()) break;  // larger radii hold the same region
      }
      found[s] = best;
    }
  });
  std::stable_sort(found.begin(), found.end(),
                   [](const MatchingRegion& x, const MatchingRegion& y) { return x.gap < y.gap; });
  std::vector<MatchingRegion> out;
  for (const auto& r : found) {
    if (out.size() >= keep || !std::isfinite(r.gap)) break;
    bool near_better = false;
    for (const auto& o : out) {
      const V3 d = sub3(pts[r.site], pts[o.site]);
      near_better = near_better ||
                    (dot3(d, d) < 0.25 * r.radius * r.radius && r.radius < 1.2 * o.radius && o.radius < 1.2 * r.radius);
    }
    if (!near_better) out.push_back(r);
  }
  return out;
}

inline double scale_of(const Transform& t) { return std::cbrt(std::abs(t.determinant())); }

// How well B's part, moved by `t`, and A's part lie on each other at tolerance tau (in A's
// units): B's samples on A (the best 80%), and A's samples within the moved part's radius of its
// moved centre on B (the best 60%), capped distances over tau, weighted 2:1. 0 is a perfect fit.
inline double two_sided_fit(const SampledPart& a, const PointCloud& a_points, const SampledPart& b,
                            const PointCloud& b_points, const Transform& t, double tau) {
  const double s = scale_of(t);
  std::vector<double> in, out;
  in.reserve(b_points.size());
  for (const auto& p : b_points.points) in.push_back(capped_distance(*a.target, a.spacing, t.apply(p), tau));
  const Transform back = inverse(t);
  const V3 c = t.apply(b.centre);
  const double r2 = s * s * b.radius * b.radius;
  for (const auto& p : a_points.points)
    if (dot3(sub3(p, c), sub3(p, c)) <= r2) out.push_back(capped_distance(*b.target, b.spacing, back.apply(p), tau / s));
  return (2 * trimmed_mean(in, 0.8) + trimmed_mean(out, 0.6)) / 3;
}

// The share of `points` (B's) that `t` puts within tau of A's samples' surface.
inline double share_within(const SampledPart& a, const PointCloud& points, const Transform& t, double tau) {
  std::size_t n = 0;
  for (const auto& p : points.points) n += capped_distance(*a.target, a.spacing, t.apply(p), tau) < 1;
  return points.points.empty() ? 0 : static_cast<double>(n) / static_cast<double>(points.size());
}

// How far two placements of B's part are apart: the largest distance between the images of its
// samples (every 8th), relative to the part's diagonal moved by `x`.
inline double placement_gap(const SampledPart& b, const Transform& x, const Transform& y) {
  double worst = 0;
  for (std::size_t i = 0; i < b.samples.size(); i += 8) {
    const V3 d = sub3(x.apply(b.samples.points[i]), y.apply(b.samples.points[i]));
    worst = std::max(worst, dot3(d, d));
  }
  return std::sqrt(worst) / std::max(scale_of(x) * b.diagonal, 1e-300);
}

}  // namespace internal

template <class FaceGraph>
AlignResult align_parts(const FaceGraph& a, const std::vector<std::size_t>& part_a, const FaceGraph& b,
                        const std::vector<std::size_t>& part_b, const AlignOptions& options) {
  using Clock = std::chrono::steady_clock;
  auto seconds = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
  MeshRequirements needs;
  needs.manifold = false;
  require_mesh(a, needs, "mesh A");
  require_mesh(b, needs, "mesh B");
  if (!(options.fit_tolerance > 0) || !(options.trim_fraction > 0) || options.trim_fraction > 1)
    throw Error(ErrorCategory::invalid_argument, "align: fit_tolerance must be > 0 and trim_fraction in (0, 1]");
  if (!(options.min_region > 0) || options.min_region > 1 || options.coarse_samples < 3)
    throw Error(ErrorCategory::invalid_argument, "align: min_region must be in (0, 1] and coarse_samples at least 3");
  Progress progress(options.progress);
  AlignResult result;
  auto cancelled = [&] {
    result.cancelled = true;
    result.status = AlignStatus::cancelled;
    return result;
  };

  // Both parts: their vertices (for ICP) and even samples (for the search and the scores).
  auto t = Clock::now();
  progress.report("pca", 0);
  const PointCloud ca = part_cloud(a, part_a), cb = part_cloud(b, part_b);
  if (ca.size() < 3 || cb.size() < 3)
    throw Error(ErrorCategory::invalid_argument, "align: each part needs at least three points");
  const std::vector<internal::SampleTriangle> tris_a = internal::part_triangles(a, part_a);
  const IcpTarget target(ca);  // the coarse stage's; the fine stage's is denser (below)
  const internal::SampledPart sa = internal::sampled_part(tris_a, 16384, 0x61, {});
  const internal::SampledPart sb =
      internal::sampled_part(internal::part_triangles(b, part_b), 8192, 0x62, internal::part_border(b, part_b));
  const double diag = std::max(internal::cloud_diagonal(ca), 1e-300);
  double area = 0;
  for (double w : ca.weights) area += w;
  const double spacing = std::sqrt(area / static_cast<double>(ca.size()));
  const PrincipalFrame fa = principal_frame(ca), fb = principal_frame(cb);
  double va = 0, vb = 0;
  for (int k = 0; k < 3; ++k) va += fa.spread[k] * fa.spread[k], vb += fb.spread[k] * fb.spread[k];
  const double s0 = options.with_scale && vb > 0 ? std::sqrt(va / vb) : 1.0;
  const PointCloud sample = internal::subsample(cb, options.coarse_samples);
  const PointCloud tiny = internal::subsample(cb, std::min<std::size_t>(options.coarse_samples, 300));
  const PointCloud b_few = internal::subsample(sb.samples, 300), b_some = internal::subsample(sb.samples, 1000);
  const PointCloud a_few = internal::subsample(sa.samples, 1024), a_some = internal::subsample(sa.samples, 2048);
  const PointCloud a_many = internal::subsample(sa.samples, 4096);
  progress.report("pca", 1);
  result.seconds_pca = seconds(t);

  // Coarse: placements that take B's principal frame onto a frame of A: A's whole part's (at
  // the spreads' scale), and those of the regions of A that look most like B's part (at the
  // scale that makes them the same size, or at scale 1). Each is tried by a short ICP at its
  // scale and scored both ways; the best go on to longer runs.
  t = Clock::now();
  struct Candidate {
    Transform placement;
    double size = 1;  // B's part radius at this placement's scale (A's units)
    double score = std::numeric_limits<double>::infinity();
  };
  std::vector<Candidate> cands;
  for (const Transform& p : internal::frame_placements(sb.frame, sa.frame, s0, options.allow_mirror))
    cands.push_back({p, s0 * sb.radius});
  {
    std::vector<double> radii;
    if (options.with_scale) {
      const double largest = 1.05 * sa.diagonal;
      for (double r = options.min_region * sa.diagonal; r < largest; r *= 1.04) radii.push_back(r);
      radii.push_back(largest);
    } else {
      radii.push_back(sb.radius);
    }
    for (const auto& region : internal::matching_regions(sa, 4096, sb, radii, options.max_seeds, options.regions)) {
      const double s = options.with_scale
                           ? std::cbrt(region.radius / sb.radius * region.frame.spread[0] / sb.ball_frame.spread[0] *
                                       std::sqrt(region.area / sb.ball_area))
                           : 1.0;
      for (const Transform& p : internal::frame_placements(sb.ball_frame, region.frame, s, options.allow_mirror))
        cands.push_back({p, s * sb.radius});
    }
  }
  result.hypotheses = static_cast<int>(cands.size());
  auto rank = [](std::vector<Candidate>& cs) {
    std::stable_sort(cs.begin(), cs.end(), [](const Candidate& x, const Candidate& y) { return x.score < y.score; });
  };
  IcpOptions coarse;
  coarse.max_iterations = options.coarse_iterations;
  coarse.trim_fraction = std::min(options.trim_fraction, 0.8);
  coarse.max_normal_angle = options.max_normal_angle;
  IcpOptions quick = coarse;
  quick.max_iterations = std::max(2, options.coarse_iterations / 2);
  for (std::size_t h = 0; h < cands.size(); ++h) {
    if (!progress.report("coarse", 0.5 * static_cast<double>(h) / static_cast<double>(cands.size()))) return cancelled();
    auto& c = cands[h];
    quick.max_correspondence_distance = 2 * options.coarse_distance * c.size;
    const IcpResult r = icp(target, tiny, c.placement, quick);
    if (r.fitness > 0) c.placement = r.transform;
    c.score = internal::two_sided_fit(sa, a_few, sb, b_few, c.placement, 0.1 * c.size);
  }
  rank(cands);
  if (cands.size() > 24) cands.resize(24);
  for (std::size_t h = 0; h < cands.size(); ++h) {
    if (!progress.report("coarse", 0.5 + 0.3 * static_cast<double>(h) / static_cast<double>(cands.size())))
      return cancelled();
    auto& c = cands[h];
    coarse.max_correspondence_distance = options.coarse_distance * c.size;
    const IcpResult r = icp(target, sample, c.placement, coarse);
    if (r.fitness > 0) c.placement = r.transform;
    c.score = internal::two_sided_fit(sa, a_some, sb, b_some, c.placement, 0.05 * c.size);
  }
  rank(cands);
  if (cands.size() > 4) cands.resize(4);
  IcpOptions second = coarse;
  second.max_iterations = 3 * options.coarse_iterations;
  for (std::size_t h = 0; h < cands.size(); ++h) {
    if (!progress.report("coarse", 0.8 + 0.2 * static_cast<double>(h) / static_cast<double>(cands.size())))
      return cancelled();
    auto& c = cands[h];
    second.max_correspondence_distance = std::max(0.1 * c.size, 3 * spacing);
    second.with_scale = false;
    IcpResult r = icp(target, sample, c.placement, second);
    if (r.fitness > 0) c.placement = r.transform;
    if (options.with_scale) {
      second.with_scale = true;
      r = icp(target, sample, c.placement, second);
      if (r.fitness > 0) c.placement = r.transform;
    }
    c.size = internal::scale_of(c.placement) * sb.radius;
    c.score = internal::two_sided_fit(sa, a_many, sb, sb.samples, c.placement, 0.02 * c.size);
  }
  rank(cands);
  progress.report("coarse", 1);
  result.seconds_coarse = seconds(t);

  // Fine: every vertex, shrinking the pairing distance.
  t = Clock::now();
  // ICP's target: on each face of A's part, its centre and a point towards each corner, all with
  // the face's own normal. A point-to-plane pair then uses the plane of a face next to the
  // source point (exact on that face), not a vertex's averaged normal.
  const IcpTarget fine_target([&] {
    PointCloud dense;
    dense.points.reserve(4 * tris_a.size());
    for (const auto& tr : tris_a) {
      const internal::V3* corner[3] = {&tr.a, &tr.b, &tr.c};
      dense.points.push_back({(tr.a[0] + tr.b[0] + tr.c[0]) / 3, (tr.a[1] + tr.b[1] + tr.c[1]) / 3,
                              (tr.a[2] + tr.b[2] + tr.c[2]) / 3});
      for (int k = 0; k < 3; ++k) {
        const internal::V3& p = *corner[k];
        const internal::V3& q = *corner[(k + 1) % 3];
        const internal::V3& r = *corner[(k + 2) % 3];
        dense.points.push_back({(4 * p[0] + q[0] + r[0]) / 6, (4 * p[1] + q[1] + r[1]) / 6, (4 * p[2] + q[2] + r[2]) / 6});
      }
      for (int k = 0; k < 4; ++k) dense.normals.push_back(tr.n), dense.weights.push_back(tr.area / 4);
    }
    return dense;
  }());

  IcpOptions fine;
  fine.with_scale = false;  // rigid first, at the candidate's scale; then the scale, once the shapes touch
  fine.trim_fraction = options.trim_fraction;
  fine.max_normal_angle = options.max_normal_angle;
  fine.max_iterations = options.fine_iterations;
  // Pairs on a noisy copy hop between the target's face points from one iteration to the next:
  // settled when RMS and fitness change by less than 0.01%.
  fine.relative_rmse = fine.relative_fitness = 1e-4;
  // Reaches relative to the smaller of the parts: A's part, or B's at the candidate's scale.
  const double reach = std::min(diag, internal::scale_of(cands.front().placement) * sb.diagonal);
  fine.max_correspondence_distance = std::max(options.fine_distance_start * reach, 3 * spacing);
  fine.progress = options.progress;
  IcpResult r = icp(fine_target, cb, cands.front().placement, fine);
  if (options.with_scale) {
    fine.with_scale = true;
    const IcpResult rs = icp(fine_target, cb, r.transform, fine);
    r.transform = rs.transform;
    r.iterations += rs.iterations;
  }
  fine.max_correspondence_distance = std::max(options.fine_distance * reach, 3 * spacing);
  IcpResult r2 = icp(fine_target, cb, r.transform, fine);
  result.seconds_fine = seconds(t);
  progress.report("fine", 1);
  if (r.cancelled || r2.cancelled) return cancelled();

  // ICP with a scale can shrink B's part onto a patch of A from a poor start: a fine result
  // that leaves clearly more of B's part off A than the coarse placement it started from is
  // dropped.
  {
    const Transform& start = cands.front().placement;
    auto on_a = [&](const Transform& x) {
      return internal::share_within(sa, sb.samples, x, options.fit_tolerance * internal::scale_of(x) * sb.diagonal);
    };
    if (on_a(r2.transform) < on_a(start) - 0.1) {
      IcpOptions measure = fine;
      measure.max_iterations = 0;  // the figures at the start, which is kept (not converged)
      r2 = icp(fine_target, cb, start, measure);
    }
  }
  result.transform = r2.transform;
  {
    // RMS and fitness on A's vertices, as ICP measures them (the face points stand off them).
    IcpOptions measure = fine;
    measure.max_iterations = 0;
    measure.progress = nullptr;
    const IcpResult m = icp(target, cb, r2.transform, measure);
    result.rms = m.rms;
    result.fitness = m.fitness;
  }
  result.iterations = r.iterations + r2.iterations;
  result.converged = r2.converged;
  result.scale = r2.scale;
  result.mirrored = r2.transform.reverses_orientation();

  // The verdict: how much of B's part lies on A, and whether another placement fits as well.
  const double size = internal::scale_of(result.transform) * sb.diagonal;
  result.surface_fit = internal::share_within(sa, sb.samples, result.transform, options.fit_tolerance * size);
  result.score = internal::two_sided_fit(sa, a_many, sb, sb.samples, result.transform,
                                         0.02 * internal::scale_of(result.transform) * sb.radius);
  result.runner_up = std::numeric_limits<double>::infinity();
  for (std::size_t h = 1; h < cands.size(); ++h)
    if (internal::placement_gap(sb, cands[h].placement, result.transform) > 0.05) {
      result.runner_up = cands[h].score;
      break;
    }
  const bool ambiguous = result.runner_up <= result.score + std::max(0.05, 0.3 * result.score);
  result.status = result.surface_fit < 0.95 * options.trim_fraction ? AlignStatus::rough
                  : ambiguous                                       ? AlignStatus::ambiguous
                                                                    : AlignStatus::aligned;
  return result;
}

template <class FaceGraph>
IcpResult icp_meshes(const FaceGraph& target, const FaceGraph& source, const Transform& initial,
                     const IcpOptions& options) {
  const IcpTarget t(part_cloud(target));
  return icp(t, part_cloud(source), initial, options);
}

}  // namespace graft
