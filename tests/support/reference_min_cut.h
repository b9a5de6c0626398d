// SPDX-License-Identifier: GPL-3.0-or-later
// The textbook min cut of a voxel raster: a boost::adjacency_list built the way Boost's
// examples build one (interior capacity / residual / reverse-edge properties, each undirected
// edge as two arcs added with add_edge), eq. 1-2 weights in double, boykov_kolmogorov_max_flow.
// The reference for tests (is graft's cut as cheap?) and the baseline of the MinCut benchmark.
#pragma once

#include <graft/composition/min_cut.h>

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/boykov_kolmogorov_max_flow.hpp>

#include <limits>
#include <vector>

namespace graft::test {

struct ReferenceCut {
  double flow = 0, cost = 0;
  std::vector<std::uint8_t> labels;  // 0 source side, 1 sink side
  double bytes_per_voxel = 0;
};

inline ReferenceCut reference_min_cut(const VoxelRaster& r) {
  using Traits = boost::adjacency_list_traits<boost::vecS, boost::vecS, boost::directedS>;
  using Graph = boost::adjacency_list<
      boost::vecS, boost::vecS, boost::directedS,
      boost::property<
          boost::vertex_index_t, long,
          boost::property<boost::vertex_color_t, boost::default_color_type,
                          boost::property<boost::vertex_distance_t, long,
                                          boost::property<boost::vertex_predecessor_t, Traits::edge_descriptor>>>>,
      boost::property<boost::edge_capacity_t, double,
                      boost::property<boost::edge_residual_capacity_t, double,
                                      boost::property<boost::edge_reverse_t, Traits::edge_descriptor>>>>;
  const std::size_t n = r.grid.size();
  std::size_t k = 0;
  for (auto b : r.bits) k += voxel_kind(b) == VoxelKind::intersection;
  const KindDistances kd = eq2_distances(n, k);
  auto dist = [&](std::size_t v) {
    switch (voxel_kind(r.bits[v])) {
      case VoxelKind::empty:
        return kd.empty;
      case VoxelKind::boundary:
        return kd.boundary;
      default:
        return kd.intersection;
    }
  };
  Graph g(n + 2);
  auto cap = get(boost::edge_capacity, g);
  auto rev = get(boost::edge_reverse, g);
  auto add = [&](std::size_t u, std::size_t v, double c_uv, double c_vu) {
    auto e = boost::add_edge(u, v, g).first, f = boost::add_edge(v, u, g).first;
    cap[e] = c_uv, cap[f] = c_vu, rev[e] = f, rev[f] = e;
  };
  const double inf = std::numeric_limits<double>::infinity();
  const std::size_t s = n, t = n + 1;
  const auto& d = r.grid.dims;
  for (std::uint32_t z = 0; z < d[2]; ++z)
    for (std::uint32_t y = 0; y < d[1]; ++y)
      for (std::uint32_t x = 0; x < d[0]; ++x) {
        const std::size_t v = r.grid.index(x, y, z);
        if (r.bits[v] & voxel_keep_a) add(s, v, inf, 0);
        if (r.bits[v] & voxel_keep_b) add(v, t, inf, 0);
        const std::size_t nb[3] = {x + 1 < d[0] ? r.grid.index(x + 1, y, z) : v,
                                   y + 1 < d[1] ? r.grid.index(x, y + 1, z) : v,
                                   z + 1 < d[2] ? r.grid.index(x, y, z + 1) : v};
        for (std::size_t q : nb)
          if (q != v) {
            const double c = std::min(dist(v), dist(q));
            add(v, q, c, c);
          }
      }
  ReferenceCut out;
  out.flow = boost::boykov_kolmogorov_max_flow(g, s, t);
  auto color = get(boost::vertex_color, g);
  out.labels.resize(n);
  for (std::size_t v = 0; v < n; ++v) out.labels[v] = color[v] == boost::black_color ? 0 : 1;
  for (std::uint32_t z = 0; z < d[2]; ++z)
    for (std::uint32_t y = 0; y < d[1]; ++y)
      for (std::uint32_t x = 0; x < d[0]; ++x) {
        const std::size_t v = r.grid.index(x, y, z);
        const std::size_t nb[3] = {x + 1 < d[0] ? r.grid.index(x + 1, y, z) : v,
                                   y + 1 < d[1] ? r.grid.index(x, y + 1, z) : v,
                                   z + 1 < d[2] ? r.grid.index(x, y, z + 1) : v};
        for (std::size_t q : nb)
          if (q != v && out.labels[v] != out.labels[q]) out.cost += std::min(dist(v), dist(q));
      }
  // vecS out-edge lists: per arc the stored edge (target + property block) in a vector.
  const double arcs = static_cast<double>(boost::num_edges(g));
  out.bytes_per_voxel =
      (arcs * (sizeof(std::size_t) + sizeof(double) * 2 + sizeof(Traits::edge_descriptor) + sizeof(void*)) +
       static_cast<double>(n + 2) * (sizeof(long) * 2 + sizeof(boost::default_color_type) +
                                     sizeof(Traits::edge_descriptor) + 3 * sizeof(void*))) /
      static_cast<double>(n);
  return out;
}

}  // namespace graft::test
