// SPDX-License-Identifier: GPL-3.0-or-later
// A static 3D kd-tree on flat arrays: nearest point queries for ICP correspondences.
#pragma once

#include <graft/core/internal/parallel.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <numeric>
#include <vector>

namespace graft {

/// Nearest-neighbour search over a fixed set of 3D points.
///
/// Built once in O(n log n) (median splits, leaves of up to 8 points); queries are exact,
/// read-only and safe to run from many threads. Ties are broken by the smaller point index, so
/// results are deterministic.
///
/// Hinted queries (ICP asks again near its previous answer) use each point's `neighbours`
/// nearest other points, found at build time: if q is closer to the hint h than half the
/// distance r from h to its farthest listed neighbour, every unlisted point p is farther from q
/// than r/2 (|q-p| >= |p-h| - |q-h| >= r - |q-h|), so the nearest of h and its list is exact.
/// That answers a converging ICP's queries with ~neighbours+1 distance evaluations; otherwise
/// the search climbs the tree from the best listed point's leaf.
class KdTree {
 public:
  using Point = std::array<double, 3>;
  static constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
  static constexpr int neighbours = 8;

  KdTree() = default;
  explicit KdTree(const std::vector<Point>& points, bool hint_lists = true) { build(points, hint_lists); }

  /// (Re)builds the tree over `points` (copied). At most 2^32 - 2 points. `hint_lists` also
  /// finds each point's nearest others (one k-nearest query per point, in parallel, about as
  /// long as the build): worth it for a tree queried many times with hints, as by ICP.
  void build(const std::vector<Point>& points, bool hint_lists = true) {
    points_ = points;
    const std::uint32_t n = static_cast<std::uint32_t>(points.size());
    index_.resize(n);
    std::iota(index_.begin(), index_.end(), 0u);
    nodes_.clear();
    cells_.clear();
    leaf_of_.assign(n, 0);
    const double inf = std::numeric_limits<double>::infinity();
    if (n > 0) build_node(0, n, none, Cell{{-inf, -inf, -inf}, {inf, inf, inf}});
    leaf_points_.resize(n);
    position_.resize(n);
    for (std::uint32_t i = 0; i < n; ++i) leaf_points_[i] = points_[index_[i]], position_[index_[i]] = i;
    lists_.clear();
    reach_.clear();
    if (!hint_lists) return;
    lists_.assign(std::size_t(n) * neighbours, none);
    reach_.assign(n, 0.0);
    internal::for_blocks(n, 512, [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) {
        Knn knn;
        knn_search(0, points_[i], static_cast<std::uint32_t>(i), knn);
        for (int k = 0; k < knn.size; ++k) lists_[i * neighbours + k] = position_[knn.index[k]];
        // With fewer than `neighbours` other points the list holds them all: always exact.
        reach_[i] = knn.size < neighbours ? inf : 0.25 * knn.d2[neighbours - 1];  // (r/2)^2
      }
    });
  }

  std::size_t size() const { return points_.size(); }
  /// The point indices in the order the leaves hold them (spatially coherent): a caller that
  /// renumbers its points in this order and rebuilds gets the fastest queries.
  const std::vector<std::uint32_t>& leaf_order() const { return index_; }
  const Point& point(std::uint32_t i) const { return points_[i]; }

  /// The index of the point nearest to `q` among those closer than sqrt(max_d2), or `none`.
  /// `d2` receives its squared distance. `hint`, when not `none`, is a point likely to be
  /// near (the previous match in ICP): it only speeds the search up, never changes the result.
  /// Complexity: O(log n) expected for well-spread points; O(1) when q is near the hint.
  std::uint32_t nearest(const Point& q, double max_d2, double& d2, std::uint32_t hint = none) const {
    Best best{none, max_d2};
    if (hint != none && hint < points_.size()) {
      const double h = dist2(q, points_[hint]);
      offer(best, hint, h);
      if (!reach_.empty()) {
        // Leaf positions: neighbours are close together in leaf_points_, and few cache lines.
        const std::uint32_t* list = &lists_[std::size_t(hint) * neighbours];
        for (int k = 0; k < neighbours && list[k] != none; ++k) {
          const double d = dist2(q, leaf_points_[list[k]]);
          if (d <= best.d2) offer(best, index_[list[k]], d);
        }
        if (h < reach_[hint]) {  // exact (see the class comment), within max_d2 or not at all
          d2 = best.d2;
          return best.index;
        }
      }
      // Bottom-up from a leaf near q: successive queries of ICP are near their last answer,
      // so the ball around q usually fits in a small subtree and the rest is never visited.
      std::uint32_t from = leaf_of_[best.index != none ? best.index : hint];
      search(from, q, best);
      for (std::uint32_t node = nodes_[from].parent; node != none; from = node, node = nodes_[node].parent) {
        if (inside(q, best.d2, cells_[from])) break;
        const bool came_from_left = (from == node + 1);
        const std::uint32_t other = came_from_left ? nodes_[node].right_or_begin : node + 1;
        const double diff = q[nodes_[node].axis] - nodes_[node].split;
        const double gap = came_from_left ? std::max(0.0, -diff) : std::max(0.0, diff);  // to other's side
        if (gap * gap <= best.d2) search(other, q, best);
      }
      d2 = best.d2;
      return best.index;
    }
    if (!nodes_.empty()) search(0, q, best);
    d2 = best.d2;
    return best.index;
  }

