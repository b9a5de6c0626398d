// SPDX-License-Identifier: GPL-3.0-or-later
// A minimum s-t cut of a small undirected graph with edge and terminal capacities, by Boost's
// Boykov-Kolmogorov max flow (internal). The graph is built once; its capacities can be set
// again and the cut made again on it (e.g. with other weights).
// The voxel min cut of composition (composition/min_cut_impl.h) runs the same Boost algorithm
// on an implicit grid graph instead, since a grid of millions of voxels cannot afford an
// adjacency list.
#pragma once

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/boykov_kolmogorov_max_flow.hpp>

#include <cstdint>
#include <utility>
#include <vector>

namespace graft {
namespace internal {

class GraphCut {
  using Traits = boost::adjacency_list_traits<boost::vecS, boost::vecS, boost::directedS>;
  struct EdgeProp {
    double capacity = 0, residual = 0;
    Traits::edge_descriptor reverse;
  };
  struct VertexProp {
    boost::default_color_type color = boost::white_color;
    double distance = 0;
    Traits::edge_descriptor predecessor;
  };
  using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::directedS, VertexProp, EdgeProp>;
  using Arc = Traits::edge_descriptor;

 public:
  /// `nodes` nodes, numbered from 0. Add the edges first, then set capacities and ties.
  explicit GraphCut(std::size_t nodes) : g_(nodes + 2), n_(nodes) {}
  /// An undirected edge between a and b (before any set_terminals); returns its id for
  /// set_capacity.
  std::size_t add_edge(std::size_t a, std::size_t b) {
    edges_.push_back(add(a, b));
    return edges_.size() - 1;
  }
  /// The capacity of edge e, both ways. >= 0.
  void set_capacity(std::size_t e, double c) { g_[edges_[e].first].capacity = g_[edges_[e].second].capacity = c; }
  /// Node i's ties: from the source, and to the sink. >= 0.
  void set_terminals(std::size_t i, double from_source, double to_sink) {
    if (terminal_.empty()) {  // every node's ties, after its edges (Boost's search order follows it)
      terminal_.reserve(n_);
      for (std::size_t j = 0; j < n_; ++j) terminal_.push_back({add(n_, j).first, add(j, n_ + 1).first});
    }
    g_[terminal_[i].first].capacity = from_source;
    g_[terminal_[i].second].capacity = to_sink;
  }
  /// The minimum cut's value (the max flow); source_side() then tells each node's side.
  /// Complexity: Boykov-Kolmogorov's, in practice near linear on graphs like a mesh band.
  double solve() {
    if (terminal_.empty() && n_ > 0) set_terminals(0, 0, 0);
    return boost::boykov_kolmogorov_max_flow(g_, get(&EdgeProp::capacity, g_), get(&EdgeProp::residual, g_),
                                             get(&EdgeProp::reverse, g_), get(&VertexProp::predecessor, g_),
                                             get(&VertexProp::color, g_), get(&VertexProp::distance, g_),
                                             get(boost::vertex_index, g_), n_, n_ + 1);
  }
  /// After solve(): node i is on the source's side (reached by the source's search tree).
  bool source_side(std::size_t i) const { return g_[i].color == boost::black_color; }

 private:
  std::pair<Arc, Arc> add(std::size_t a, std::size_t b) {
    const auto e = boost::add_edge(a, b, g_).first, r = boost::add_edge(b, a, g_).first;
    g_[e].reverse = r, g_[r].reverse = e;
    return {e, r};
  }
  Graph g_;
  std::size_t n_;
  std::vector<std::pair<Arc, Arc>> terminal_, edges_;
};

}  // namespace internal
}  // namespace graft
