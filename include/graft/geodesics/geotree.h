// SPDX-License-Identifier: GPL-3.0-or-later
// The GeoTree (SnapPaste §8): a hierarchy of surface patches that answers "which vertices lie
// within geodesic distance r of vertex v" in time that follows the size of the answer, and
// sums per-vertex data over such a neighbourhood from per-patch totals.
//
// Declarations; the definitions are in geotree_impl.h, compiled once into graft::instances.
#pragma once

#include <graft/core/error.h>
#include <graft/core/progress.h>
#include <graft/geodesics/mesh_graph.h>

#include <array>
#include <cstdint>
#include <vector>

namespace graft {

/// How a GeoTree is built.
struct GeoTreeOptions {
  /// Patches of the coarsest level (k). 0: min(64, vertices / leaf_size), at least 1.
  int top_patches = 0;
  /// Levels below the coarsest, each splitting every patch in four. -1: as many as bring the
  /// leaves nearest to leaf_size vertices. At most 12.
  int depth = -1;
  /// The leaf size aimed at when depth is -1.
  int leaf_size = 32;
  /// Distances kept per patch (m): to its m nearest patches of the same level, plus those it
  /// touches. Larger m: fewer, coarser levels are needed for a radius; more memory.
  int neighbours = 16;
  /// Feature sensitivity of the clustering: a step from a patch into a vertex whose normal
  /// differs from the patch's mean normal costs (1 + anisotropy * (1 - cos angle)) times its
  /// length, so patches stop at creases. 0 gives plain geodesic Voronoi patches.
  double anisotropy = 2.0;
  /// Lloyd iterations for the coarsest level and for each split.
  int lloyd_iterations = 4;
  ProgressCallback progress;  ///< stages "geotree clustering", "geotree distances"
};

/// Sums of points over a set of vertices: count, sum of points, sum of outer products
/// (xx, xy, xz, yy, yz, zz), each vertex weighted by `weight` (1 unless given).
struct PointMoments {
  double weight = 0;
  std::array<double, 3> sum{};
  std::array<double, 6> outer{};
  PointMoments& operator+=(const PointMoments& o) {
    weight += o.weight;
    for (int i = 0; i < 3; ++i) sum[i] += o.sum[i];
    for (int i = 0; i < 6; ++i) outer[i] += o.outer[i];
    return *this;
  }
  /// Weighted centroid (requires weight > 0).
  std::array<double, 3> centroid() const { return {sum[0] / weight, sum[1] / weight, sum[2] / weight}; }
};

/// The answer to a GeoTree query: patches of one level, and the vertices of the neighbourhood.
/// Reuse one object for many queries (it keeps its scratch arrays); one per thread.
struct GeoNeighbourhood {
  int level = 0;                       ///< the level the patches belong to
  std::vector<std::uint32_t> patches;  ///< patches whose centre is estimated within r, by index
  std::vector<double> distances;       ///< the estimated distance from v to each of their centres
  /// (level, patch) of the patches all of whose vertices are in the answer: of `level`, and of
  /// finer levels where a patch of `level` straddles r.
  std::vector<std::pair<int, std::uint32_t>> whole;
  std::vector<std::uint32_t> partial;   ///< the answer's vertices in leaves it only partly covers
  std::vector<std::uint32_t> vertices;  ///< the answer: the vertices of `whole`, then `partial`
  /// false: leave `vertices` empty (a caller that only sums over `whole` and `partial`, as
  /// GeoTree::sum does, then pays nothing per vertex of the whole patches).
  bool list_vertices = true;
  // Scratch, kept between queries: distances per level, reset sparsely.
  std::vector<std::vector<double>> scratch_dist;
  std::vector<std::vector<std::uint32_t>> scratch_touched;
  std::vector<std::pair<double, std::uint32_t>> scratch_heap;
  std::vector<char> scratch_flag;
};

/// A hierarchy of patches over a mesh's vertices, with geodesic distances between them.
///
/// Level 0 (coarsest): the mesh clustered into about k patches of similar size by Lloyd
/// iterations of multi-source Dijkstra under a normal-sensitive metric (the patches follow
/// creases), seeded by farthest-point sampling; the geodesic distances between all their
/// centres are kept (k x k). Every patch is split the same way into about four children, by
/// area (one to eight: a patch twice its level's mean area gets eight), its centre staying the
/// centre of its first child, down to the leaves. Each patch keeps the distances from its centre to
/// the centres of its m nearest patches of the same level and of the patches it touches.
/// Leaf distances come from Dijkstra on the mesh with unfolding updates (BoundedDijkstra:
/// within a few % of exact geodesics, where plain Dijkstra is 5-8% long); a coarser level's
/// from Dijkstra on the finer level's patch graph, whose arcs are those kept distances.
///
/// Vertices are numbered as in vertices(mesh) (the MeshGraph's numbering). Immutable once
/// built; queries are const and thread-safe (each thread with its own GeoNeighbourhood).
/// Deterministic: the same mesh and options give the same tree, with any number of threads.
class GeoTree {
 public:
  GeoTree() = default;
  /// Builds the tree. Throws Error(invalid_argument) for options out of range and what
  /// mesh_graph() throws for a bad mesh. Time O(n log n * (depth + iterations)) and memory
  /// O(n + patches * m) for n vertices (measured: benchmarks/bench_geodesics.cpp).
  GeoTree(MeshGraph graph, const GeoTreeOptions& options = {});

