// SPDX-License-Identifier: GPL-3.0-or-later
// Explicit instantiation of read_mesh for graft::SurfaceMesh.
#include <graft/io/read_mesh_impl.h>

namespace graft {
template ReadReport read_mesh<SurfaceMesh>(const std::filesystem::path&, SurfaceMesh&, const ReadOptions&);
}
