// SPDX-License-Identifier: GPL-3.0-or-later
// Definitions for icp.h. Compiled once into graft::instances (src/instances/registration.cpp);
// include it in exactly one file of a header-only build.
#pragma once

#include <graft/core/internal/parallel.h>
#include <graft/registration/icp.h>
#include <graft/registration/internal/plane_moments.h>

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <type_traits>

// Hot per-point helpers are lambdas; GCC does not always inline them at -O2.
#if defined(__GNUC__)
#define GRAFT_INLINE __attribute__((always_inline))
#else
#define GRAFT_INLINE
#endif

namespace graft {
namespace internal {

inline Eigen::Matrix4d to_eigen(const Transform& t) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = t.matrix()[4 * r + c];
  return m;
}

inline Transform from_eigen(const Eigen::Matrix4d& m) {
  Transform::Matrix a{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) a[4 * r + c] = m(r, c);
  return Transform::from_matrix(a);
}

// Rotation by the vector w (axis * angle), exactly (Rodrigues).
inline Eigen::Matrix3d rotation_from(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-300) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

// Weighted similarity (or rigid) transform taking p to q in the least-squares sense (Umeyama).
inline Eigen::Matrix4d umeyama(const std::vector<Eigen::Vector3d>& p, const std::vector<Eigen::Vector3d>& q,
                               const std::vector<double>& w, bool with_scale) {
  double sw = 0;
  Eigen::Vector3d cp = Eigen::Vector3d::Zero(), cq = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    sw += w[i];
    cp += w[i] * p[i];
    cq += w[i] * q[i];
  }
  cp /= sw;
  cq /= sw;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  double var_p = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector3d a = p[i] - cp, b = q[i] - cq;
    cov += w[i] * b * a.transpose();
    var_p += w[i] * a.squaredNorm();
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d s = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) s(2, 2) = -1;
  const Eigen::Matrix3d r = svd.matrixU() * s * svd.matrixV().transpose();
  double scale = 1;
  if (with_scale && var_p > 0) scale = (svd.singularValues().asDiagonal() * s).trace() / var_p;
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = scale * r;
  m.topRightCorner<3, 1>() = cq - scale * r * cp;
  return m;
}

// Morton (Z-order) key of a point in a box, 10 bits per axis: queries made in this order
// visit the kd-tree in nearly the same order, which keeps it in cache.
inline std::uint32_t morton(const std::array<double, 3>& p, const std::array<double, 3>& lo, double inv) {
  auto spread = [](std::uint32_t v) {  // bit i of v to bit 3i
    v = (v | (v << 16)) & 0x030000FFu;
    v = (v | (v << 8)) & 0x0300F00Fu;
    v = (v | (v << 4)) & 0x030C30C3u;
    v = (v | (v << 2)) & 0x09249249u;
    return v;
  };
  std::uint32_t key = 0;
  for (int k = 0; k < 3; ++k) {
    const double t = std::clamp((p[k] - lo[k]) * inv, 0.0, 1.0);
    key |= spread(static_cast<std::uint32_t>(t * 1023.0)) << (2 - k);
  }
  return key;
}

// The indices of `points` sorted by Morton key in their bounding box, ties by index (a stable
// radix sort of the 30-bit keys, 8 bits a pass: O(n)).
inline std::vector<std::uint32_t> morton_order(const std::vector<std::array<double, 3>>& points) {
  const std::size_t n = points.size();
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  if (n == 0) return order;
  std::array<double, 3> lo = points[0], hi = lo;
  for (const auto& p : points)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
  const double ext = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-300});
  std::vector<std::uint32_t> key(n), next(n);
  for (std::size_t i = 0; i < n; ++i) key[i] = morton(points[i], lo, 1.0 / ext);
  for (int shift = 0; shift < 32; shift += 8) {
    std::array<std::size_t, 257> start{};
    for (std::size_t i = 0; i < n; ++i) ++start[((key[order[i]] >> shift) & 255u) + 1];
    for (int d = 0; d < 256; ++d) start[d + 1] += start[d];
    for (std::size_t i = 0; i < n; ++i) next[start[(key[order[i]] >> shift) & 255u]++] = order[i];
    order.swap(next);
  }
  return order;
}

}  // namespace internal

