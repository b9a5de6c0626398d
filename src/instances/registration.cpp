// SPDX-License-Identifier: GPL-3.0-or-later
// ICP and PCA (non-template, compiled here once) and the alignment of graft::SurfaceMesh parts.
#include <graft/registration/icp_impl.h>
#include <graft/registration/align_impl.h>

namespace graft {
template PointCloud part_cloud<SurfaceMesh>(const SurfaceMesh&, const std::vector<std::size_t>&);
template AlignResult align_parts<SurfaceMesh>(const SurfaceMesh&, const std::vector<std::size_t>&, const SurfaceMesh&,
                                              const std::vector<std::size_t>&, const AlignOptions&);
template IcpResult icp_meshes<SurfaceMesh>(const SurfaceMesh&, const SurfaceMesh&, const Transform&, const IcpOptions&);
}  // namespace graft
