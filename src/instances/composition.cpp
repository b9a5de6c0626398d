// SPDX-License-Identifier: GPL-3.0-or-later
// Composition stages: the min cut (non-template, compiled here once) and the stages on
// graft::SurfaceMesh.
#include <graft/composition/clip_impl.h>
#include <graft/composition/compose_impl.h>
#include <graft/composition/min_cut_impl.h>
#include <graft/composition/stitch_impl.h>
#include <graft/composition/rasterize_impl.h>
#include <graft/composition/seam_impl.h>
#include <graft/composition/transition_surface_impl.h>

namespace graft {
template void rasterize_surface<SurfaceMesh>(const SurfaceMesh&, const std::vector<std::size_t>&, std::uint8_t,
                                             std::uint8_t, VoxelRaster&);
}  // namespace graft
