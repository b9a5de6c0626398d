// SPDX-License-Identifier: GPL-3.0-or-later
// Stroke-based cutting for graft::SurfaceMesh (compiled here once).
#include <graft/cutting/stroke_cut_impl.h>
