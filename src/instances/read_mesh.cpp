// SPDX-License-Identifier: GPL-3.0-or-later
// Explicit instantiation of read_mesh for graft::SurfaceMesh.
#include <graft/io/read_mesh_impl.h>

namespace graft {
template ReadReport read_mesh<SurfaceMesh>(const std::filesystem::path&, SurfaceMesh&, const ReadOptions&);
template ReadReport read_mesh<SurfaceMesh>(std::istream&, const std::string&, SurfaceMesh&, const ReadOptions&,
                                           const std::string&);
template ReadReport read_mesh_from_memory<SurfaceMesh>(std::string_view, const std::string&, SurfaceMesh&,
                                                       const ReadOptions&, const std::string&);
}
