// SPDX-License-Identifier: GPL-3.0-or-later
// Stage 1 of composition: the joint rasterization of two surfaces in the transition volume.
#pragma once

#include <graft/composition/voxel_grid.h>
#include <graft/core/config.h>
#include <graft/core/types.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace graft {

/// Marks every voxel of `raster` that a face of `mesh` meets (closed voxels, exact
/// triangle-box overlap with CGAL's filtered predicates) with `surface_bit`, and those met by
/// a face listed in `keep` (indices in the order of faces(mesh), as from select_faces) also
/// with `keep_bit`. Bits already set stay set, so both models go into one raster.
///
/// Requires a triangle mesh with finite points and `raster.bits.size() == raster.grid.size()`;
/// throws Error(invalid_argument) for a keep index out of range or a raster of the wrong size.
/// Faces outside the grid are ignored. Parallel over faces with TBB; the result is the same
/// with any number of threads (bits are only ever or-ed in).
/// Complexity: O(F + the voxels in the faces' bounding boxes).
template <class FaceGraph>
void rasterize_surface(const FaceGraph& mesh, const std::vector<std::size_t>& keep, std::uint8_t surface_bit,
                       std::uint8_t keep_bit, VoxelRaster& raster);

#if GRAFT_EXTERN_TEMPLATES
extern template void rasterize_surface<SurfaceMesh>(const SurfaceMesh&, const std::vector<std::size_t>&, std::uint8_t,
                                                    std::uint8_t, VoxelRaster&);
#endif

}  // namespace graft