namespace internal {
// The frame of a centroid and a covariance: axes by decreasing variance, right-handed.
inline PrincipalFrame frame_of_covariance(const Eigen::Vector3d& c, const Eigen::Matrix3d& cov) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  PrincipalFrame f;
  for (int k = 0; k < 3; ++k) f.centroid[k] = c[k];
  for (int a = 0; a < 2; ++a) {  // eigenvalues ascend: axis a is column 2 - a
    const Eigen::Vector3d v = es.eigenvectors().col(2 - a);
    f.axes[a] = {v[0], v[1], v[2]};
    f.spread[a] = std::sqrt(std::max(0.0, es.eigenvalues()[2 - a]));
  }
  const Eigen::Vector3d x(f.axes[0][0], f.axes[0][1], f.axes[0][2]), y(f.axes[1][0], f.axes[1][1], f.axes[1][2]);
  const Eigen::Vector3d z = x.cross(y);
  f.axes[2] = {z[0], z[1], z[2]};
  f.spread[2] = std::sqrt(std::max(0.0, es.eigenvalues()[0]));
  return f;
}
}  // namespace internal

PrincipalFrame principal_frame(const PointCloud& cloud) {
  if (cloud.points.empty()) throw Error(ErrorCategory::invalid_argument, "principal_frame: the point set is empty");
  double sw = 0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const double w = cloud.weights.empty() ? 1.0 : cloud.weights[i];
    sw += w;
    c += w * Eigen::Vector3d(cloud.points[i][0], cloud.points[i][1], cloud.points[i][2]);
  }
  c /= sw;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const double w = cloud.weights.empty() ? 1.0 : cloud.weights[i];
    const Eigen::Vector3d d = Eigen::Vector3d(cloud.points[i][0], cloud.points[i][1], cloud.points[i][2]) - c;
    cov += w * d * d.transpose();
  }
  cov /= sw;
  return internal::frame_of_covariance(c, cov);
}

PrincipalFrame principal_frame(double weight, const std::array<double, 3>& sum, const std::array<double, 6>& products,
                               const std::array<double, 3>& origin) {
  if (!(weight > 0)) throw Error(ErrorCategory::invalid_argument, "principal_frame: the point set has no weight");
  const Eigen::Vector3d m(sum[0] / weight, sum[1] / weight, sum[2] / weight);  // mean about origin
  Eigen::Matrix3d cov;
  cov << products[0], products[1], products[2], products[1], products[3], products[4], products[2], products[4],
      products[5];
  cov = cov / weight - m * m.transpose();
  return internal::frame_of_covariance(m + Eigen::Vector3d(origin[0], origin[1], origin[2]), cov);
}

IcpTarget::IcpTarget(PointCloud cloud) : cloud_(std::move(cloud)) {
  if (cloud_.points.empty()) throw Error(ErrorCategory::invalid_argument, "ICP: the target point set is empty");
  for (const auto& p : cloud_.points)
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      throw Error(ErrorCategory::invalid_argument, "ICP: the target has a NaN or infinite point");
  if (!cloud_.normals.empty() && cloud_.normals.size() != cloud_.points.size())
    throw Error(ErrorCategory::invalid_argument, "ICP: the target has a different number of normals and points");
  if (!cloud_.border.empty() && cloud_.border.size() != cloud_.points.size())
    throw Error(ErrorCategory::invalid_argument, "ICP: the target has a different number of border flags and points");
  // Stored in the kd-tree's leaf order: the points, normals and neighbour lists that nearby
  // queries read are near each other in memory.
  tree_.build(cloud_.points, false);
  const std::vector<std::uint32_t> order = tree_.leaf_order();
  PointCloud sorted;
  sorted.points.reserve(order.size());
  for (auto i : order) sorted.points.push_back(cloud_.points[i]);
  if (!cloud_.normals.empty())
    for (auto i : order) sorted.normals.push_back(cloud_.normals[i]);
  if (!cloud_.weights.empty())
    for (auto i : order) sorted.weights.push_back(cloud_.weights[i]);
  if (!cloud_.border.empty())
    for (auto i : order) sorted.border.push_back(cloud_.border[i]);
  cloud_ = std::move(sorted);
  tree_.build(cloud_.points);
}

