// SPDX-License-Identifier: GPL-3.0-or-later
// A mesh as a weighted vertex graph in flat arrays, and bounded Dijkstra on it: the ground
// the GeoTree is built on, and the baseline its queries are measured against.
#pragma once

#include <graft/core/internal/mesh_arrays.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

namespace graft {
namespace internal {

// The fast-marching update across a triangle ABC (sides ab, ac, bc) for C, given the distances
// da and db of A and B from a point source: the source sits where its distances to A and B are
// da and db, on the far side of AB, laid flat in ABC's plane; when the straight line from it
// to C crosses AB, that line's length. Infinity otherwise (then C is reached along edges).
inline double unfold_distance(double da, double db, double ab, double ac, double bc) {
  if (!(ab > 0)) return std::numeric_limits<double>::infinity();
  const double cx = (ac * ac - bc * bc + ab * ab) / (2 * ab);  // C at (cx, cy), cy > 0
  const double cy2 = ac * ac - cx * cx;
  const double sx = (da * da - db * db + ab * ab) / (2 * ab);  // the source at (sx, sy), sy < 0
  const double sy2 = da * da - sx * sx;
  if (!(cy2 > 0) || !(sy2 > 0)) return std::numeric_limits<double>::infinity();
  const double cy = std::sqrt(cy2), sy = -std::sqrt(sy2);
  const double x = sx + (cx - sx) * (-sy) / (cy - sy);  // where the line crosses AB
  if (x < 0 || x > ab) return std::numeric_limits<double>::infinity();
  return std::hypot(cx - sx, cy - sy);
}

}  // namespace internal

/// The vertices of a polygon mesh with their edges as a symmetric weighted graph (CSR).
///
/// Vertex i is the i-th vertex of vertices(mesh). The neighbours of i are
/// targets[offsets[i] .. offsets[i+1]), sorted by index, with the edge lengths beside them.
/// The triangles are kept too, for BoundedDijkstra's unfolding updates.
struct MeshGraph {
  std::vector<std::array<double, 3>> points;
  std::vector<std::array<double, 3>> normals;  ///< area-weighted, unit (zero for isolated vertices)
  std::vector<double> areas;                   ///< each face's area shared equally among its corners
  std::vector<std::uint32_t> offsets;          ///< size() + 1 entries
  std::vector<std::uint32_t> targets;
  std::vector<double> lengths;
  std::vector<std::array<std::uint32_t, 3>> triangles;  ///< the mesh's triangles (other polygons left out)
  std::vector<std::uint32_t> triangle_offsets;          ///< size() + 1: the triangles around each vertex,
  std::vector<std::uint32_t> vertex_triangles;          ///< vertex_triangles[triangle_offsets[i] ..)
  std::size_t size() const { return points.size(); }
};

/// Builds the graph of a mesh given as arrays (internal::to_arrays). Polygons add their
/// boundary edges.
/// Throws Error(invalid_mesh) for an empty mesh, a NaN or infinite coordinate, or a face with
/// an out-of-range vertex. O(n log n) for n vertices.
MeshGraph mesh_graph(const internal::Mesh_arrays& mesh);

/// The graph of a triangle mesh given as points and triangles (vertex ids into `points`), the
/// same as above without a polygon per face. Same contract.
MeshGraph mesh_graph(std::vector<std::array<double, 3>> points,
                     const std::vector<std::array<std::uint32_t, 3>>& triangles);

/// The graph of any CGAL FaceGraph (Surface_mesh, Polyhedron_3, ...), through its vertex
/// point map. Same contract as above.
template <class FaceGraph>
MeshGraph mesh_graph(const FaceGraph& mesh) {
  return mesh_graph(internal::to_arrays(mesh));
}

/// Single- or multi-source Dijkstra on a MeshGraph, bounded by a radius, with its arrays kept
/// between runs: a run costs O(k log k) for the k vertices it reaches, not O(n).
/// Ties are settled by vertex index, so the order of visits is deterministic.
///
/// With `unfold`, a vertex is also reached across each triangle whose two other corners are
/// settled: the two corners' distances place a virtual point source in the triangle's plane,
/// and when the straight line from it to the vertex crosses the opposite edge that line's
/// length is a candidate (a fast-marching update, exact for a point source on a planar
/// region). Distances then follow the surface instead of its edges: a mean error of 0.6-0.95%
/// against exact geodesics on camel and cow, where plain Dijkstra is 5-8% long. About 3x the
/// work.
class BoundedDijkstra {
 public:
  static constexpr double infinity = std::numeric_limits<double>::infinity();

  explicit BoundedDijkstra(const MeshGraph& graph, bool unfold = false);

  /// Settles every vertex within `radius` of the sources (pairs of vertex and starting
  /// distance), in order of distance; `visit(v, d)` is called once per settled vertex and
  /// may return false to stop the run early. Returns the number of vertices settled.
  /// Afterwards distance(v) is the distance of every settled vertex (infinity for others,
  /// until the next run). Throws Error(invalid_argument) for a source out of range.
  std::size_t run(const std::vector<std::pair<std::uint32_t, double>>& sources, double radius,
                  const std::function<bool(std::uint32_t, double)>& visit = {});

  double distance(std::uint32_t v) const { return settled_[v] ? dist_[v] : infinity; }
  /// The vertices the last run settled, in the order it settled them.
  const std::vector<std::uint32_t>& settled() const { return order_; }

 private:
  void offer(std::uint32_t w, double nd, double radius);

  const MeshGraph* graph_;
  bool unfold_ = false;
  std::vector<double> dist_;
  std::vector<char> settled_;
  std::vector<std::uint32_t> touched_, order_;
  std::vector<std::pair<double, std::uint32_t>> heap_;
};

}  // namespace graft
