// SPDX-License-Identifier: GPL-3.0-or-later
// The generic driver on CGAL::Polyhedron_3, instantiated here from the *_impl.h headers as a
// user with another mesh type would.
#include <graft/composition/rasterize_impl.h>
#include <graft/core/mesh_report_impl.h>
#include <graft/core/selection_impl.h>
#include <graft/core/transform_mesh_impl.h>
#include <graft/io/read_mesh_impl.h>
#include <graft/registration/align_impl.h>

#include <CGAL/Polyhedron_3.h>
#include <CGAL/boost/graph/graph_traits_Polyhedron_3.h>
#include <CGAL/boost/graph/properties_Polyhedron_3.h>

#include "generic_tests.h"

using Polyhedron = CGAL::Polyhedron_3<graft::Kernel>;
INSTANTIATE_TYPED_TEST_SUITE_P(Polyhedron, Generic, ::testing::Types<Polyhedron>);
