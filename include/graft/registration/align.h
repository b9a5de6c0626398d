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

/// Options of align_parts. Distances are relative to the size of a part (see each).
struct AlignOptions {
  bool with_scale = false;    ///< also find a uniform scale (from the regions' sizes, then ICP)
  bool allow_mirror = false;  ///< also try reflected placements (the result may then mirror)
  /// Coarse stage: placements that map B's part's principal axes onto those of A's part (at the
  /// ratio of their spreads) and onto those of the regions of A's part most like B's part (see
  /// `regions`); each is tried by a short ICP on a subsample and scored both ways, the best 24
  /// by longer runs, the best 4 longer still and with the scale.
  std::size_t coarse_samples = 1500;
  int coarse_iterations = 8;
  double coarse_distance = 0.3;  ///< coarse pairing distance, times B's part radius
  /// Regions: around `max_seeds` sites spread over A's part, the ball (of B's part's radius, or
  /// with_scale of every radius from `min_region` times A's part diagonal up to all of it) whose
  /// samples have B's part's shape (spreads' ratios, area, extent); the best `regions` are tried.
  std::size_t max_seeds = 128;
  std::size_t regions = 48;
  double min_region = 0.03;
  /// Fine stage: ICP on every point, first within `fine_distance_start`, then within
  /// `fine_distance` (both times the part diagonal).
  double fine_distance_start = 0.05;
  double fine_distance = 0.01;
  int fine_iterations = 50;
  double trim_fraction = 0.9;  ///< for partial overlap: the share of B's part expected on A's
  double max_normal_angle = 60;
  /// The verdict: a point of B's part lies on A when it is within fit_tolerance times B's
  /// part's (moved) diagonal of A's part's surface.
  double fit_tolerance = 0.01;
  ProgressCallback progress;  ///< stages "pca", "coarse", "fine"; false cancels
};

/// How an alignment ended. aligned: B's part lies on A's part (surface_fit at least 0.95 times
/// trim_fraction) and no clearly different placement found fits nearly as well. rough: the best
/// placement found leaves more of B's part off A (the shapes differ; or the place was not
/// found): `transform` is a best effort. ambiguous: a clearly different placement fits about as
/// well (a symmetric part; a plane; a sphere): `transform` is one of them. cancelled: the
/// progress callback said stop; `transform` is the identity.
enum class AlignStatus {
  aligned,    ///< B's part lies on A's part, in one place
  rough,      ///< too much of B's part is off A
  ambiguous,  ///< another placement fits about as well
  cancelled,  ///< stopped by the progress callback
};
inline const char* to_string(AlignStatus s) noexcept {
  switch (s) {
    case AlignStatus::aligned: return "aligned";
    case AlignStatus::rough: return "rough";
    case AlignStatus::ambiguous: return "ambiguous";
    case AlignStatus::cancelled: return "cancelled";
  }
  return "unknown";
}

/// What align_parts found.
struct AlignResult {
  AlignStatus status = AlignStatus::rough;
  Transform transform;  ///< moves B (all of it) so that its part lies on A's part
  double rms = 0;       ///< RMS distance of the used pairs (model units of A)
  double fitness = 0;   ///< share of B's part points with an ICP pair on A's part within fine_distance
  double surface_fit = 0;  ///< share of B's part's surface within fit_tolerance of A's part's surface
  /// Two-sided misfit at a tolerance of 2% of B's part radius, in [0, 1] (0: the surfaces
  /// coincide): of the placement returned, and of the best clearly different one (infinity if none).
  double score = 1, runner_up = 0;
  int iterations = 0;   ///< fine ICP iterations
  bool converged = false;  ///< the fine ICP met its stopping rule
  bool cancelled = false;
  double scale = 1;
  bool mirrored = false;
  int hypotheses = 0;  ///< coarse placements tried
  double seconds_pca = 0, seconds_coarse = 0, seconds_fine = 0;
};

/// Finds the transform that moves `b`'s part `part_b` onto `a`'s part `part_a` (a part in a
/// whole, at any placement, with with_scale at any size: B's part need not be all of A's).
///
/// Requires triangle meshes (checked with require()); parts as from select_faces (an empty
/// part means the whole mesh). Neither mesh is modified. Throws graft::Error for invalid
/// meshes, parts out of range or without area, bad options.
/// Guarantees: status aligned only when the surface check holds (see AlignStatus); otherwise
/// the best placement found, with status rough or ambiguous (expected outcomes, not errors).
/// Degenerate parts: when a part's principal spreads are equal (a sphere, a cube) or zero (a
/// plane has no third axis), the coarse stage tries all 24 (or 48) axis assignments and keeps
/// the one that fits best; such parts come back ambiguous. The point-to-plane step falls back
/// to point-to-point when a part slides in itself (planes, cylinders).
/// Complexity: O(F) to sample the parts, O(max_seeds n log n) for the regions (n = 4096 samples),
/// then O((n_a + n_b) log n_a) per ICP iteration; deterministic, parallel with TBB.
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
