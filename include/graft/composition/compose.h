// SPDX-License-Identifier: GPL-3.0-or-later
// Minimal-cut model composition (the paper's §3-4): two placed models and "keep" faces on
// each in, one mesh out, joined where the models are closest.
#pragma once

#include <graft/composition/min_cut.h>
#include <graft/composition/seam_strip.h>
#include <graft/composition/stitch.h>
#include <graft/composition/voxel_grid.h>
#include <graft/core/config.h>
#include <graft/core/progress.h>
#include <graft/core/types.h>

#include <CGAL/boost/graph/copy_face_graph.h>

#include <array>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace graft {

struct ComposeOptions {
  /// The transition volume (x0, y0, z0, x1, y1, z1): where the models may join. Default:
  /// the bounding box of both models, padded by one voxel on each side.
  std::optional<std::array<double, 6>> volume;
  /// Voxels along the volume's longest side; 0: voxel_size if set, else the default.
  std::uint32_t resolution = 0;
  double voxel_size = 0;  ///< the voxel side, when resolution is 0 (0: the default grid; negative or NaN: Error)
  /// Default resolution: 96 along the longest side, lowered to fit memory_budget.
  std::uint32_t default_resolution = 96;
  /// Memory the voxel stages may use. An explicit resolution or voxel size that needs more is
  /// an Error(resource_limit) saying how much it would need; so is a budget too small for
  /// any grid.
  std::size_t memory_budget = std::size_t(1) << 30;
  /// A per-voxel distance replacing eq. 2 (one finite value >= 0 per voxel of the raster it
  /// is given, e.g. a continuous distance between the two surfaces). Empty: eq. 2.
  std::function<std::vector<float>(const VoxelRaster&)> voxel_distance;
  /// The weight of a voxel inside exactly one of the two solids (min_cut's cap_cost), in units
  /// of a voxel holding one model's surface: the cut pays for the cap or seam area it leaves.
  /// 0 is the paper's eq. 2, which counts those voxels as empty.
  float cap_cost = 1;
  bool stitch = true;            ///< false: return the two clipped models (the paper's Fig. 9)
  /// Exact seam: the pieces of the transition surface between A's and B's cut curves are
  /// triangulated again from the curves' points (seam_strip.h), so the seam spans from one
  /// model to the other with no point of its own in between. false: the surface's own
  /// triangles (points in every voxel it crosses).
  bool seam_strips = true;
  int smooth_iterations = 3;     ///< Laplacian passes near the seam (§4.5); 0: none; negative: Error
  double smooth_distance = 1.5;  ///< in voxel sides: how far from the seam vertices move
  double smooth_weight = 0.5;    ///< how far each pass moves a vertex towards its neighbours' mean
  bool keep_labels = false;      ///< fill ComposeResult::labels
  bool keep_surface = false;     ///< fill ComposeResult::transition_surface
  ProgressCallback progress;
};

enum class ComposeStatus {
  composed,    ///< the output holds the composition
  no_overlap,  ///< the models do not meet in the transition volume
  no_keep_a,   ///< no constrained face of A lies in the transition volume
  no_keep_b,   ///< no constrained face of B lies in the transition volume
  conflict,    ///< constrained faces of A and B share a voxel (message says where)
  cancelled,   ///< the progress callback asked to stop
  // A result was made and is in `out`, but it breaks the guarantee below:
  open_seam,          ///< border loops left open (open_loops) although A and B are closed
  self_intersecting,  ///< faces cross that did not in the inputs (new_self_intersections)
  capped,             ///< over 1% of the output's vertices are farther than a voxel from A and B (cap_points)
  split,              ///< A and B are one piece each, the output is in several (pieces): a part was cut off
};
/// True for the statuses whose result is in `out` but breaks the guarantee (open_seam,
/// self_intersecting, capped, split; when several hold, the first of these is given).
inline bool is_flawed(ComposeStatus s) noexcept {
  return s == ComposeStatus::open_seam || s == ComposeStatus::self_intersecting || s == ComposeStatus::capped ||
         s == ComposeStatus::split;
}
const char* to_string(ComposeStatus s) noexcept;

