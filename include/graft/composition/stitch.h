// SPDX-License-Identifier: GPL-3.0-or-later
// Stage 5 of composition: zipping two clipped models into one mesh and smoothing the seam
// (the paper's §4.5).
#pragma once

#include <graft/composition/clip.h>

#include <array>
#include <cstdint>
#include <vector>

namespace graft {

/// Where a face of a composed mesh came from.
enum class FaceOrigin : std::uint8_t { a = 0, b = 1, seam = 2 };

struct StitchOptions {
  /// Border loops of A and B are paired when the mean distance from one loop's vertices to
  /// the other loop is below this (in model units; compose() passes 3 voxel sides).
  double pair_distance = 1;
  /// An unpaired loop no longer than this (a pin-hole the cut left where it grazes a surface)
  /// is closed by a fan of triangles instead of staying open. 0: none.
  double fill_perimeter = 0;
  /// false: each pair is zipped greedily (see stitch()); true: by the strip with the least
  /// total length of its edges across (O(|loop A| |loop B|) per pair, dynamic programming),
  /// which does not fan out from one vertex where the loops are spaced unevenly.
  bool optimal_zip = false;
  /// With optimal_zip: how much more a strip triangle costs when it folds against the part's
  /// face beside it (normals more than about 70 degrees apart): its edge across times
  /// (1 + fold_weight * (0.3 - cos)). 0: the edges' lengths alone.
  double fold_weight = 4;
  int smooth_iterations = 3;   ///< Laplacian passes over the vertices near the seam
  double smooth_distance = 1;  ///< vertices this close to a seam vertex are smoothed
  double smooth_weight = 0.5;  ///< each pass moves a vertex this far towards its neighbours' mean
};

struct StitchedMesh {
  std::vector<std::array<double, 3>> points;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<FaceOrigin> origin;  ///< per triangle
  std::size_t paired_loops = 0, unpaired_loops = 0, filled_loops = 0;
  std::vector<std::uint8_t> smoothable;  ///< per point: near the seam and not on a fixed triangle
};

/// Pairs the border loops of `a` and `b` (greedily by mean distance) and zips each pair: from
/// the closest pair of vertices, along A's loop in its orientation and B's against it, always
/// advancing on the side whose next vertex is closer to the other side's current one. The
/// new triangles are oriented like A's and B's faces, so outward-oriented parts give one
/// outward-oriented mesh. Then smooths the vertices near the seam, except those of triangles
/// whose `fixed` flag is set (per triangle of a then of b; empty: none fixed).
/// Loops without a partner stay open, except those shorter than fill_perimeter, which are filled
/// (counted in filled_loops, not in unpaired_loops). O(sum over pairs of |loop A| |loop B| + smoothing).
StitchedMesh stitch(const ClippedPart& a, const ClippedPart& b, const StitchOptions& options,
                    const std::vector<std::uint8_t>& fixed = {});

/// `iterations` Laplacian passes over the `smoothable` points of `m`: each moves `weight` of
/// the way to the mean of its neighbours. O(iterations * triangles).
void smooth_seam(StitchedMesh& m, int iterations, double weight);

}  // namespace graft