  /// The vertices within geodesic distance `r` of vertex `v`, as patches of one level and as
  /// vertices, written into `out`.
  ///
  /// The level is the finest whose patches near v cover r with at most about `max_patches` of
  /// them (SnapPaste's rule, "go up while r exceeds the m-th distance", with a patch budget in
  /// place of the m-th distance; they agree for max_patches = m). Distances to patch centres
  /// are found finest level first: from v's leaf and the leaves it lists (corrected for where
  /// v lies in its leaf), then level by level over the kept distances, each level starting
  /// from the centres the finer one reached. A patch all of whose vertices are within r by
  /// that estimate is taken whole; one that straddles r is replaced by its children, down to
  /// the leaves, where each vertex u is tested with d(v, c) + g . (u - c), g the distance's
  /// gradient fitted to the leaves around (near v: d(v, c) + |u - v| - |c - v|).
  /// A patch's extent is its Euclidean radius about its centre, so on a patch folded tighter
  /// than its size "whole" can take a vertex slightly beyond r.
  /// Accuracy, measured against exact geodesics (tests/test_geodesics.cpp, camel.off): recall
  /// and precision at least 95% from two leaf diameters on, about 92%/96% at one.
  /// Requires v < size() and r >= 0 (else Error(invalid_argument)); r = 0 gives nothing.
  /// Time O(P m log P + |answer|) for P patches visited, P about max_patches plus the
  /// straddling ones and their children; no work per vertex except listing the answer.
  void query(std::uint32_t v, double r, GeoNeighbourhood& out, int max_patches = 48) const;

  /// The sums of `per_vertex` over every patch of every level (indexed by patch_index()).
  /// O(n + patches).
  template <class T>
  std::vector<T> patch_sums(const std::vector<T>& per_vertex) const;
  /// The sum of `per_vertex` over the vertices of a query's answer, from `sums`
  /// (= patch_sums(per_vertex)) for whole patches and vertex by vertex for straddling ones.
  /// O(patches + straddling vertices).
  template <class T>
  T sum(const GeoNeighbourhood& nb, const std::vector<T>& per_vertex, const std::vector<T>& sums) const;

  /// Point moments (weights: `weights`, or 1 each when empty) of every vertex, for patch_sums().
  std::vector<PointMoments> vertex_moments(const std::vector<double>& weights = {}) const;

