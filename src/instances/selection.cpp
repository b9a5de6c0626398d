// SPDX-License-Identifier: GPL-3.0-or-later
// Explicit instantiation of select_faces for graft::SurfaceMesh (pulls in the SDF segmentation).
#include <graft/core/selection_impl.h>

namespace graft {
template std::vector<std::size_t> select_faces<SurfaceMesh>(const SurfaceMesh&, const Selection&,
                                                            const SelectionOptions&, std::string_view);
}
