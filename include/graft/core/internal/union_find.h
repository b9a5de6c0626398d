// SPDX-License-Identifier: GPL-3.0-or-later
// Disjoint sets over 0..n-1 with path halving (internal).
#pragma once

#include <cstdint>
#include <numeric>
#include <vector>

namespace graft::internal {

struct UnionFind {
  std::vector<std::uint32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), std::uint32_t(0)); }
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) { parent[find(a)] = find(b); }
};

}  // namespace graft::internal
