// SPDX-License-Identifier: GPL-3.0-or-later
// The generic driver on graft::SurfaceMesh, through the compiled instantiations.
#include "generic_tests.h"

INSTANTIATE_TYPED_TEST_SUITE_P(SurfaceMesh, Generic, ::testing::Types<graft::SurfaceMesh>);