IcpResult icp(const IcpTarget& target, const PointCloud& source, const Transform& initial, const IcpOptions& options) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const std::size_t n = source.size();
  if (n == 0) throw Error(ErrorCategory::invalid_argument, "ICP: the source point set is empty");
  if (!source.normals.empty() && source.normals.size() != n)
    throw Error(ErrorCategory::invalid_argument, "ICP: the source has a different number of normals and points");
  if (!(options.max_correspondence_distance > 0) || !std::isfinite(options.max_correspondence_distance))
    throw Error(ErrorCategory::invalid_argument, "ICP: max_correspondence_distance must be a positive number");
  if (!(options.trim_fraction > 0 && options.trim_fraction <= 1))
    throw Error(ErrorCategory::invalid_argument, "ICP: trim_fraction must be in (0, 1]");
  if (options.max_iterations < 0) throw Error(ErrorCategory::invalid_argument, "ICP: max_iterations must be >= 0");

  const PointCloud& tc = target.cloud();
  const bool normals = !source.normals.empty() && !tc.normals.empty();
  const bool to_plane = options.point_to_plane && !tc.normals.empty();
  // Below this the RMS is rounding noise (an exact copy has been matched).
  double exact = 0;
  {
    std::array<double, 3> lo = tc.points[0], hi = lo;
    for (const auto& q : tc.points)
      for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], q[k]), hi[k] = std::max(hi[k], q[k]);
    exact = 1e-12 * std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  }
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& q : tc.points) centre += Eigen::Vector3d(q[0], q[1], q[2]);
  centre /= static_cast<double>(tc.size());
  const double max_d2 = options.max_correspondence_distance * options.max_correspondence_distance;
  const double min_cos = std::cos(std::clamp(options.max_normal_angle, 0.0, 180.0) * 3.14159265358979323846 / 180.0);
  Progress progress(options.progress);

  // Visit the source in Z-order (see internal::morton), from copies laid out in that order.
  const std::vector<std::uint32_t> order = internal::morton_order(source.points);
  std::vector<std::array<double, 3>> sp(n), sn(source.normals.empty() ? 0 : n);
  std::vector<double> sw(source.weights.empty() ? 0 : n);
  for (std::size_t k = 0; k < n; ++k) {
    sp[k] = source.points[order[k]];
    if (!sn.empty()) sn[k] = source.normals[order[k]];
    if (!sw.empty()) sw[k] = source.weights[order[k]];
  }
  auto weight = [&](std::size_t k) { return sw.empty() ? 1.0 : sw[k]; };

  std::vector<std::uint32_t> match(n, KdTree::none);  // in visiting order
  std::vector<double> dist2(n);                       // of the pair; -1: not a pair
  std::vector<std::uint16_t> bin(n);                  // dist2's trimming bin (see bin_of)
  // Where each point's match was last proven nearest, and the squared distance it may move
  // from there and keep that match (0: ask the tree again).
  std::vector<Eigen::Vector3d> anchor(n, Eigen::Vector3d::Zero());
  std::vector<double> slack2(n, 0.0);
  // Copies of each match's target point and normal, in visiting order: the passes that keep
  // their matches read them in sequence instead of gathering from the target.
  std::vector<std::array<double, 3>> match_point(n), match_normal(tc.normals.empty() ? 0 : n);
  Eigen::Matrix4d current = internal::to_eigen(initial);

  // Everything is summed per fixed block of points and the blocks are added in order, so the
  // result is the same with any number of threads.
  constexpr std::size_t block = 1024;
  const std::size_t blocks = (n + block - 1) / block;
  // Squared distances are binned on a log scale (16 bins an octave of d2 / max_d2, 40
  // octaves), so that trimming finds its cutoff among few values at any scale.
  constexpr std::size_t bins = 1 + 40 * 16 + 1;
  const double inv_max_d2 = 1.0 / max_d2;
  auto bin_of = [&](double d2) GRAFT_INLINE -> std::size_t {
    const double t = d2 * inv_max_d2;
    if (!(t > 0x1p-40)) return 0;
    if (t >= 1) return bins - 1;
    std::uint64_t u = 0;  // t = 1.m * 2^(e - 1023): the exponent e in [983, 1022], m's top 4 bits
    std::memcpy(&u, &t, sizeof u);
    return 1 + static_cast<std::size_t>((u >> 52) - 983) * 16 + static_cast<std::size_t>((u >> 48) & 15u);
  };
  const int dim = !to_plane ? 0 : options.with_scale ? 7 : 6;
  // The point-to-plane row of pair k (moved point p): the linearised residual of
  // (p + s p + w x p + t - q) . n over (w, t[, s]), about the target's centroid for
  // conditioning; returns the right-hand side's factor (q - p) . n.
  auto plane_row = [&](std::size_t k, const Eigen::Vector3d& moved, double* row) GRAFT_INLINE {
    const Eigen::Vector3d p = moved - centre;
    const auto& qt = match_point[k];
    const auto& nt = match_normal[k];
    const Eigen::Vector3d q = Eigen::Vector3d(qt[0], qt[1], qt[2]) - centre, nq(nt[0], nt[1], nt[2]);
    const Eigen::Vector3d c = p.cross(nq);
    row[0] = c[0], row[1] = c[1], row[2] = c[2], row[3] = nq[0], row[4] = nq[1], row[5] = nq[2];
    row[6] = p.dot(nq);
    return (q - p).dot(nq);
  };

  struct Sums {  // of one block, or of all
    std::vector<std::uint32_t> hist;
    double wd2 = 0, w = 0, pairs = 0;     // sum w d2, sum w, count
    std::array<double, 28 + 7> ag{};      // upper triangle of A (row-major), then g
    std::vector<std::uint32_t> deferred;  // pairs beyond the expected cutoff: not in the sums yet
  };
  // Adds w * (row row^T | r row) to the first dim x (dim + 1) sums of `ag` (D = dim).
  auto add_row = [](auto dim_tag, double* ag, double w, const double* row, double r) GRAFT_INLINE {
    constexpr int D = decltype(dim_tag)::value;
    int a = 0;
#pragma GCC unroll 8
    for (int i = 0; i < D; ++i) {
      const double wi = w * row[i];
#pragma GCC unroll 8
      for (int j = i; j < D; ++j) ag[a++] += wi * row[j];
    }
    const double wr = w * r;
#pragma GCC unroll 8
    for (int i = 0; i < D; ++i) ag[28 + i] += wr * row[i];
  };
  std::vector<Sums> block_sums(blocks);
  // The 6-unknown system's pairs that kept their match since the last pass are summed as
  // moments (per block, kept from pass to pass): in_moments[k] says point k is in them, with
  // the match moment_match[k]. Points that needed a look-up this pass are summed as rows.
  std::vector<internal::PairMoments> block_moments(dim == 6 ? blocks : 0);
  std::vector<char> in_moments(dim == 6 ? n : 0, 0);
  std::vector<std::uint32_t> moment_match(dim == 6 ? n : 0, KdTree::none);
  std::array<double, 3> source_centre{0, 0, 0};
  for (const auto& q : sp)
    for (int d = 0; d < 3; ++d) source_centre[d] += q[d] / static_cast<double>(n);
  auto moment_of = [&](std::size_t k, double sign) {  // adds (or takes out) pair k's moments
    const auto& q = match_point[k];
    const auto& nq = match_normal[k];
    const double qn = (q[0] - centre[0]) * nq[0] + (q[1] - centre[1]) * nq[1] + (q[2] - centre[2]) * nq[2];
    const std::array<double, 3> sc{sp[k][0] - source_centre[0], sp[k][1] - source_centre[1],
                                   sp[k][2] - source_centre[2]};
    block_moments[k / block].add(sign * weight(k), sc, nq, qn);
  };
  // Pairs beyond this are left out of the sums at first (the last trimming cutoff: the next
  // one is near it), so that few pairs need adding or taking out once the cutoff is known.
  double expected_cutoff = max_d2;

  struct Stats {
    std::size_t pairs = 0;
    double rms = 0, fitness = 0, cutoff = 0;
    Eigen::MatrixXd A;  // the point-to-plane system of the used pairs (dim x dim)
    Eigen::VectorXd g;
  };
  // a v (+ b), written out: Eigen's fixed-size product is not always inlined at -O2.
  auto apply = [](const Eigen::Matrix3d& a, const std::array<double, 3>& v) GRAFT_INLINE -> Eigen::Vector3d {
    return {a(0, 0) * v[0] + a(0, 1) * v[1] + a(0, 2) * v[2], a(1, 0) * v[0] + a(1, 1) * v[1] + a(1, 2) * v[2],
            a(2, 0) * v[0] + a(2, 1) * v[1] + a(2, 2) * v[2]};
  };
  auto moved_point = [&](const Eigen::Matrix3d& a, const Eigen::Vector3d& b, std::size_t k)
                         GRAFT_INLINE -> Eigen::Vector3d { return apply(a, sp[k]) + b; };
  // The normal test c / |m| < min_cos without the square root.
  const double min_cos2 = min_cos * min_cos;
  auto normal_rejected = [&](double c, double m2) {
    return min_cos >= 0 ? (c < 0 || c * c < min_cos2 * m2) : (c < 0 && c * c > min_cos2 * m2);
  };
  // Pairs every source point (moved by `current`), rejects, trims; returns the statistics and
  // the point-to-plane system of the pairs kept, both made in one pass over the points.
  auto pair_block = [&](auto dim_tag, const Eigen::Matrix3d& a, const Eigen::Vector3d& b, std::size_t bi) {
    constexpr int D = decltype(dim_tag)::value;
    Sums& bs = block_sums[bi];
    bs.wd2 = bs.w = bs.pairs = 0;
    bs.hist.assign(bins, 0);
    bs.deferred.clear();
    std::array<double, 28 + 7> ag{};        // local: kept in registers
    std::uint32_t previous = KdTree::none;  // the last match in this block: a hint nearby
    for (std::size_t k = bi * block; k < std::min(n, (bi + 1) * block); ++k) {
      const Eigen::Vector3d p = moved_point(a, b, k);
      double d2 = 0;
      std::uint32_t j = match[k];
      bool looked_up = false;
      if ((p - anchor[k]).squaredNorm() < slack2[k]) {
        // Moved less than half the gap to the second nearest since j was proven nearest.
        const auto& q = match_point[k];
        d2 = (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]);
      } else {
        double second = 0;
        const KdTree::Point pq{p[0], p[1], p[2]};
        const std::uint32_t hint = j != KdTree::none ? j : previous;
        std::uint32_t reached = hint;
        if (j == KdTree::none) {  // the first look-up: the point will move, its runner-up is not needed
          j = target.tree().nearest(pq, max_d2, d2, hint);
          second = j == KdTree::none ? 0.0 : std::sqrt(d2);
        } else {
          j = target.tree().nearest_certified(pq, hint, d2, second, 8, &reached);
          if (j == KdTree::none) j = target.tree().nearest_two(pq, max_d2, d2, second, reached);
        }
        const double gap = j == KdTree::none ? 0.0 : 0.5 * (second - std::sqrt(d2)) * (1.0 - 1e-9);
        anchor[k] = p;
        slack2[k] = gap > 0 ? gap * gap : 0.0;
        looked_up = true;
        if constexpr (D == 6) {  // a new match: the old one's moments go (read before they are replaced)
          if (in_moments[k] && j != moment_match[k]) moment_of(k, -1.0), in_moments[k] = 0;
        }
        if (j != KdTree::none) {
          match_point[k] = tc.points[j];
          if (!match_normal.empty()) match_normal[k] = tc.normals[j];
        }
      }
      match[k] = j;  // kept as the next hint even when the pair is rejected
      dist2[k] = -1;
      bool valid = j != KdTree::none && d2 <= max_d2 && (tc.border.empty() || !tc.border[j]);
      if (j != KdTree::none) previous = j;
      if (valid && normals) {
        const Eigen::Vector3d m = apply(a, sn[k]);
        const auto& nt = match_normal[k];
        valid = !normal_rejected(m[0] * nt[0] + m[1] * nt[1] + m[2] * nt[2], m.squaredNorm());
      }
      const bool summed = valid && d2 <= expected_cutoff;  // beyond: most likely trimmed, summed later if not
      if constexpr (D == 6) {
        if (in_moments[k] && !summed) moment_of(k, -1.0), in_moments[k] = 0;
      }
      if (!valid) continue;
      dist2[k] = d2;
      const std::size_t c = bin_of(d2);
      bin[k] = static_cast<std::uint16_t>(c);
      ++bs.hist[c];
      if (!summed) {
        bs.deferred.push_back(static_cast<std::uint32_t>(k));
        continue;
      }
      const double w = weight(k);
      bs.wd2 += w * d2, bs.w += w, bs.pairs += 1;
      if constexpr (D == 6) {
        if (in_moments[k]) continue;  // in the moments already
        if (!looked_up) {             // a match that held: into the moments, for this pass and the next
          moment_of(k, 1.0), in_moments[k] = 1, moment_match[k] = j;
          continue;
        }
      }
      if constexpr (D > 0) {
        double row[7];
        const double r = plane_row(k, p, row);
        add_row(dim_tag, ag.data(), w, row, r);
      }
    }
    bs.ag = ag;
  };
  auto correspond = [&]() {
    const Eigen::Matrix3d a = current.topLeftCorner<3, 3>();
    const Eigen::Vector3d b = current.topRightCorner<3, 1>();
    internal::for_blocks(blocks, 1, [&](std::size_t b0, std::size_t b1) {
      for (std::size_t bi = b0; bi < b1; ++bi) {
        if (dim == 7)
          pair_block(std::integral_constant<int, 7>(), a, b, bi);
        else if (dim == 6)
          pair_block(std::integral_constant<int, 6>(), a, b, bi);
        else
          pair_block(std::integral_constant<int, 0>(), a, b, bi);
      }
    });
    // Trimming keeps the `keep` closest pairs: the cutoff's bin from the merged histogram, the
    // cutoff itself by an exact selection among that bin's values, and the pairs beyond it
    // taken out of the sums again.
    Sums all;
    all.hist.assign(bins, 0);
    for (const Sums& bs : block_sums)
      for (std::size_t c = 0; c < bins; ++c) all.hist[c] += bs.hist[c];
    const std::size_t n_valid = std::accumulate(all.hist.begin(), all.hist.end(), std::size_t(0));
    Stats st;
    st.fitness = static_cast<double>(n_valid) / static_cast<double>(n);
    if (n_valid == 0) return st;
    std::size_t keep = static_cast<std::size_t>(std::ceil(options.trim_fraction * static_cast<double>(n_valid)));
    keep = std::clamp<std::size_t>(keep, 1, n_valid);
    std::size_t cut_bin = 0, before = 0;
    while (before + all.hist[cut_bin] < keep) before += all.hist[cut_bin++];
    std::vector<std::vector<double>> in_bins(blocks);
    internal::for_blocks(blocks, 1, [&](std::size_t b0, std::size_t b1) {
      for (std::size_t bi = b0; bi < b1; ++bi) {
        in_bins[bi].reserve(block_sums[bi].hist[cut_bin]);
        for (std::size_t k = bi * block; k < std::min(n, (bi + 1) * block); ++k)
          if (dist2[k] >= 0 && bin[k] == cut_bin) in_bins[bi].push_back(dist2[k]);
      }
    });
    std::vector<double> in_bin;
    in_bin.reserve(all.hist[cut_bin]);
    for (const auto& v : in_bins) in_bin.insert(in_bin.end(), v.begin(), v.end());
    const std::size_t rank = keep - before - 1;
    std::nth_element(in_bin.begin(), in_bin.begin() + rank, in_bin.end());
    st.cutoff = in_bin[rank];
    // The sums hold the pairs up to expected_cutoff: add the deferred ones the cutoff keeps,
    // take out those it trims.
    auto adjust = [&](Sums& bs, std::size_t k, double sign) {
      const double w = sign * weight(k);
      bs.wd2 += w * dist2[k], bs.w += w, bs.pairs += sign;
      double row[7];
      const double r = dim > 0 ? plane_row(k, moved_point(a, b, k), row) : 0.0;
      if (dim == 7) add_row(std::integral_constant<int, 7>(), bs.ag.data(), w, row, r);
      if (dim == 6) add_row(std::integral_constant<int, 6>(), bs.ag.data(), w, row, r);
    };
    internal::for_blocks(blocks, 1, [&](std::size_t b0, std::size_t b1) {
      for (std::size_t bi = b0; bi < b1; ++bi) {
        Sums& bs = block_sums[bi];
        for (const std::uint32_t k : bs.deferred)
          if (dist2[k] <= st.cutoff) adjust(bs, k, 1.0);
        if (st.cutoff < expected_cutoff)
          for (std::size_t k = bi * block; k < std::min(n, (bi + 1) * block); ++k)
            if (dist2[k] > st.cutoff && dist2[k] <= expected_cutoff) adjust(bs, k, -1.0);
      }
    });
    expected_cutoff = st.cutoff;
    for (const Sums& bs : block_sums) {
      all.wd2 += bs.wd2, all.w += bs.w, all.pairs += bs.pairs;
      for (std::size_t i = 0; i < all.ag.size(); ++i) all.ag[i] += bs.ag[i];
    }
    if (dim == 6) {  // the pairs kept as moments, at the current transform
      internal::PairMoments total;
      for (const auto& m : block_moments) total += m;
      const Eigen::Matrix3d a = current.topLeftCorner<3, 3>();
      const Eigen::Vector3d sc(source_centre[0], source_centre[1], source_centre[2]);
      const Eigen::Vector3d t = a * sc + current.topRightCorner<3, 1>() - centre;
      internal::plane_system(total, a, t, all.ag.data());
    }
    st.pairs = static_cast<std::size_t>(std::llround(all.pairs));
    st.rms = all.w > 0 ? std::sqrt(std::max(0.0, all.wd2) / all.w) : 0;
    if (dim > 0) {
      st.A.resize(dim, dim);
      st.g.resize(dim);
      const double* ag = all.ag.data();
      for (int i = 0; i < dim; ++i)
        for (int j = i; j < dim; ++j) st.A(i, j) = st.A(j, i) = *ag++;
      for (int i = 0; i < dim; ++i) st.g[i] = all.ag[28 + i];
    }
    return st;
  };

  IcpResult result;
  Stats st = correspond();
  double prev_rms = st.rms, prev_fit = st.fitness;
  for (int it = 0; it < options.max_iterations; ++it) {
    if (!progress.report("icp", static_cast<double>(it) / std::max(1, options.max_iterations))) {
      result.cancelled = true;
      break;
    }
    if (st.pairs < 6) break;
    Eigen::Matrix4d step = Eigen::Matrix4d::Identity();
    bool solved = false;
    if (dim > 0) {
      // Degenerate (a plane slides in itself, a cylinder turns about its axis): fall back.
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(st.A, Eigen::EigenvaluesOnly);
      const double lmax = es.eigenvalues()[dim - 1], lmin = es.eigenvalues()[0];
      if (lmax > 0 && lmin > 1e-9 * lmax) {
        const Eigen::VectorXd x = st.A.ldlt().solve(st.g);
        // A scale step is limited to 10%: with trimming, shrinking everything onto a small
        // patch also lowers the residual, and one large step could start that collapse.
        const double scale = options.with_scale ? 1.0 + std::clamp(x[6], -0.1, 0.1) : 1.0;
        const Eigen::Matrix3d r = scale * internal::rotation_from(x.head<3>());
        step.topLeftCorner<3, 3>() = r;
        step.topRightCorner<3, 1>() = x.segment<3>(3) + centre - r * centre;
        solved = x.allFinite() && scale > 0;
      }
    }
    if (!solved) {
      const Eigen::Matrix3d a = current.topLeftCorner<3, 3>();
      const Eigen::Vector3d b = current.topRightCorner<3, 1>();
      std::vector<Eigen::Vector3d> p, q;
      std::vector<double> w;
      p.reserve(st.pairs), q.reserve(st.pairs), w.reserve(st.pairs);
      for (std::size_t k = 0; k < n; ++k) {
        if (!(dist2[k] >= 0 && dist2[k] <= st.cutoff)) continue;
        p.push_back(moved_point(a, b, k));
        const auto& qt = tc.points[match[k]];
        q.emplace_back(qt[0], qt[1], qt[2]);
        w.push_back(weight(k));
      }
      step = internal::umeyama(p, q, w, options.with_scale);
    }
    current = step * current;
    ++result.iterations;
    st = correspond();
    const bool small_rms = std::abs(st.rms - prev_rms) <= options.relative_rmse * st.rms + exact;
    const bool small_fit = std::abs(st.fitness - prev_fit) <= options.relative_fitness * std::max(st.fitness, 1e-300);
    prev_rms = st.rms, prev_fit = st.fitness;
    if (small_rms && small_fit) {
      result.converged = true;
      if (!options.ignore_convergence) break;
    }
  }
  progress.report("icp", 1.0);
  result.transform = internal::from_eigen(current);
  result.rms = st.rms;
  result.fitness = st.fitness;
  result.scale = std::cbrt(std::abs(current.topLeftCorner<3, 3>().determinant()));
  result.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return result;
}

}  // namespace graft

#undef GRAFT_INLINE
