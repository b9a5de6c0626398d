// SPDX-License-Identifier: GPL-3.0-or-later
// Stage 4 of composition: clipping a model at the transition surface (the paper's §4.4).
#pragma once

#include <graft/composition/voxel_grid.h>
#include <graft/core/types.h>

#include <array>
#include <cstdint>
#include <vector>

namespace graft {

/// A clipped model as an indexed triangle set: what of the model lies in its own voxels.
struct ClippedPart {
  std::vector<std::array<double, 3>> points;
  std::vector<std::array<std::uint32_t, 3>> triangles;  ///< oriented as the model's faces
  std::vector<std::size_t> face_origin;                 ///< per triangle: the model's face it came from
  std::vector<std::uint8_t> on_cut;                     ///< per point: 1 for a new vertex on the transition surface
};

/// The voxel label of a point; points outside the grid take the label of the nearest voxel.
std::uint8_t label_at(const VoxelGrid& grid, const std::vector<std::uint8_t>& labels, const std::array<double, 3>& p);

/// Clips the triangle mesh `mesh` to the voxels labelled `ours`.
///
/// A vertex is inside when its voxel is labelled `ours`. Faces without an inside vertex go;
/// faces with only inside vertices stay; a border face is cut along each edge from an inside
/// to an outside vertex by walking the voxels the edge passes through (3D DDA) up to the
/// first voxel of another label, the new vertex being where the edge crosses that voxel's
/// side. An edge shared by two faces gets one new vertex, so the result is manifold with its
/// border on the transition surface when the mesh is manifold. A face with one inside vertex
/// becomes a triangle, one with two a quad split along its shorter diagonal.
/// Faces that cross the transition surface more than once within one edge are clipped right
/// only after refinement (compose() first splits edges longer than a voxel near the cut).
/// Requires labels.size() == grid.size() (Error(invalid_argument) otherwise). O(F + the voxels
/// the border edges pass through). Deterministic.
/// `seam_zone` (optional, one byte per voxel): where the two surfaces are close (compose()
/// passes intersection_voxels()). A patch of the mesh outside `ours` that lies
/// wholly in the seam zone is kept instead of cut out: the cut can weave through the zone
/// between the surfaces at almost no cost, and cutting such a patch out would leave a hole
/// that the other model does not fill.
ClippedPart clip_to_label(const SurfaceMesh& mesh, const VoxelGrid& grid, const std::vector<std::uint8_t>& labels,
                          std::uint8_t ours, const std::vector<std::uint8_t>* seam_zone = nullptr);

/// One byte per voxel, 1 where both surfaces meet the voxel: a seam zone for clip_to_label.
std::vector<std::uint8_t> intersection_voxels(const VoxelRaster& raster);

}  // namespace graft
