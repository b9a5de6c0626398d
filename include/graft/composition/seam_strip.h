// SPDX-License-Identifier: GPL-3.0-or-later
// Stage 5b of composition, after the exact join (seam.h): the seam made of the two models'
// cut curves. The join closes the seam with pieces of the transition surface, a level set
// over the voxel centres with points of its own in every voxel it crosses; where the models
// are turned apart those pieces are strips a few voxels wide whose inner points lie away from
// both models. This stage triangulates each such piece again from its border alone, so the
// strip spans from A's cut curve to B's with no point in between (the paper's stitching of
// border to border, on the exact join's curves); where no such strip is clean, it takes out
// as many of the piece's own points as it can.
#pragma once

#include <graft/composition/stitch.h>

#include <array>
#include <cstddef>
#include <functional>
#include <limits>
#include <cstdint>
#include <vector>

namespace graft {

struct SeamStripOptions {
  /// A region bounded by one loop longer than this keeps its triangles (CGAL's hole
  /// triangulation is cubic in the loop's length when its Delaunay search fails).
  std::size_t max_loop = 400;
  /// The strip between two loops: how much more a triangle costs that folds against the
  /// model's face beside it (StitchOptions::fold_weight).
  double fold_weight = 4;
  /// The regions' own points that must go (e.g. those farther than a voxel from both models,
  /// FarFromModels): thinning, the last resort, takes out only these, and a region with none
  /// of them keeps its triangles when no strip is clean. Empty: every own point.
  std::function<bool(const std::array<double, 3>&)> must_go;
};

/// What rebuild_seam_strips() did, counted in regions: connected sets of seam triangles
/// (joined through their edges) that have points no model triangle uses.
struct SeamStrips {
  std::size_t regions = 0;         ///< regions with points of their own
  std::size_t rebuilt = 0;         ///< triangulated again: from their borders, or thinned
  std::size_t thinned = 0;         ///< of those, their own triangles with fewer points (the last resort)
  std::size_t caps = 0;            ///< kept: bounded by one model's curve only (a cap, nothing to join)
  std::size_t other_shapes = 0;    ///< kept: an open or pinched border, or no point could be taken out
  std::size_t crossing = 0;        ///< kept: every new triangulation crossed other faces (or made an edge another region made)
  std::size_t removed_points = 0;  ///< points of the rebuilt regions' own, gone
  /// The triangles the stage made are the soup's from this index on (all of them tested
  /// against every triangle of the soup, by internal::triangles_cross); none: it made none.
  std::size_t first_new = std::numeric_limits<std::size_t>::max();
};

/// Re-triangulates the seam regions of a joined soup (triangles whose origin is
/// FaceOrigin::seam) from the points on their borders. A region is rebuilt when it touches
/// faces of both A and B (a strip between the two cut curves, not a cap over a part only one
/// model has), by the first of these that is valid: the least-length strip of stitch()'s
/// optimal zip (internal/zip.h) round an annulus (two loops) or along a lens (one loop made of
/// a run of edges beside A and one beside B); CGAL's triangulate_hole_polyline of a one-loop
/// border (least area and dihedral angles); its own triangles with as many of its own points
/// moved onto neighbours as can be (half-edge collapses, each checked on the spot). Valid: the
/// new triangles are oriented like the ones they replace, use no edge that the soup has
/// elsewhere, are not degenerate, and cross no triangle of the result (internal::
/// triangles_cross on the triangles whose boxes meet theirs, exact predicates); a region
/// whose every choice fails keeps its old triangles. The other triangles keep their order; the
/// rebuilt regions' triangles follow them; the points no triangle uses are removed (the
/// others keep their order) and `smoothable` is reset to none.
///
/// Requires: `s` an oriented manifold soup (no directed edge in two triangles; otherwise
/// nothing is changed), one origin per triangle.
/// Guarantees: closedness, manifoldness, the pieces and the model triangles are unchanged;
/// no new crossing pair involves a rebuilt triangle. Deterministic.
/// Complexity: O(T) for T triangles to find the regions; per region with n border points, O(n m)
/// for a strip between runs of n and m, O(n^3) at worst for CGAL's triangulation
/// (Delaunay-restricted in practice), and for thinning, per own point, its neighbours' grid
/// cells; then the crossing test of the changed regions, O(T log T) per round (a round per
/// region that moves on to its next choice, few in practice).
SeamStrips rebuild_seam_strips(StitchedMesh& s, const SeamStripOptions& options = {});

}  // namespace graft
