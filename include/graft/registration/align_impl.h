// SPDX-License-Identifier: GPL-3.0-or-later
// Definitions for align.h.
#pragma once

#include <graft/registration/align.h>
#include <graft/core/internal/index_maps.h>
#include <graft/core/mesh_report.h>

#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/iterator.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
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

// Lower is better: RMS per unit of fitness, so a placement that pairs few points does not win
// by pairing them closely.
inline double placement_score(const IcpResult& r) {
  if (!(r.fitness > 0)) return std::numeric_limits<double>::infinity();  // nothing paired: no score
  return r.rms / (r.fitness * r.fitness);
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

template <class FaceGraph>
AlignResult align_parts(const FaceGraph& a, const std::vector<std::size_t>& part_a, const FaceGraph& b,
                        const std::vector<std::size_t>& part_b, const AlignOptions& options) {
  using Clock = std::chrono::steady_clock;
  auto seconds = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
  MeshRequirements needs;
  needs.manifold = false;
  require_mesh(a, needs, "mesh A");
  require_mesh(b, needs, "mesh B");
  Progress progress(options.progress);
  AlignResult result;

  auto t = Clock::now();
  progress.report("pca", 0);
  const PointCloud ca = part_cloud(a, part_a), cb = part_cloud(b, part_b);
  if (ca.size() < 3 || cb.size() < 3)
    throw Error(ErrorCategory::invalid_argument, "align: each part needs at least three points");
  const IcpTarget target(ca);
  const double diag = std::max(internal::cloud_diagonal(ca), 1e-300);
  double area = 0;
  for (double w : ca.weights) area += w;
  const double spacing = std::sqrt(area / static_cast<double>(ca.size()));
  const PrincipalFrame fa = principal_frame(ca), fb = principal_frame(cb);
  double va = 0, vb = 0;
  for (int k = 0; k < 3; ++k) va += fa.spread[k] * fa.spread[k], vb += fb.spread[k] * fb.spread[k];
  const double s0 = options.with_scale && vb > 0 ? std::sqrt(va / vb) : 1.0;
  const PointCloud sample = internal::subsample(cb, options.coarse_samples);
  progress.report("pca", 1);
  result.seconds_pca = seconds(t);

  // Coarse: B's principal axes onto A's, in every order and direction, each placement tried
  // by a few ICP iterations. When A's part is much larger than B's (part-in-whole: a head to
  // be found on a whole body), the frames are also taken of regions of A's part the size of
  // B's part, around seeds spread over it. When the best placement pairs too little of B's
  // part (the parts overlap only in part), frames of smaller regions of both parts are tried.
  t = Clock::now();
  double area_b = 0, radius_b = 0;
  for (double w : cb.weights) area_b += w;
  for (const auto& p : cb.points) {
    const double dx = p[0] - fb.centroid[0], dy = p[1] - fb.centroid[1], dz = p[2] - fb.centroid[2];
    radius_b = std::max(radius_b, std::sqrt(dx * dx + dy * dy + dz * dz));
  }
  // Frames of the regions of radius r around `count` seeds spread over c.
  auto frames_around = [](const PointCloud& c, std::size_t count, double r) {
    std::vector<PrincipalFrame> frames;
    for (std::size_t i : internal::farthest_points(c, count)) {
      PointCloud region;
      const auto& q = c.points[i];
      for (std::size_t k = 0; k < c.size(); ++k) {
        const auto& p = c.points[k];
        if ((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]) <= r * r) {
          region.points.push_back(p);
          region.weights.push_back(c.weights[k]);
        }
      }
      if (region.size() >= 3) frames.push_back(principal_frame(region));
    }
    return frames;
  };
  // Every placement taking a frame of B onto a frame of A, axes in every order and direction.
  auto placements_for = [&](const std::vector<PrincipalFrame>& fas, const std::vector<PrincipalFrame>& fbs) {
    std::vector<Transform> out;
    const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (const PrincipalFrame& g : fbs)
      for (const PrincipalFrame& f : fas)
        for (const auto& pi : perms)
          for (int signs = 0; signs < 8; ++signs) {
            // R = sum_k sign_k axisA[k] axisB[pi[k]]^T: B's axis pi[k] goes onto A's axis k.
            Transform::Matrix m{};
            double r[3][3] = {};
            for (int k = 0; k < 3; ++k) {
              const double sg = (signs >> k & 1) ? -1.0 : 1.0;
              for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) r[i][j] += sg * f.axes[k][i] * g.axes[pi[k]][j];
            }
            const double det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) -
                               r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0]) +
                               r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
            if (det < 0 && !options.allow_mirror) continue;
            for (int i = 0; i < 3; ++i) {
              double tr = f.centroid[i];
              for (int j = 0; j < 3; ++j) {
                m[4 * i + j] = s0 * r[i][j];
                tr -= s0 * r[i][j] * g.centroid[j];
              }
              m[4 * i + 3] = tr;
            }
            out.push_back(Transform::from_matrix(m));
          }
    return out;
  };

  struct Candidate {
    IcpResult r;
    double score = std::numeric_limits<double>::infinity();
  };
  auto rank = [](std::vector<Candidate>& cs) {
    std::stable_sort(cs.begin(), cs.end(), [](const Candidate& x, const Candidate& y) { return x.score < y.score; });
  };
  const PointCloud tiny = internal::subsample(cb, std::min<std::size_t>(options.coarse_samples, 300));
  // Tries `placements`, pairing within `distance`; returns the best after a tournament: a
  // quick look at each on a small sample (when there are many), more iterations for the best
  // 24 on the sample, many more for the best 4.
  auto tournament = [&](const std::vector<Transform>& placements, double distance, double from, double to) {
    IcpOptions coarse;
    coarse.max_correspondence_distance = distance;
    coarse.max_iterations = options.coarse_iterations;
    coarse.trim_fraction = std::min(options.trim_fraction, 0.8);
    coarse.with_scale = false;  // placements are compared at the spreads' scale s0
    coarse.max_normal_angle = options.max_normal_angle;
    IcpOptions quick = coarse;
    quick.max_iterations = std::max(2, options.coarse_iterations / 2);
    const bool screen = placements.size() > 48;
    std::vector<Candidate> cs;
    for (std::size_t h = 0; h < placements.size(); ++h) {
      if (!progress.report("coarse",
                           from + (to - from) * static_cast<double>(h) / static_cast<double>(placements.size())))
        return Candidate{};
      const IcpResult ri =
          screen ? icp(target, tiny, placements[h], quick) : icp(target, sample, placements[h], coarse);
      cs.push_back({ri, internal::placement_score(ri)});
    }
    if (screen) {
      rank(cs);
      cs.resize(std::min<std::size_t>(cs.size(), 24));
      for (auto& c : cs) {
        c.r = icp(target, sample, c.r.transform, coarse);
        c.score = internal::placement_score(c.r);
      }
    }
    rank(cs);
    IcpOptions second = coarse;
    second.max_correspondence_distance =
        std::min(distance, std::max(options.fine_distance_start * diag, 3 * spacing) * 2);
    second.max_iterations = 3 * options.coarse_iterations;
    Candidate best;
    for (std::size_t c = 0; c < std::min<std::size_t>(4, cs.size()); ++c) {
      cs[c].r = icp(target, sample, cs[c].r.transform, second);
      cs[c].score = internal::placement_score(cs[c].r);
      if (cs[c].score < best.score) best = cs[c];
    }
    return best;
  };

  std::vector<PrincipalFrame> frames_a{fa};
  const bool part_in_whole = area > 1.5 * s0 * s0 * area_b;
  if (part_in_whole) {
    const std::size_t seeds =
        std::clamp<std::size_t>(static_cast<std::size_t>(4 * area / (s0 * s0 * area_b)), 8, options.max_seeds);
    for (const PrincipalFrame& f : frames_around(ca, seeds, s0 * radius_b)) frames_a.push_back(f);
  }
  std::vector<Transform> placements = placements_for(frames_a, {fb});
  result.hypotheses = static_cast<int>(placements.size());
  Candidate best = tournament(placements, options.coarse_distance * (part_in_whole ? 2 * s0 * radius_b : diag), 0, 0.5);
  if (progress.cancelled()) {
    result.cancelled = true;
    return result;
  }
  if (best.r.fitness < 0.8 * options.trim_fraction) {
    const double r = 0.5 * radius_b;
    placements = placements_for(frames_around(ca, options.max_seeds, s0 * r), frames_around(cb, 4, r));
    result.hypotheses += static_cast<int>(placements.size());
    const Candidate local = tournament(placements, options.coarse_distance * 2 * s0 * r, 0.5, 1);
    if (progress.cancelled()) {
      result.cancelled = true;
      return result;
    }
    if (local.score < best.score) best = local;
  }
  if (!std::isfinite(best.score)) best.r.transform = placements_for({fa}, {fb}).front();
  progress.report("coarse", 1);
  result.seconds_coarse = seconds(t);

  // Fine: every point, shrinking the pairing distance.
  t = Clock::now();
  IcpOptions fine;
  fine.with_scale = false;  // rigid first, at s0; then the scale, once the shapes touch
  fine.trim_fraction = options.trim_fraction;
  fine.max_normal_angle = options.max_normal_angle;
  fine.max_iterations = options.fine_iterations;
  fine.max_correspondence_distance = std::max(options.fine_distance_start * diag, 3 * spacing);
  fine.progress = options.progress;
  IcpResult r = icp(target, cb, best.r.transform, fine);
  if (options.with_scale) {
    fine.with_scale = true;
    const IcpResult rs = icp(target, cb, r.transform, fine);
    r.transform = rs.transform;
    r.iterations += rs.iterations;
  }
  fine.max_correspondence_distance = std::max(options.fine_distance * diag, 3 * spacing);
  const IcpResult r2 = icp(target, cb, r.transform, fine);
  result.seconds_fine = seconds(t);
  progress.report("fine", 1);

  result.transform = r2.transform;
  result.rms = r2.rms;
  result.fitness = r2.fitness;
  result.iterations = r.iterations + r2.iterations;
  result.converged = r2.converged;
  result.cancelled = r.cancelled || r2.cancelled;
  result.scale = r2.scale;
  result.mirrored = r2.transform.reverses_orientation();
  return result;
}

template <class FaceGraph>
IcpResult icp_meshes(const FaceGraph& target, const FaceGraph& source, const Transform& initial,
                     const IcpOptions& options) {
  const IcpTarget t(part_cloud(target));
  return icp(t, part_cloud(source), initial, options);
}

}  // namespace graft
