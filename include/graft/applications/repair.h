// SPDX-License-Identifier: GPL-3.0-or-later
// The composition paper's applications (§5): hole filling and restoration from a model
// database, and piecewise-rigid deformation by composing a model with a moved clone.
//
// Declarations; the definitions are in src/applications/repair.cpp (graft::instances).
#pragma once

#include <graft/applications/database.h>
#include <graft/applications/rim_patch.h>
#include <graft/composition/compose.h>
#include <graft/registration/icp.h>

#include <CGAL/boost/graph/copy_face_graph.h>

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace graft {

/// How fill_hole() and restore() choose, place and join the database model.
struct RepairOptions {
  SearchOptions search;
  /// The best model's fine score (see ModelDatabase: 0 when the surfaces agree, 1 when
  /// nothing is alike) must be at most this; a worse match is the status no_match and nothing
  /// is composed. On the scoreboard's fill and restore families (2026-12-21) a re-meshed,
  /// slightly perturbed copy of the input scores 0.15 (median; 0.47 at the 90th percentile, on
  /// coarse models and beside a dent), and the best unrelated model 0.31 or more.
  double max_score = 0.3;
  /// The placed model must follow the input's good surface in the box (hole filling: all of
  /// it; restoration: the part within side_band of the sides) to within this fraction of the
  /// box's diagonal (the 99th percentile of the input's vertices' distances to the model);
  /// otherwise the status is no_match and nothing is composed: a patch from a model that
  /// strays where the input is known would stray in the hole as much.
  double max_deviation = 0.01;
  /// Constraints on the input: its faces whose corners all lie outside the box or within this
  /// fraction of the box's shortest side from a side of the box. Hole filling, when the input
  /// has a hole's rim in the box: every face farther than six of the composition's voxels
  /// from the rim instead (only a ring round the hole is replaced), and the model's faces
  /// within 2.5 voxels of the rim are kept too, so that the cut crosses the input all round.
  double side_band = 0.15;
  /// Restoration: the model's faces in the box whose corners all lie within this fraction of
  /// the box's shortest side of the box's centre (beyond the distance of the model's surface
  /// nearest the centre) are kept.
  double centre_radius = 0.2;
  /// Hole filling: the model's faces in the box whose corners are all farther than this
  /// fraction of the box's shortest side from the input's surface are kept (the distance
  /// transform of the input's rasterization, 64 voxels along the box's longest side, read at
  /// the corners). When none is that far, the farthest ones (at least 80% of the largest
  /// distance) are kept.
  double hole_distance = 0.1;
  /// true: the rim join first (see fill_hole() and restore()); false: the composition only
  /// (as before the rim join; the benchmarks' baseline).
  bool rim_join = true;
  /// The composition. Its transition volume is the box grown by a quarter: the input and the
  /// placed model are cropped there (the faces whose centroids lie in it), the crops composed
  /// on their own grid, so that they are joined exactly on one transition surface (seam.h),
  /// and the patch put back in the input (see fill_hole()); `volume` is ignored. The
  /// resolution defaults to 64 voxels along the grown box's longest side.
  ComposeOptions compose;
};

enum class RepairStatus {
  repaired,       ///< `out` holds the input with the box's content replaced
  no_match,       ///< no model of the database matches the box well enough (see max_score)
  no_constraint,  ///< the chosen model has no face to keep in the box (message says why)
  not_composed,   ///< the composition failed (compose.status says how) and `out` is empty
  flawed,         ///< a result that breaks compose's guarantee is in `out` (see below)
};
// flawed: no attempt made a clean result: each broke compose's guarantee (compose.status is
// open_seam or self_intersecting, with the counts), or was not manifold, or had a border edge
// the input did not have, or left one of the input's border edges in the box open, or came
// out in more pieces than the input. The attempts (see
// ComposeOptions below): at the grid given, or, without one, the crops at 96, 120 and 72 voxels
// and the whole models with the box as the transition volume at 64. `out` holds the
// least bad result (closed before open, then the fewest new crossings), for inspection, and
// `message` says what is wrong.
const char* to_string(RepairStatus s) noexcept;

struct RepairResult {
  RepairStatus status = RepairStatus::repaired;
  std::string message;
  SearchResult match;                          ///< the model chosen and its scores
  Transform placement;                         ///< moves the chosen model (its own coordinates) onto the input (rigid)
  double deviation = 0;                        ///< see max_deviation: the placed model's distance from the input, over the box's diagonal
  std::size_t keep_input = 0, keep_model = 0;  ///< constrained faces
  /// How the patch was joined: "rim" (the model's surface over the holes zipped to their
  /// rims, patch_holes(); for restore() after the flaw is cut out; `compose` then only says
  /// composed), "compose" (the composition attempts), or "" when nothing was joined.
  std::string join;
  RimPatchResult rim;  ///< the rim join's figures, whether it was taken or not
  ComposeResult compose;
  double ms_search = 0, ms_compose = 0, ms_total = 0;  ///< the search includes its ICP
};

/// Fills a hole (or holes) of `input` inside the closed box `box` (x0, y0, z0, x1, y1, z1)
/// with the surface of the database model that matches the box best (§5.2): the model is
/// found and placed by database.search() (any orientation, refined by ICP) and must follow
/// the input's surface in the box (max_deviation). Then, first, the rim join: the holes whose
/// rims lie in the box are closed with the model's surface over them, joined to the rims by
/// a strip that must follow the model (patch_holes(), its curtain or its zip; `join` "rim":
/// the input is kept whole, unchanged but for its faces along the rims that the curtain
/// splits where the model passes through a rim). When that is not clean, the composition (§5.2; `join` "compose"): the model
/// constrained where it is farthest from the input's surface, the input away from the holes'
/// rims or near the box's sides, the two composed in the box grown by a quarter.
///
/// Requires a manifold triangle mesh input with surface in the box, a non-empty database and a valid
/// box (Error otherwise, as search()). Guarantees with status repaired: outside the box and
/// away from the seam `out` is the input's own surface, and `out` is manifold, with no new
/// crossing faces, no border edge the input did not have, none of the input's border edges
/// inside the box left open (so a closed input with holes in the box comes out closed), and
/// in no more pieces than the input: checked on the result, never assumed. The patch is the
/// model's surface: as close to the input's lost surface as the model is (which nothing in
/// the input can check inside a hole). Expected failures are a status (no_match,
/// no_constraint, not_composed with `out` empty; flawed with the result in `out`).
/// The progress callback of options.compose is asked at stage "join" (before and after the
/// rim join) and at the composition's stages. Deterministic. Complexity: the search, the rim
/// join (O((F + F_model) log F)), then, when it is not clean, one to four compositions.
RepairResult fill_hole(const SurfaceMesh& input, const std::array<double, 6>& box, const ModelDatabase& database,
                       const RepairOptions& options, SurfaceMesh& out);

/// Restores a flawed part of `input` (a dent, a scar, noise) near the centre of `box` with
/// the best database model's surface (§5.1). First the flaw is cut out and the hole closed by
/// the rim join (as fill_hole()): the flaw is where the input strays from the placed model
/// (by more than half a percent of the box's diagonal, or three times the median distance,
/// at most 0.6 max_deviation) in pieces reaching near the box's centre, away from its sides
/// (side_band); the model must follow the input within max_deviation round the cut and
/// everywhere else in the box. Otherwise the composition, with the model constrained near the
/// box's centre. The same requirements and guarantees as fill_hole().
RepairResult restore(const SurfaceMesh& input, const std::array<double, 6>& box, const ModelDatabase& database,
                     const RepairOptions& options, SurfaceMesh& out);

namespace internal {
// Runs `repair` (fill_hole or restore) on a graft::SurfaceMesh copy of `input`, the result
// copied into `out`.
template <class FaceGraph, class Repair>
RepairResult repair_copy(const FaceGraph& input, FaceGraph& out, Repair&& repair) {
  SurfaceMesh in, result;
  CGAL::copy_face_graph(input, in);
  const RepairResult r = repair(in, result);
  clear(out);
  CGAL::copy_face_graph(result, out);
  return r;
}
}  // namespace internal

/// fill_hole() and restore() for any other CGAL FaceGraph (Polyhedron_3, ...): the input is
/// copied into a graft::SurfaceMesh (faces in order) and the result copied out.
template <class FaceGraph>
RepairResult fill_hole(const FaceGraph& input, const std::array<double, 6>& box, const ModelDatabase& database,
                       const RepairOptions& options, FaceGraph& out) {
  return internal::repair_copy(input, out, [&](const SurfaceMesh& in, SurfaceMesh& result) {
    return fill_hole(in, box, database, options, result);
  });
}
template <class FaceGraph>
RepairResult restore(const FaceGraph& input, const std::array<double, 6>& box, const ModelDatabase& database,
                     const RepairOptions& options, FaceGraph& out) {
  return internal::repair_copy(input, out, [&](const SurfaceMesh& in, SurfaceMesh& result) {
    return restore(in, box, database, options, result);
  });
}

/// Piecewise-rigid deformation (§5.3): a model, a part that stays and a part that moves, made
/// once; then any number of moves, each composing the model with a clone moved rigidly
/// (a bent arm, a turned head).
class RigidDeformer {
 public:
  /// `fixed` and `moving` are face indices of `mesh` (as from select_faces), in the model's
  /// own coordinates. Requires a triangle mesh without non-manifold vertices and non-empty,
  /// in-range selections (Error otherwise). The mesh is copied.
  RigidDeformer(const SurfaceMesh& mesh, std::vector<std::size_t> fixed, std::vector<std::size_t> moving);
  /// The same for any other CGAL FaceGraph (copied in, faces in order).
  template <class FaceGraph>
  RigidDeformer(const FaceGraph& mesh, std::vector<std::size_t> fixed, std::vector<std::size_t> moving)
      : RigidDeformer(copied(mesh), std::move(fixed), std::move(moving)) {}

  /// The model with the part `moving` moved by `move` (applied to a clone: a rotation about
  /// a joint, a translation), joined to the part `fixed` where the model and its clone are
  /// closest, by compose() (transition volume: both models' box unless options.volume).
  /// Guarantees as compose(): the fixed faces unchanged, the moving faces moved rigidly by
  /// `move`; closed and manifold when the model is. `move` must be rigid (a rotation and/or
  /// a translation: no mirror, scale or shear; Error(invalid_argument)). Expected failures (the parts do not meet) are
  /// compose's status, with `out` empty. Deterministic. Complexity: one composition.
  ComposeResult apply(const Transform& move, const ComposeOptions& options, SurfaceMesh& out) const;
  /// apply() into any other CGAL FaceGraph.
  template <class FaceGraph>
  ComposeResult apply(const Transform& move, const ComposeOptions& options, FaceGraph& out) const {
    SurfaceMesh result;
    const ComposeResult r = apply(move, options, result);
    clear(out);
    CGAL::copy_face_graph(result, out);
    return r;
  }

  const SurfaceMesh& mesh() const { return mesh_; }

 private:
  template <class FaceGraph>
  static SurfaceMesh copied(const FaceGraph& mesh) {
    SurfaceMesh m;
    CGAL::copy_face_graph(mesh, m);
    return m;
  }
  SurfaceMesh mesh_;
  std::vector<std::size_t> fixed_, moving_;
};

}  // namespace graft
