// SPDX-License-Identifier: GPL-3.0-or-later
// Rigid (optionally similarity) ICP between oriented point sets, and the PCA frames that
// start it. The mesh-level entry points are in align.h.
//
// Declarations; the definitions are in icp_impl.h, compiled once into graft::instances.
#pragma once

#include <graft/core/progress.h>
#include <graft/core/transform.h>
#include <graft/registration/kd_tree.h>

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace graft {

/// Points with unit normals and weights (an area share per point when sampled from a mesh).
struct PointCloud {
  std::vector<std::array<double, 3>> points;
  std::vector<std::array<double, 3>> normals;  ///< unit length, or empty (no normal tests, point-to-point only)
  std::vector<double> weights;                 ///< > 0, or empty (all 1)
  /// As a target: points that stand on the border of the surface they sample, or empty. A
  /// source point whose nearest target point is one of them lies beyond that surface (a
  /// partial overlap) and gets no pair. Ignored in a source.
  std::vector<char> border;
  std::size_t size() const { return points.size(); }
};

/// The weighted principal frame of a point set: centroid, axes by decreasing variance.
struct PrincipalFrame {
  std::array<double, 3> centroid{};
  std::array<std::array<double, 3>, 3> axes{};  ///< unit, orthogonal, right-handed
  std::array<double, 3> spread{};               ///< standard deviation along each axis
};

/// The weighted centroid, principal axes and spreads of `cloud` (Eigen's self-adjoint solver
/// on the 3x3 covariance). Requires a non-empty cloud. O(n).
PrincipalFrame principal_frame(const PointCloud& cloud);

/// The same frame from a point set's moments about a point `origin`: total weight `weight`
/// (> 0), weighted sum of (p - origin) and of its products (xx, xy, xz, yy, yz, zz). For frames
/// of many nested regions of one point set (prefix sums), in O(1) each.
PrincipalFrame principal_frame(double weight, const std::array<double, 3>& sum, const std::array<double, 6>& products,
                               const std::array<double, 3>& origin);

/// How icp() matches and moves.
struct IcpOptions {
  /// Pairs farther apart than this are not used (model units). Must be > 0.
  double max_correspondence_distance = 0;
  /// Pairs whose normals differ by more than this angle (degrees) are not used; 180 turns the
  /// test off. Only when both clouds have normals.
  double max_normal_angle = 60;
  /// Keep only this fraction of the remaining pairs, the closest ones (trimmed ICP), in (0, 1].
  double trim_fraction = 0.9;
  /// Point-to-plane (when the target has normals): converges in a few iterations on smooth
  /// surfaces. Falls back to point-to-point for an iteration whose point-to-plane system is
  /// degenerate (a plane, a cylinder).
  bool point_to_plane = true;
  /// Also estimate a uniform scale (a seventh unknown of the point-to-plane step, or Umeyama's
  /// similarity in the point-to-point one).
  bool with_scale = false;
  /// Open3D's stopping rule: stop when both the RMS and the fitness change by less than these
  /// (relative to their value) from one iteration to the next, or after max_iterations.
  double relative_rmse = 1e-6;
  double relative_fitness = 1e-6;
  int max_iterations = 30;
  /// Run every iteration, even once converged (for benchmarks).
  bool ignore_convergence = false;
  ProgressCallback progress;  ///< stage "icp"; returning false stops (result not converged)
};

/// What icp() found, shaped like Open3D's RegistrationResult.
struct IcpResult {
  Transform transform;  ///< moves the source onto the target
  double rms = 0;       ///< RMS distance of the used pairs at `transform` (point-to-point)
  double fitness = 0;   ///< inlier fraction: source points with a pair within the distance
  int iterations = 0;
  bool converged = false;  ///< the stopping rule was met before max_iterations
  bool cancelled = false;
  double scale = 1;  ///< the uniform scale in `transform` (1 unless with_scale)
  double seconds = 0;
};

/// A target point set prepared for repeated ICP runs: its kd-tree is built once.
class IcpTarget {
 public:
  /// Requires a non-empty cloud with finite points; throws Error(invalid_argument) otherwise.
  /// O(n log n).
  explicit IcpTarget(PointCloud cloud);
  /// The cloud as stored: the same points, normals and weights, reordered as the kd-tree's
  /// leaves hold them so that nearby points are near in memory (indices differ from the input's).
  const PointCloud& cloud() const { return cloud_; }
  const KdTree& tree() const { return tree_; }

 private:
  PointCloud cloud_;
  KdTree tree_;
};

/// Iterative closest points: refines `initial` so that `source` moved by it lies on `target`.
///
/// Each iteration: move the source, find each point's nearest target point (kd-tree, in
/// parallel with TBB when available), drop pairs beyond the distance or with incompatible
/// normals, keep the closest trim_fraction, solve for the increment (point-to-plane, or
/// point-to-point / Umeyama with scale), compose. The correspondences are exact nearest
/// points, but each is looked up again only when its point has moved by more than half the
/// gap between its nearest and second nearest target points since the last look-up (so a
/// converging run barely touches the tree), and the point-to-plane system is summed in the
/// same pass. Deterministic: the same inputs give the same transform bit for bit, with or
/// without TBB.
/// Throws Error(invalid_argument) for an empty source or bad options. A run that finds fewer
/// than 6 pairs stops with converged = false (an expected outcome, not an error).
/// Complexity: O(iterations * n log m) for n source and m target points.
IcpResult icp(const IcpTarget& target, const PointCloud& source, const Transform& initial, const IcpOptions& options);

}  // namespace graft
