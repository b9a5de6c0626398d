// SPDX-License-Identifier: GPL-3.0-or-later
// Stage 2 of composition: the weighted N6 voxel graph (eq. 1-2 of the paper) and its minimal
// cut with Boost's Boykov-Kolmogorov max-flow, on flat arrays.
#pragma once

#include <graft/composition/voxel_grid.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace graft {

/// How a cut attempt ended. Only `cut` carries labels.
enum class CutStatus {
  cut,         ///< labels and cost are valid
  no_overlap,  ///< no voxel holds both surfaces: the models do not meet in the volume
  no_keep_a,   ///< no constrained face of A lies in the volume
  no_keep_b,   ///< no constrained face of B lies in the volume
  conflict,    ///< a voxel holds constrained faces of both models (see conflict_voxel)
};
const char* to_string(CutStatus s) noexcept;

/// Per-voxel distances of eq. 2, by voxel kind: boundary 1, intersection 1/(10k), empty
/// 1/(100 n k), with k intersection voxels among n. k = 0 gives intersection = empty = 0.
struct KindDistances {
  double empty = 0, boundary = 1, intersection = 0;
};
KindDistances eq2_distances(std::size_t voxels, std::size_t intersection_voxels);

struct MinCutResult {
  CutStatus status = CutStatus::cut;
  /// One byte per voxel: 0 = labelled "model A" (source side), 1 = "model B" (sink side).
  std::vector<std::uint8_t> labels;
  double cost = 0;  ///< sum of the capacities of the N6 edges between differently labelled voxels
  double flow = 0;  ///< the max-flow value Boykov-Kolmogorov returned (equals cost up to rounding)
  std::array<std::size_t, 3> kinds{0, 0, 0};  ///< voxel counts: empty, boundary, intersection
  std::size_t keep_a_voxels = 0, keep_b_voxels = 0;
  std::size_t conflict_voxel = 0;  ///< with status conflict: the first such voxel's index
  double bytes_per_voxel = 0;      ///< memory of the graph and the solver's per-vertex arrays
  double seconds_build = 0, seconds_flow = 0;
  /// With cap_cost > 0: per voxel, bit 0 set when it is outside A, bit 1 when outside B (see
  /// mark_outside); empty otherwise. join_on_transition_surface takes it instead of flooding again.
  std::vector<std::uint8_t> outside;
};

/// Both models' outside flags per voxel: bit 0 set when the voxel is outside A, bit 1 when
/// outside B (mark_outside's two floods, run at the same time with TBB). Linear in the voxels.
std::vector<std::uint8_t> outside_flags(const VoxelRaster& raster);

/// The minimal cut of the N6 grid graph of `raster`: voxels with voxel_keep_a tied to the
/// source, with voxel_keep_b to the sink (infinite capacity); the edge between neighbours p, q
/// weighs min(dist_p, dist_q) (eq. 1), with dist from `voxel_distance` when it is given (one
/// finite, non-negative value per voxel: a pluggable distance) or eq. 2 otherwise.
///
/// With eq. 2 and `full_grid` false (the default) the cut runs on the voxels that hold a
/// surface only: the empty voxels' weight, 1/(100 n k), is taken to 0, which makes them join
/// nothing. The labels of the surface voxels are then a minimum of eq. 2 up to the empty
/// voxels' share (under 6/(100 k) in all, less than one intersection voxel's weight; tests
/// check the cost against the full grid's). Empty voxels take the label of the nearest
/// surface voxel; a piece of surface tied to neither terminal takes one label, that of its
/// first voxel reached from the labelled ones, so the cut never passes through it. This is what makes the cut fast: a
/// few percent of the grid, 10-17 bytes per voxel (12 on the benchmarks' grids). `full_grid` true (or a
/// `voxel_distance`) cuts the whole grid, about 34 bytes per voxel, Boost's own arrays included.
///
/// The graph is implicit: capacities come from the distances, and one float per undirected
/// edge holds the residual of its +x/+y/+z arc (the opposite arc's is 2c minus it).
/// Residuals below 1e-6 of an edge's capacity count as saturated (float rounding), so `cost`
/// can exceed the exact minimum by at most that fraction per cut edge. `cost` is always
/// evaluated on the whole grid with the distances in force (eq. 2 including empty voxels).
/// Throws Error(invalid_argument) when `voxel_distance` has the wrong size or a negative or
/// non-finite value; Error(resource_limit) for more than 2^29 voxels. Deterministic.
/// Complexity: Boykov-Kolmogorov, near-linear in the graph's nodes on grids in practice.
///
/// `cap_cost` > 0 also charges the voxels a cap would cross: those holding no surface and lying
/// inside exactly one of the two solids (each solid's outside is a 6-connected flood from the
/// grid's border). They weigh cap_cost each and join the graph, so the cut pays for the area of
/// transition surface between the two models (which becomes the result's seam or cap) as well
/// as for the surface it crosses. Eq. 2 counts them as empty: its cut slides for free between
/// two surfaces a few voxels apart, and cuts a horn only one model has as readily as a place
/// where both surfaces meet. 0 is eq. 2 as the paper gives it. Ignored with a `voxel_distance`.
/// The flags cost one byte per voxel (kept in `outside`); the graph grows by the one-solid voxels.
/// With caps charged, a boundary voxel that has the other model's surface among its 26
/// neighbours weighs beside_weight times eq. 2's: of two cuts through as much surface of one
/// model, the one where the other's is a voxel away leaves borders at most two voxels apart,
/// whose seam stays within a voxel of both models; the other leaves a cap.
///
/// `avoid` (one byte per voxel, nonzero to avoid; null for none) raises those voxels' distance
/// to at least avoid_distance, so the cut crosses them only where every other cut costs more
/// (compose() keeps it off the places where a model crosses itself). Throws
/// Error(invalid_argument) when it has the wrong size.
MinCutResult min_cut(const VoxelRaster& raster, const std::vector<float>* voxel_distance = nullptr,
                     bool full_grid = false, float cap_cost = 0, const std::vector<std::uint8_t>* avoid = nullptr);

/// The distance min_cut() gives an avoided voxel: that of 64 boundary voxels of eq. 2.
inline constexpr float avoid_distance = 64;

/// With cap_cost > 0, the factor on the distance of a boundary voxel that has the other
/// model's surface in one of its 26 neighbours (see min_cut()). On the scoreboard's compose
/// family (2026-12-24) 0.75 left fewer cap vertices than 1 on the turned copies and lost no
/// case; 0.5 lost one (its seam strayed a little more).
inline constexpr float beside_weight = 0.75f;

}  // namespace graft