 private:
  struct Node {
    // Inner node: split on axis `axis` at `split`, children left = this + 1, right = `right`.
    // Leaf (axis == 3): the points index_[begin, end).
    double split;
    std::uint32_t right_or_begin, end;
    std::uint32_t parent;
    std::uint8_t axis;
  };
  struct Cell {  // the region of space a node stands for (bounded by its ancestors' splits)
    Point lo, hi;
  };
  struct Best {
    std::uint32_t index;
    double d2;
  };
  struct Knn {  // the k nearest so far, sorted by (d2, index)
    std::uint32_t index[neighbours];
    double d2[neighbours];
    int size = 0;
    double bound() const { return size < neighbours ? std::numeric_limits<double>::infinity() : d2[size - 1]; }
    void offer(std::uint32_t p, double d) {
      if (size == neighbours && !(d < d2[size - 1] || (d == d2[size - 1] && p < index[size - 1]))) return;
      int k = size < neighbours ? size++ : size - 1;
      for (; k > 0 && (d < d2[k - 1] || (d == d2[k - 1] && p < index[k - 1])); --k)
        index[k] = index[k - 1], d2[k] = d2[k - 1];
      index[k] = p, d2[k] = d;
    }
  };

  static void offer(Best& best, std::uint32_t p, double d) {
    if (d < best.d2 || (d == best.d2 && p < best.index)) best = {p, d};
  }

  // True when the ball of squared radius r2 around q lies inside the cell (closed).
  static bool inside(const Point& q, double r2, const Cell& c) {
    if (!(r2 < std::numeric_limits<double>::infinity())) return false;
    for (int k = 0; k < 3; ++k) {
      const double a = q[k] - c.lo[k], b = c.hi[k] - q[k];
      if (a < 0 || b < 0 || a * a < r2 || b * b < r2) return false;
    }
    return true;
  }

  static double dist2(const Point& a, const Point& b) {
    const double x = a[0] - b[0], y = a[1] - b[1], z = a[2] - b[2];
    return x * x + y * y + z * z;
  }

  void build_node(std::uint32_t begin, std::uint32_t end, std::uint32_t parent, const Cell& cell) {
    const std::uint32_t id = static_cast<std::uint32_t>(nodes_.size());
    nodes_.push_back({});
    cells_.push_back(cell);
    if (end - begin <= 8) {
      nodes_[id] = {0.0, begin, end, parent, 3};
      for (std::uint32_t i = begin; i < end; ++i) leaf_of_[index_[i]] = id;
      return;
    }
    Point lo = points_[index_[begin]], hi = lo;
    for (std::uint32_t i = begin; i < end; ++i)
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], points_[index_[i]][k]);
        hi[k] = std::max(hi[k], points_[index_[i]][k]);
      }
    std::uint8_t axis = 0;
    for (std::uint8_t k = 1; k < 3; ++k)
      if (hi[k] - lo[k] > hi[axis] - lo[axis]) axis = k;
    const std::uint32_t mid = begin + (end - begin) / 2;
    std::nth_element(index_.begin() + begin, index_.begin() + mid, index_.begin() + end,
                     [&](std::uint32_t a, std::uint32_t b) {
                       const double pa = points_[a][axis], pb = points_[b][axis];
                       return pa != pb ? pa < pb : a < b;
                     });
    const double split = points_[index_[mid]][axis];
    Cell left_cell = cell, right_cell = cell;
    left_cell.hi[axis] = split;
    right_cell.lo[axis] = split;
    build_node(begin, mid, id, left_cell);
    const std::uint32_t right = static_cast<std::uint32_t>(nodes_.size());
    build_node(mid, end, id, right_cell);
    nodes_[id] = {split, right, 0, parent, axis};
  }

  void search(std::uint32_t id, const Point& q, Best& best) const {
    const Node& n = nodes_[id];
    if (n.axis == 3) {
      for (std::uint32_t i = n.right_or_begin; i < n.end; ++i) {
        const double d = dist2(q, leaf_points_[i]);  // contiguous: the points in leaf order
        if (d <= best.d2) offer(best, index_[i], d);
      }
      return;
    }
    const double diff = q[n.axis] - n.split;
    const std::uint32_t near = diff < 0 ? id + 1 : n.right_or_begin;
    const std::uint32_t far = diff < 0 ? n.right_or_begin : id + 1;
    search(near, q, best);
    if (diff * diff <= best.d2) search(far, q, best);
  }

  // The `neighbours` nearest points other than `self` (used once per point while building).
  void knn_search(std::uint32_t id, const Point& q, std::uint32_t self, Knn& knn) const {
    const Node& n = nodes_[id];
    if (n.axis == 3) {
      for (std::uint32_t i = n.right_or_begin; i < n.end; ++i)
        if (index_[i] != self) knn.offer(index_[i], dist2(q, leaf_points_[i]));
      return;
    }
    const double diff = q[n.axis] - n.split;
    const std::uint32_t near = diff < 0 ? id + 1 : n.right_or_begin;
    const std::uint32_t far = diff < 0 ? n.right_or_begin : id + 1;
    knn_search(near, q, self, knn);
    if (diff * diff <= knn.bound()) knn_search(far, q, self, knn);
  }

  std::vector<Point> points_;       // as given
  std::vector<Point> leaf_points_;  // in leaf order
  std::vector<std::uint32_t> index_;
  std::vector<std::uint32_t> position_;  // each point's place in leaf order
  std::vector<std::uint32_t> lists_;     // leaf positions of each point's nearest others (or none)
  std::vector<double> reach_;            // squared half distance to the farthest of them
  std::vector<Node> nodes_;
  std::vector<Cell> cells_;
  std::vector<std::uint32_t> leaf_of_;  // the leaf holding each point
};

}  // namespace graft