struct ComposeResult {
  ComposeStatus status = ComposeStatus::composed;
  std::string message;                  ///< for a status other than composed: what and where
  std::vector<FaceOrigin> face_origin;  ///< per face of the output (of output A, then B, without stitching)
  VoxelGrid grid;
  std::array<std::size_t, 3> voxel_kinds{0, 0, 0};  ///< empty, boundary, intersection (k)
  double cut_cost = 0;
  std::size_t seam_loops = 0;      ///< pairs of border loops zipped
  std::size_t open_loops = 0;      ///< border loops of the output (0 when A and B are closed and all paired)
  std::size_t filled_loops = 0;    ///< pin-holes (under 8 voxel sides around) closed by a fan
  std::size_t dropped_pieces = 0;  ///< slivers the cut made that hold no constrained face, removed
  /// Pairs of faces of the output that intersect and are not a pair of unchanged faces of one
  /// input (a face made or moved by the composition, or A against B), after smoothing: the
  /// count an independent check with CGAL's self_intersections on the written file gives
  /// beyond the inputs' own pairs.
  std::size_t new_self_intersections = 0;
  std::size_t pieces = 0;            ///< connected components of the output
  int extra_smoothing = 0;           ///< smoothing passes added to unfold the seam (voxel clip only)
  /// True when the models were joined exactly on the transition surface (seam.h); false when
  /// the voxel clip and zipper were used: with a user transition volume, or when the exact
  /// join failed (exact_seam_failure says why, e.g. a model crossing itself at the cut).
  bool exact_seam = false;
  /// Exact seam only: vertices of the seam farther than a voxel from both A and B (caps
  /// closing a part only one model has, where the cut went through it).
  std::size_t cap_points = 0;
  /// Exact seam with seam_strips: what the rebuilding of the seam's regions did (caps over a
  /// part only one model has keep their triangles, and so their points, counted in cap_points).
  SeamStrips seam_strips;
  std::string exact_seam_failure;
  /// True when the first cut went through a place where A or B crosses itself (the exact join
  /// cannot cut a model there) and the cut made again away from those places was joined.
  bool cut_avoided_crossings = false;
  std::size_t crossing_input_faces = 0;  ///< faces of A and B that cross another of their own (counted only then)
  std::vector<std::uint8_t> labels;  ///< with keep_labels: 0 = A, 1 = B, per voxel
  SurfaceMesh transition_surface;    ///< with keep_surface
  double ms_rasterize = 0, ms_cut = 0, ms_clip = 0, ms_stitch = 0, ms_total = 0;
};

