// SPDX-License-Identifier: GPL-3.0-or-later
// Explicit instantiation of inspect_mesh for graft::SurfaceMesh.
#include <graft/core/mesh_report_impl.h>

namespace graft {
template MeshReport inspect_mesh<SurfaceMesh>(const SurfaceMesh&, const InspectOptions&);
}
