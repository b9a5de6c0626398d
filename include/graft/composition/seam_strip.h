// SPDX-License-Identifier: GPL-3.0-or-later
// Stage 5b of composition, after the exact join (seam.h): the seam made of the two models'
// cut curves. The join closes the seam with pieces of the transition surface, a level set
// over the voxel centres with points of its own in every voxel it crosses; where the models
// are turned apart those pieces are strips a few voxels wide whose inner points lie away from
// both models. This stage triangulates each such piece again from its border alone, so the
// strip spans from A's cut curve to B's with no point in between (the paper's stitching of
// border to border, on the exact join's curves).
#pragma once

#include <graft/composition/stitch.h>

#include <cstddef>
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
};

/// What rebuild_seam_strips() did, counted in regions: connected sets of seam triangles
/// (joined through their edges) that have points no model triangle uses.
struct SeamStrips {
  std::size_t regions = 0;         ///< regions with points of their own
  std::size_t rebuilt = 0;         ///< triangulated again from their borders
  std::size_t caps = 0;            ///< kept: bounded by one model's curve only (a cap, nothing to join)
  std::size_t other_shapes = 0;    ///< kept: three or more loops, a pinched border, a loop over max_loop, or no valid triangulation
  std::size_t crossing = 0;        ///< kept: their new triangles crossed other faces (or made an edge another region made)
  std::size_t removed_points = 0;  ///< points of the rebuilt regions' own, gone
  /// The rebuilt regions' triangles are the soup's from this index on (all of them tested
  /// against every triangle of the soup, by internal::triangles_cross).
  std::size_t first_new = 0;
};

/// Re-triangulates the seam regions of a joined soup (triangles whose origin is
/// FaceOrigin::seam) from the points on their borders. A region is rebuilt when it touches
/// faces of both A and B (a strip between the two cut curves, not a cap over a part only one
/// model has) and its border is one loop (CGAL's triangulate_hole_polyline: least area and
/// dihedral angles) or two (the least-length strip of stitch()'s optimal zip). The new
/// triangles are oriented like the ones they replace, use no edge that the soup has
/// elsewhere, are not degenerate, and cross no face of the result (CGAL's exact
/// self-intersection test on the faces whose boxes meet theirs); a region whose new
/// triangles fail any of this keeps its old ones. The other triangles keep their order; the
/// rebuilt regions' triangles follow them; the points no triangle uses are removed (the
/// others keep their order) and `smoothable` is reset to none.
///
/// Requires: `s` an oriented manifold soup (no directed edge in two triangles; otherwise
/// nothing is changed), one origin per triangle.
/// Guarantees: closedness, manifoldness, the pieces and the model triangles are unchanged;
/// no new crossing pair involves a rebuilt triangle. Deterministic.
/// Complexity: O(T) hashing for T triangles, O(n^3) at worst per one-loop region of n border
/// points (Delaunay-restricted in practice), O(n m) per two-loop region, plus the crossing
/// test of the rebuilt triangles' neighbourhoods, O(F log F).
SeamStrips rebuild_seam_strips(StitchedMesh& s, const SeamStripOptions& options = {});

}  // namespace graft
