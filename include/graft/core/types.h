// SPDX-License-Identifier: GPL-3.0-or-later
// The default kernel and mesh type, for which graft::instances compiles every algorithm.
#pragma once

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

namespace graft {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;  ///< CGAL::Epick
using Point_3 = Kernel::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point_3>;  ///< the mesh type graft::instances is built for

}  // namespace graft
