// SPDX-License-Identifier: GPL-3.0-or-later
// Part-in-whole alignment (composition paper, section 4.1): move model B so that a chosen part
// of it lies on a chosen part of model A. PCA gives candidate placements, ICP refines them.
//
// Declarations only; definitions in align_impl.h (compiled for graft::SurfaceMesh in
// graft::instances).
#pragma once

#include <graft/core/config.h>
#include <graft/core/types.h>
#include <graft/registration/icp.h>

#include <cstddef>
#include <vector>

namespace graft {

/// The vertices of the faces `part` (indices in the order of faces(mesh)) as an oriented,
/// weighted point set: each vertex weighs a third of the area of its selected faces, its normal
/// is the area-weighted mean of theirs. An empty `part` means every face.
/// Throws Error(invalid_argument) for an index out of range, Error(invalid_mesh) when the part
/// has no area. O(V + F).
template <class FaceGraph>
PointCloud part_cloud(const FaceGraph& mesh, const std::vector<std::size_t>& part = {});

/// Options of align_parts. Distances are relative to the diagonal of A's part's bounding box.
struct AlignOptions {
  bool with_scale = false;    ///< also find a uniform scale (from the parts' spreads, then ICP)
  bool allow_mirror = false;  ///< also try reflected placements (the result may then mirror)
  /// Coarse stage: every placement that maps B's principal axes onto A's (24 rotations, 48 with
  /// mirrors) is refined by a few ICP iterations on a subsample; the best few go on.
  std::size_t coarse_samples = 1500;
  int coarse_iterations = 8;
  double coarse_distance = 0.3;
  /// Part-in-whole (A's part more than 1.5 times the area of B's): at most this many regions
  /// of A's part are tried as the place of B's part.
  std::size_t max_seeds = 48;
  /// Fine stage: ICP on every point, first within `fine_distance_start`, then within
  /// `fine_distance` (both times the part diagonal).
  double fine_distance_start = 0.05;
  double fine_distance = 0.01;
  int fine_iterations = 50;
  double trim_fraction = 0.9;  ///< for partial overlap: the share of B's part expected on A's
  double max_normal_angle = 60;
  ProgressCallback progress;  ///< stages "pca", "coarse", "fine"; false cancels
};

/// What align_parts found.
struct AlignResult {
  Transform transform;  ///< moves B (all of it) so that its part lies on A's part
  double rms = 0;       ///< RMS distance of the used pairs (model units of A)
  double fitness = 0;   ///< share of B's part points with a pair on A's part within fine_distance
  int iterations = 0;   ///< fine ICP iterations
  bool converged = false;
  bool cancelled = false;
  double scale = 1;
  bool mirrored = false;
  int hypotheses = 0;  ///< coarse placements tried
  double seconds_pca = 0, seconds_coarse = 0, seconds_fine = 0;
};

/// Finds the transform that moves `b`'s part `part_b` onto `a`'s part `part_a`.
///
/// Requires triangle meshes (checked with require()); parts as from select_faces (an empty
/// part means the whole mesh). Neither mesh is modified. Throws graft::Error for invalid
/// meshes, parts out of range or without area. An alignment that does not settle is a result
/// with converged = false, not an error.
/// Degenerate parts: when a part's principal spreads are equal (a sphere, a cube) or zero (a
/// plane has no third axis), the coarse stage cannot tell the axes apart; it tries all 24
/// (or 48) axis assignments anyway and keeps the one ICP fits best, so the answer is one of the
/// equally good placements (for rotationally symmetric parts the turn about the axis is
/// arbitrary). The point-to-plane step falls back to point-to-point when a part slides in
/// itself (planes, cylinders).
/// Complexity: O((n_a + n_b) log n_a) per ICP iteration; deterministic, parallel with TBB.
template <class FaceGraph>
AlignResult align_parts(const FaceGraph& a, const std::vector<std::size_t>& part_a, const FaceGraph& b,
                        const std::vector<std::size_t>& part_b, const AlignOptions& options = {});

/// Plain rigid ICP of the whole mesh `source` onto the whole mesh `target` from `initial`
/// (point-to-plane on their vertices). See icp() for the options and guarantees.
template <class FaceGraph>
IcpResult icp_meshes(const FaceGraph& target, const FaceGraph& source, const Transform& initial,
                     const IcpOptions& options);

#if GRAFT_EXTERN_TEMPLATES
extern template PointCloud part_cloud<SurfaceMesh>(const SurfaceMesh&, const std::vector<std::size_t>&);
extern template AlignResult align_parts<SurfaceMesh>(const SurfaceMesh&, const std::vector<std::size_t>&,
                                                     const SurfaceMesh&, const std::vector<std::size_t>&,
                                                     const AlignOptions&);
extern template IcpResult icp_meshes<SurfaceMesh>(const SurfaceMesh&, const SurfaceMesh&, const Transform&,
                                                  const IcpOptions&);
#endif

}  // namespace graft
