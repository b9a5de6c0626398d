// SPDX-License-Identifier: GPL-3.0-or-later
// A static 3D kd-tree on flat arrays: nearest point queries for ICP correspondences.
#pragma once

#include <graft/core/internal/parallel.h>

#include <algorithm>
#include <array>
#include <cmath>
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
/// the search climbs the tree from the best listed point's leaf. Subtrees are pruned by the
/// bounding box of their points, which for samples of a surface is much smaller than the
/// node's cell.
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
    boxes_.clear();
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
      best.offer(hint, h);
      if (!reach_.empty()) {
        // Leaf positions: neighbours are close together in leaf_points_, and few cache lines.
        const std::uint32_t* list = &lists_[std::size_t(hint) * neighbours];
        for (int k = 0; k < neighbours && list[k] != none; ++k)
          best.offer(index_[list[k]], dist2(q, leaf_points_[list[k]]));
        if (h < reach_[hint]) {  // exact (see the class comment), within max_d2 or not at all
          d2 = best.d2;
          return best.index;
        }
      }
      climb(leaf_of_[best.index != none ? best.index : hint], q, best);
    } else if (!nodes_.empty()) {
      search(0, q, best);
    }
    d2 = best.d2;
    return best.index;
  }

  /// The k = min(neighbours, size()) points nearest to `q`, sorted by (distance, index):
  /// their indices into `index` and squared distances into `d2` (arrays of `neighbours`).
  /// Returns k. O(log n) expected.
  int k_nearest(const Point& q, std::uint32_t* index, double* d2) const {
    Knn knn;
    if (!nodes_.empty()) knn_search(0, q, none, knn);
    for (int k = 0; k < knn.size; ++k) index[k] = knn.index[k], d2[k] = knn.d2[k];
    return knn.size;
  }

  /// nearest() that also bounds the runner-up: `second` receives a lower bound on the distance
  /// (not squared) from q to every point other than the one returned: the second nearest's
  /// distance, or sqrt(max_d2) when no other point is that close. With the result `none`,
  /// no point is within sqrt(max_d2). Same complexity as nearest().
  std::uint32_t nearest_two(const Point& q, double max_d2, double& d2, double& second,
                            std::uint32_t hint = none) const {
    Best2 best{{none, max_d2}, {none, max_d2}};
    if (hint != none && hint < points_.size()) {
      best.offer(hint, dist2(q, points_[hint]));
      if (!reach_.empty()) {  // the hint's list first: a tight bound before the climb
        const std::uint32_t* list = &lists_[std::size_t(hint) * neighbours];
        for (int k = 0; k < neighbours && list[k] != none; ++k)
          best.offer(index_[list[k]], dist2(q, leaf_points_[list[k]]));
      }
      climb(leaf_of_[best.first.index != none ? best.first.index : hint], q, best);
    } else if (!nodes_.empty()) {
      search(0, q, best);
    }
    d2 = best.first.d2;
    second = std::sqrt(best.second.d2);
    return best.first.index;
  }

  /// The nearest point to `q` when a neighbour list proves it (see the class comment), with no
  /// distance limit; `none` when no list on the way can prove it (then ask nearest_two()).
  /// The walk starts at `hint` and moves to the nearest listed point while that is nearer to
  /// q, at most `max_steps` times, until the current point's list proves the answer.
  /// `d2` receives the squared distance to the answer and `second` a lower bound on the
  /// distance (not squared) from q to every other point. A caller that moves q by less than
  /// (second - sqrt(d2)) / 2 keeps the same nearest point without asking again.
  /// When it returns `none`, `reached` (if given) receives the nearest point the walk met: a
  /// better hint for nearest_two() than `hint`.
  /// Complexity: O(neighbours * steps). Requires a tree built with hint lists.
  std::uint32_t nearest_certified(const Point& q, std::uint32_t hint, double& d2, double& second, int max_steps = 8,
                                  std::uint32_t* reached = nullptr) const {
    if (reached) *reached = hint;
    if (reach_.empty() || hint >= points_.size()) return none;
    const double inf = std::numeric_limits<double>::infinity();
    std::uint32_t h = hint;
    double dh = dist2(q, points_[h]);
    for (int step = 0;; ++step) {
      Best2 best{{h, dh}, {none, inf}};
      const std::uint32_t* list = &lists_[std::size_t(h) * neighbours];
      for (int k = 0; k < neighbours && list[k] != none; ++k)
        best.offer(index_[list[k]], dist2(q, leaf_points_[list[k]]));
      if (dh < reach_[h]) {
        // Proven; unlisted points are at least r - |q - h| away.
        const double r = 2.0 * std::sqrt(reach_[h]);  // inf when the list holds every point
        d2 = best.first.d2;
        second = std::min(std::sqrt(best.second.d2), r - std::sqrt(dh));
        return best.first.index;
      }
      if (reached) *reached = best.first.index;
      if (best.first.index == h || step == max_steps) return none;
      h = best.first.index;
      dh = best.first.d2;
    }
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
  struct Best {  // the nearest so far; ties go to the smaller index
    std::uint32_t index;
    double d2;
    double bound() const { return d2; }
    void offer(std::uint32_t p, double d) {
      if (d < d2 || (d == d2 && p < index)) index = p, d2 = d;
    }
  };
  struct Best2 {  // the nearest two so far
    Best first, second;
    double bound() const { return second.d2; }
    void offer(std::uint32_t p, double d) {
      if (p == first.index) return;  // a climb may meet the hint again
      if (d < first.d2 || (d == first.d2 && p < first.index)) {
        second = first;
        first = {p, d};
      } else {
        second.offer(p, d);
      }
    }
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

  // True when the ball of squared radius r2 around q lies inside the cell (closed).
  static bool inside(const Point& q, double r2, const Cell& c) {
    if (!(r2 < std::numeric_limits<double>::infinity())) return false;
    for (int k = 0; k < 3; ++k) {
      const double a = q[k] - c.lo[k], b = c.hi[k] - q[k];
      if (a < 0 || b < 0 || a * a < r2 || b * b < r2) return false;
    }
    return true;
  }

  // Squared distance from q to the box (0 inside).
  static double box_dist2(const Point& q, const Cell& b) {
    double d = 0;
    for (int k = 0; k < 3; ++k) {
      const double e = std::max({b.lo[k] - q[k], q[k] - b.hi[k], 0.0});
      d += e * e;
    }
    return d;
  }

  static double dist2(const Point& a, const Point& b) {
    const double x = a[0] - b[0], y = a[1] - b[1], z = a[2] - b[2];
    return x * x + y * y + z * z;
  }

  void build_node(std::uint32_t begin, std::uint32_t end, std::uint32_t parent, const Cell& cell) {
    const std::uint32_t id = static_cast<std::uint32_t>(nodes_.size());
    nodes_.push_back({});
    cells_.push_back(cell);
    Point lo = points_[index_[begin]], hi = lo;
    for (std::uint32_t i = begin; i < end; ++i)
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], points_[index_[i]][k]);
        hi[k] = std::max(hi[k], points_[index_[i]][k]);
      }
    boxes_.push_back({lo, hi});
    if (end - begin <= 8) {
      nodes_[id] = {0.0, begin, end, parent, 3};
      for (std::uint32_t i = begin; i < end; ++i) leaf_of_[index_[i]] = id;
      return;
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

  template <class B>
  void search(std::uint32_t id, const Point& q, B& best) const {
    const Node& n = nodes_[id];
    if (n.axis == 3) {
      for (std::uint32_t i = n.right_or_begin; i < n.end; ++i) {
        const double d = dist2(q, leaf_points_[i]);  // contiguous: the points in leaf order
        if (d <= best.bound()) best.offer(index_[i], d);
      }
      return;
    }
    // The nearer child's points first; a child is skipped when the box around its points
    // (tighter than its cell: surface samples leave most of a cell empty) is too far.
    const double dl = box_dist2(q, boxes_[id + 1]), dr = box_dist2(q, boxes_[n.right_or_begin]);
    const bool left_first = dl <= dr;
    const std::uint32_t near = left_first ? id + 1 : n.right_or_begin;
    const std::uint32_t far = left_first ? n.right_or_begin : id + 1;
    if (std::min(dl, dr) <= best.bound()) search(near, q, best);
    if (std::max(dl, dr) <= best.bound()) search(far, q, best);
  }

  // Bottom-up from a leaf near q: successive queries of ICP are near their last answer, so the
  // ball around q usually fits in a small subtree and the rest is never visited.
  template <class B>
  void climb(std::uint32_t from, const Point& q, B& best) const {
    search(from, q, best);
    for (std::uint32_t node = nodes_[from].parent; node != none; from = node, node = nodes_[node].parent) {
      if (inside(q, best.bound(), cells_[from])) break;
      const bool came_from_left = (from == node + 1);
      const std::uint32_t other = came_from_left ? nodes_[node].right_or_begin : node + 1;
      if (box_dist2(q, boxes_[other]) <= best.bound()) search(other, q, best);
    }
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
  std::vector<Cell> cells_;             // each node's region of space
  std::vector<Cell> boxes_;             // the bounding box of each node's points
  std::vector<std::uint32_t> leaf_of_;  // the leaf holding each point
};

}  // namespace graft
