// SPDX-License-Identifier: GPL-3.0-or-later
// Soft-ICP snapping and merging for graft::SurfaceMesh (compiled here once).
#include <graft/snapping/snap_impl.h>
#include <graft/snapping/snap_pipeline_impl.h>