/// Composes `a` and `b` (already placed) into `out`: keeps the faces `keep_a` of A and
/// `keep_b` of B (indices in the order of faces(), as from select_faces), finds the cheapest
/// place to switch from one to the other by a minimal cut of the voxel graph of the
/// transition volume, clips both models there and zips their borders into one mesh.
///
/// Requires triangle meshes without non-manifold vertices, non-empty keep lists with indices
/// in range, a finite cap_cost >= 0 (Error(invalid_mesh) / Error(invalid_argument) otherwise,
/// naming the problem).
/// The cut's weights: eq. 2 of the paper (a voxel both surfaces cross is nearly free, one that
/// one surface crosses weighs 1), and with cap_cost > 0 also the empty voxels inside exactly one
/// of the two models, which the seam or a cap would have to cross (min_cut.h). So the cut goes
/// where the two surfaces meet rather than between two surfaces a few voxels apart, or through
/// a part only one model has.
/// How: on the default grid both models are cut on one transition surface and the seam is
/// the part of that surface inside exactly one of them (seam.h; exact_seam true). When the
/// surface cuts a model where it crosses itself (CGAL's corefinement cannot cut there), the
/// cut is made again with the voxels round those crossings avoided (cut_avoided_crossings). With
/// a user transition volume, or when that cut cannot avoid them either, each model is clipped along its edges at the voxel labels and the borders are zipped
/// and smoothed (clip.h, stitch.h; the smooth_* options apply to this path only).
/// Guarantees with status composed: `out` is consistently oriented and manifold; it is closed
/// when A and B are closed; no two of its faces cross unless they are unchanged faces of one
/// input that crossed there already; at least 99% of its vertices lie within a voxel of A or B
/// (no large caps); it is one piece when A and B are one piece each; constrained faces are
/// unchanged, except where constrained faces of the two models come within two voxels of each
/// other (the surface may cut them there); faces farther than a voxel from the seam are A's and
/// B's own (smooth_distance with the zipper). `pieces` counts its components (checked only when
/// A and B are one piece each). Without stitching, `out` is cut A and `out_b` (required then)
/// cut B. Expected failures come back as a status with `out` left
/// empty, except the flawed results (open_seam, self_intersecting, capped, split: is_flawed()), which
/// are left in `out` for inspection, with the counts. Complexity: rasterization
/// O(F + voxels), the cut near-linear in the voxels in practice, the exact join O(voxels) plus
/// the corefinement of the faces near the surface. Deterministic, with or without TBB.
template <class FaceGraph>
ComposeResult compose(const FaceGraph& a, const std::vector<std::size_t>& keep_a, const FaceGraph& b,
                      const std::vector<std::size_t>& keep_b, const ComposeOptions& options, FaceGraph& out,
                      FaceGraph* out_b = nullptr);
// (defined below: a thin layer over the SurfaceMesh pipeline; other mesh types are copied in
// and out, faces in order)

/// Splits the edges of `mesh` that cross a side of the box [lo, hi] (not wholly inside it but
/// meeting it) and are longer than `max_length`, until none is (at most 8 rounds), so that a
/// box selection of the faces meeting the box ends within about max_length of the box. The
/// command's `box:` keep selections use it with the composition's voxel size: a long face of
/// a CAD model that reaches from one keep box to the other would otherwise tie both models
/// to one voxel (conflict). Points are added on the edges only (the shape does not change).
/// O(F) per round.
void split_edges_across_box(SurfaceMesh& mesh, const std::array<double, 3>& lo, const std::array<double, 3>& hi,
                            double max_length);

/// The grid compose() would use for these models and options (resolution, budget, volume).
/// Throws Error(resource_limit) when an explicit resolution exceeds the budget.
VoxelGrid composition_grid(const std::array<double, 6>& models_box, const ComposeOptions& options);

namespace internal {
// The pipeline itself, on graft::SurfaceMesh (compiled into graft::instances).
ComposeResult compose_surface_meshes(const SurfaceMesh& a, const std::vector<std::size_t>& keep_a, const SurfaceMesh& b,
                                     const std::vector<std::size_t>& keep_b, const ComposeOptions& opt,
                                     SurfaceMesh& out, SurfaceMesh* out_b);
}  // namespace internal

template <class FaceGraph>
ComposeResult compose(const FaceGraph& a, const std::vector<std::size_t>& keep_a, const FaceGraph& b,
                      const std::vector<std::size_t>& keep_b, const ComposeOptions& options, FaceGraph& out,
                      FaceGraph* out_b) {
  if constexpr (std::is_same_v<FaceGraph, SurfaceMesh>) {
    return internal::compose_surface_meshes(a, keep_a, b, keep_b, options, out, out_b);
  } else {
    SurfaceMesh sa, sb, so, sob;
    CGAL::copy_face_graph(a, sa);  // faces keep their order, so keep indices stay valid
    CGAL::copy_face_graph(b, sb);
    ComposeResult r = internal::compose_surface_meshes(sa, keep_a, sb, keep_b, options, so, out_b ? &sob : nullptr);
    clear(out);
    CGAL::copy_face_graph(so, out);
    if (out_b) {
      clear(*out_b);
      CGAL::copy_face_graph(sob, *out_b);
    }
    return r;
  }
}

}  // namespace graft
