// SPDX-License-Identifier: GPL-3.0-or-later
// Stage 3 of composition: the transition surface, the voxel sides between voxels the cut
// labelled differently (the paper's Fig. 11 e).
#pragma once

#include <graft/composition/voxel_grid.h>
#include <graft/core/types.h>

#include <array>
#include <cstdint>
#include <vector>

namespace graft {

/// The transition surface as quads on the grid's corners; each quad is oriented with its
/// normal pointing from the voxel labelled 0 (model A) to the voxel labelled 1 (model B).
struct TransitionSurface {
  std::vector<std::array<double, 3>> points;        ///< grid corners used, in first-use order
  std::vector<std::array<std::uint32_t, 4>> quads;  ///< counter-clockwise seen from the B side
};

/// The voxel sides between differently labelled N6 neighbours, in voxel order (deterministic).
/// Requires labels.size() == grid.size(); throws Error(invalid_argument) otherwise.
/// O(voxels). Not necessarily connected, manifold or closed: it can end on the grid's sides.
TransitionSurface transition_surface(const VoxelGrid& grid, const std::vector<std::uint8_t>& labels);

/// The same surface as a triangle mesh (two triangles per quad; corners where the surface
/// is not manifold are duplicated, as CGAL's orient_polygon_soup does).
void transition_surface_mesh(const TransitionSurface& s, SurfaceMesh& out);

}  // namespace graft
