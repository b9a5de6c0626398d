// SPDX-License-Identifier: GPL-3.0-or-later
// The mesh graph, bounded Dijkstra and the GeoTree (non-template, compiled here once).
#include <graft/geodesics/geotree_impl.h>
#include <graft/geodesics/mesh_graph_impl.h>
