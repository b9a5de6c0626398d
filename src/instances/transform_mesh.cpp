// SPDX-License-Identifier: GPL-3.0-or-later
// Explicit instantiation of the mesh transforms for graft::SurfaceMesh.
#include <graft/core/transform_mesh_impl.h>

namespace graft {
template void transform_mesh<SurfaceMesh>(SurfaceMesh&, const Transform&);
template SurfaceMesh transformed_copy<SurfaceMesh>(const SurfaceMesh&, const Transform&);
}  // namespace graft