  std::size_t size() const { return graph_.size(); }
  const MeshGraph& graph() const { return graph_; }
  int levels() const { return static_cast<int>(levels_.size()); }
  std::size_t patch_count(int level) const { return levels_[level].centre.size(); }
  /// The vertices of a patch: vertex_order()[patch_begin .. patch_end).
  std::uint32_t patch_begin(int level, std::uint32_t p) const { return levels_[level].begin[p]; }
  std::uint32_t patch_end(int level, std::uint32_t p) const { return levels_[level].begin[p + 1]; }
  std::uint32_t patch_centre(int level, std::uint32_t p) const { return levels_[level].centre[p]; }
  std::uint32_t parent(int level, std::uint32_t p) const { return levels_[level].parent[p]; }
  /// The patch of `level` that holds vertex v.
  std::uint32_t patch_of(int level, std::uint32_t v) const;
  /// The vertices, ordered so that every patch of every level is one contiguous range.
  const std::vector<std::uint32_t>& vertex_order() const { return order_; }
  /// Index of (level, patch) into patch_sums()'s vector.
  std::size_t patch_index(int level, std::uint32_t p) const { return levels_[level].first_index + p; }
  /// The kept distances of a patch: (patch, distance) pairs, nearest first.
  std::vector<std::pair<std::uint32_t, double>> patch_neighbours(int level, std::uint32_t p) const;

 private:
  struct Level {
    std::vector<std::uint32_t> begin;   // patch p holds order_[begin[p], begin[p+1])
    std::vector<std::uint32_t> centre;  // its centre vertex
    std::vector<std::uint32_t> parent;  // its patch at the level above (none at level 0)
    std::vector<std::uint32_t> child0;  // its first child at the level below (its centre's)
    std::vector<double> radius;         // max Euclidean distance from the centre to its vertices
    double max_radius = 0;
    std::vector<std::uint32_t> adj_begin, adj;  // the patches each touches (CSR)
    std::vector<double> reach;                  // distance to its m-th nearest patch (inf: all listed)
    std::vector<std::uint32_t> list_begin;      // kept distances: arcs[list_begin[p], list_begin[p+1])
    std::vector<std::uint32_t> list_patch;
    std::vector<double> list_dist;
    std::size_t first_index = 0;
  };
  GeoTreeOptions options_;
  MeshGraph graph_;
  std::vector<Level> levels_;
  std::vector<std::uint32_t> order_;     // vertices, patch by patch
  std::vector<std::uint32_t> position_;  // each vertex's place in order_
  std::vector<std::uint32_t> leaf_of_;   // each vertex's leaf patch
  std::vector<double> top_matrix_;       // level 0: patch_count(0)^2 distances
  std::size_t total_patches_ = 0;
};

template <class T>
std::vector<T> GeoTree::patch_sums(const std::vector<T>& per_vertex) const {
  if (levels_.empty() || per_vertex.size() != size())
    throw Error(ErrorCategory::invalid_argument, "GeoTree::patch_sums: one value per vertex of a built tree");
  std::vector<T> sums(total_patches_, T());
  const int leaf = levels() - 1;
  for (std::uint32_t p = 0; p < patch_count(leaf); ++p) {
    T s = T();
    for (std::uint32_t i = patch_begin(leaf, p); i < patch_end(leaf, p); ++i) s += per_vertex[order_[i]];
    sums[patch_index(leaf, p)] = s;
  }
  for (int l = leaf - 1; l >= 0; --l)  // children are contiguous and in order: add them up
    for (std::uint32_t c = 0; c < patch_count(l + 1); ++c)
      sums[patch_index(l, parent(l + 1, c))] += sums[patch_index(l + 1, c)];
  return sums;
}

template <class T>
T GeoTree::sum(const GeoNeighbourhood& nb, const std::vector<T>& per_vertex, const std::vector<T>& sums) const {
  if (per_vertex.size() != size() || sums.size() != total_patches_)
    throw Error(ErrorCategory::invalid_argument, "GeoTree::sum: per_vertex and sums must come from this tree");
  T s = T();
  for (const auto& [l, p] : nb.whole) s += sums[patch_index(l, p)];
  for (auto v : nb.partial) s += per_vertex[v];
  return s;
}

}  // namespace graft
