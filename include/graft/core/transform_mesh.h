// SPDX-License-Identifier: GPL-3.0-or-later
// Applying a graft::Transform to a mesh.
//
// Declarations only; definitions in transform_mesh_impl.h (compiled for graft::SurfaceMesh in
// graft::instances).
#pragma once

#include <graft/core/transform.h>
#include <graft/core/config.h>
#include <graft/core/types.h>

namespace graft {

/// Moves every vertex of `mesh` by `t`, in place. When `t` reverses orientation (a mirror, a
/// negative scale) every face is reversed too, so outward normals stay outward and a closed
/// mesh keeps a positive volume. Connectivity, element order and element indices are kept, so
/// face selections stay valid.
///
/// Requires a FaceGraph with a writable vertex point map. Never throws (a Transform is always
/// finite and invertible). Complexity: O(V + F).
template <class FaceGraph>
void transform_mesh(FaceGraph& mesh, const Transform& t);

/// A moved copy of `mesh` (the input is untouched); see transform_mesh.
template <class FaceGraph>
FaceGraph transformed_copy(const FaceGraph& mesh, const Transform& t);

#if GRAFT_EXTERN_TEMPLATES
extern template void transform_mesh<SurfaceMesh>(SurfaceMesh&, const Transform&);
extern template SurfaceMesh transformed_copy<SurfaceMesh>(const SurfaceMesh&, const Transform&);
#endif

}  // namespace graft
