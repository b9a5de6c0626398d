// SPDX-License-Identifier: GPL-3.0-or-later
// Soft-ICP snapping and merging (definitions; compiled once into graft::instances).
#pragma once

#include <graft/composition/stitch.h>
#include <graft/core/error.h>
#include <graft/core/internal/parallel.h>
#include <graft/core/internal/soup_mesh.h>
#include <graft/core/internal/timing.h>
#include <graft/core/mesh_report.h>
#include <graft/geodesics/geotree.h>
#include <graft/geodesics/mesh_graph.h>
#include <graft/registration/kd_tree.h>
#include <graft/snapping/snap.h>

#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <queue>
#include <unordered_map>

namespace graft {
namespace internal {
namespace snapping {

using V3 = std::array<double, 3>;
constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
constexpr double inf = std::numeric_limits<double>::infinity();
constexpr double pi = 3.14159265358979323846;

inline V3 sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline V3 cross(const V3& a, const V3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double norm(const V3& a) { return std::sqrt(dot(a, a)); }
inline double dist(const V3& a, const V3& b) { return norm(sub(a, b)); }

// x -> A x + b.
struct Affine {
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  V3 operator()(const V3& x) const {
    const Eigen::Vector3d y = A * Eigen::Vector3d(x[0], x[1], x[2]) + b;
    return {y[0], y[1], y[2]};
  }
  Affine then(const Affine& next) const {  // next after this
    Affine r;
    r.A = next.A * A;
    r.b = next.A * b + next.b;
    return r;
  }
};

// A part as flat arrays: vertices numbered in the order of vertices(mesh).
struct Part {
  std::vector<V3> rest, pos;
  std::vector<std::array<std::uint32_t, 3>> tris;
  std::vector<std::uint32_t> vt_off, vt;  // vertex -> triangles
  std::vector<std::vector<std::uint32_t>> loops;
  std::vector<V3> loop_centre;
  std::vector<double> loop_radius;
  std::vector<char> on_border;
  double mean_edge = 0;
  std::size_t size() const { return rest.size(); }
};

inline Part make_part(const SurfaceMesh& m) {
  Part p;
  std::vector<std::uint32_t> number(m.num_vertices() + m.number_of_removed_vertices(), none);
  double len = 0;
  std::size_t edges = 0;
  p.rest.reserve(m.number_of_vertices());
  for (auto v : m.vertices()) {
    number[v.idx()] = static_cast<std::uint32_t>(p.rest.size());
    const auto& q = m.point(v);
    p.rest.push_back({q.x(), q.y(), q.z()});
  }
  p.pos = p.rest;
  const std::size_t n = p.rest.size();
  p.tris.reserve(m.number_of_faces());
  for (auto f : m.faces()) {
    const auto h0 = m.halfedge(f), h1 = m.next(h0), h2 = m.next(h1);
    if (m.next(h2) != h0)
      throw Error(ErrorCategory::invalid_mesh, "snap: a face is not a triangle",
                  "triangulate the part first (graft reads polygon files as triangles)");
    const std::array<std::uint32_t, 3> t{number[m.target(h0).idx()], number[m.target(h1).idx()],
                                         number[m.target(h2).idx()]};  // as vertices_around_face
    p.tris.push_back(t);
    len += dist(p.rest[t[0]], p.rest[t[1]]) + dist(p.rest[t[1]], p.rest[t[2]]) + dist(p.rest[t[2]], p.rest[t[0]]);
    edges += 3;
  }
  p.mean_edge = edges ? len / static_cast<double>(edges) : 0;
  p.vt_off.assign(n + 1, 0);
  for (const auto& t : p.tris)
    for (auto v : t) ++p.vt_off[v + 1];
  for (std::size_t i = 0; i < n; ++i) p.vt_off[i + 1] += p.vt_off[i];
  p.vt.resize(p.vt_off[n]);
  std::vector<std::uint32_t> fill(p.vt_off.begin(), p.vt_off.end() - 1);
  for (std::uint32_t t = 0; t < p.tris.size(); ++t)
    for (auto v : p.tris[t]) p.vt[fill[v]++] = t;
  // Border loops, each starting at its smallest vertex, ordered by it.
  p.on_border.assign(n, 0);
  std::vector<char> seen(m.num_halfedges() + m.number_of_removed_halfedges(), 0);
  for (auto h : m.halfedges()) {
    if (!m.is_border(h) || seen[h.idx()]) continue;
    std::vector<std::uint32_t> loop;
    for (auto x = h; !seen[x.idx()]; x = m.next(x)) {
      seen[x.idx()] = 1;
      loop.push_back(number[m.source(x).idx()]);
    }
    std::rotate(loop.begin(), std::min_element(loop.begin(), loop.end()), loop.end());
    for (auto v : loop) p.on_border[v] = 1;
    p.loops.push_back(std::move(loop));
  }
  std::sort(p.loops.begin(), p.loops.end(), [](const auto& a, const auto& b) { return a[0] < b[0]; });
  for (const auto& loop : p.loops) {
    V3 c{0, 0, 0};
    for (auto v : loop)
      for (int k = 0; k < 3; ++k) c[k] += p.rest[v][k];
    for (int k = 0; k < 3; ++k) c[k] /= static_cast<double>(loop.size());
    double r = 0;
    for (auto v : loop) r += dist(p.rest[v], c);
    p.loop_centre.push_back(c);
    p.loop_radius.push_back(r / static_cast<double>(loop.size()));
  }
  return p;
}

// Mean distance from the vertices of loop x (of part p) to the nearest vertex of loop y (of q),
// on at most 256 vertices of each.
inline double loop_to_loop(const Part& p, const std::vector<std::uint32_t>& x, const Part& q,
                           const std::vector<std::uint32_t>& y) {
  const std::size_t sx = std::max<std::size_t>(1, x.size() / 256), sy = std::max<std::size_t>(1, y.size() / 256);
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < x.size(); i += sx, ++count) {
    double best = inf;
    for (std::size_t j = 0; j < y.size(); j += sy) best = std::min(best, dist(p.pos[x[i]], q.pos[y[j]]));
    sum += best;
  }
  return sum / static_cast<double>(count);
}

// Multi-source Dijkstra over a part's edges (plain lengths), bounded: the vertices reached, in
// order, with their distances and the label of the source they came from.
struct Growth {
  std::vector<std::uint32_t> order;
  std::vector<double> dist;  // per part vertex (inf: not reached)
  std::vector<int> label;
};

inline void grow(const Part& p, const std::vector<std::pair<std::uint32_t, int>>& sources, double bound, Growth& g) {
  g.order.clear();
  g.dist.assign(p.size(), inf);
  g.label.assign(p.size(), -1);
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  for (const auto& [v, l] : sources)
    if (g.dist[v] > 0) g.dist[v] = 0, g.label[v] = l, heap.push({0.0, v});
  std::vector<char> done(p.size(), 0);
  while (!heap.empty()) {
    const auto [d, v] = heap.top();
    heap.pop();
    if (done[v] || d > g.dist[v]) continue;
    done[v] = 1;
    g.order.push_back(v);
    for (std::uint32_t i = p.vt_off[v]; i < p.vt_off[v + 1]; ++i)
      for (auto w : p.tris[p.vt[i]]) {
        if (w == v || done[w]) continue;
        const double nd = d + dist(p.rest[v], p.rest[w]);
        if (nd <= bound && (nd < g.dist[w] || (nd == g.dist[w] && g.label[v] < g.label[w]))) {
          g.dist[w] = nd, g.label[w] = g.label[v];
          heap.push({nd, w});
        }
      }
  }
}

// Sums over matched pairs (p on the moving part, q its match), each weighted: all a
// similarity transform needs, additive so that GeoTree patches can hold them.
struct PairMoments {
  double w = 0;
  std::array<double, 3> p{}, q{};
  std::array<double, 9> pq{};  // sum w p_i q_j, row i
  double pp = 0, qq = 0;
  PairMoments& operator+=(const PairMoments& o) {
    w += o.w, pp += o.pp, qq += o.qq;
    for (int i = 0; i < 3; ++i) p[i] += o.p[i], q[i] += o.q[i];
    for (int i = 0; i < 9; ++i) pq[i] += o.pq[i];
    return *this;
  }
  static PairMoments of(const V3& a, const V3& b, double w) {
    PairMoments m;
    m.w = w;
    for (int i = 0; i < 3; ++i) m.p[i] = w * a[i], m.q[i] = w * b[i];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m.pq[3 * i + j] = w * a[i] * b[j];
    m.pp = w * dot(a, a), m.qq = w * dot(b, b);
    return m;
  }
};

// The similarity that best maps the p's onto the q's (scale from the second moments, the
// centroids' translation, rotation by SVD of the cross-covariance), taken a fraction `l` of
// the way: rotation by quaternion interpolation from the identity, scale geometrically,
// the centroid along the straight line. `min_spread2`: below this variance only translate.
inline Affine solve_similarity(const PairMoments& m, double l, bool allow_scale, double min_spread2) {
  Affine t;
  if (!(m.w > 0)) return t;
  const Eigen::Vector3d pc(m.p[0] / m.w, m.p[1] / m.w, m.p[2] / m.w), qc(m.q[0] / m.w, m.q[1] / m.w, m.q[2] / m.w);
  Eigen::Matrix3d H;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) H(i, j) = m.pq[3 * i + j] / m.w - pc[i] * qc[j];
  const double var_p = m.pp / m.w - pc.squaredNorm(), var_q = m.qq / m.w - qc.squaredNorm();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  double s = 1;
  if (var_p > min_spread2) {
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const auto sv = svd.singularValues();
    if (sv[1] > 1e-3 * sv[0] && sv[0] > 0) {  // a strip of points does not fix a rotation
      Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
      D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
      R = svd.matrixV() * D * svd.matrixU().transpose();
    }
    if (allow_scale && var_q > 0) s = std::clamp(std::sqrt(var_q / var_p), 0.5, 2.0);
  }
  const Eigen::Quaterniond q = Eigen::Quaterniond::Identity().slerp(l, Eigen::Quaterniond(R));
  t.A = std::pow(s, l) * q.toRotationMatrix();
  t.b = pc + l * (qc - pc) - t.A * pc;
  return t;
}

inline double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

// What one part needs for snapping: the zone (points within the rigid distance of a snapped
// loop, each with its own transform), inside it the snapping region with its GeoTree, and
// how each region vertex blends the transforms computed at the GeoTree leaves' centres.
struct Zone {
  std::vector<std::uint32_t> vertex;     // zone id -> part vertex
  std::vector<std::uint32_t> local;      // part vertex -> zone id (none outside)
  std::vector<int> pair;                 // zone id -> pair index
  MeshGraph graph;                       // over the zone's triangles (rest positions)
  std::vector<double> d;                 // zone id -> geodesic distance to its loop
  std::vector<std::uint32_t> foot;       // zone id -> region id its path from the loop leaves by
  std::vector<double> R, reach, D;       // per pair: region size, GeoTree domain, rigid distance
  std::vector<std::uint32_t> region;     // region id -> zone id
  std::vector<std::uint32_t> region_of;  // zone id -> region id (none outside)
  GeoTree tree;                          // over the region's triangles
  std::vector<double> area, curvature;   // region id
  std::vector<char> rim;                 // region id: on the part's border (no match lands there)
  std::vector<char> inner;               // region id: within R (the snapping region proper)
  std::vector<V3> normal;                // region id, current
  std::vector<std::uint32_t> sample;     // sample -> region id (leaf centres; every vertex without aggregation)
  std::vector<double> sample_d;          // sample -> distance to the loop
  std::vector<std::uint32_t> blend_off;  // region id -> its (sample, weight) list
  std::vector<std::pair<std::uint32_t, float>> blend;
  double r_max = 0;  // neighbourhoods at least this large are the whole region
  double r_min = 0;
  Affine global;  // applied to points outside the zone so far
};

// The part's vertices nearest to the other part's loop `other` (at most 512 of its vertices),
// among the vertices reached by `g` with label `pair`, for the loop vertices within max_gap of
// them; the median distance of all; the largest growth distance of the nearest vertices of all.
inline std::vector<std::uint32_t> closest_to_loop(const Part& p, const Growth& g, int pair, const Part& q,
                                                  const std::vector<std::uint32_t>& other, double max_gap,
                                                  double& median_gap, double& farthest) {
  std::vector<std::uint32_t> ids;
  std::vector<KdTree::Point> pts;
  for (auto v : g.order)
    if (g.label[v] == pair) ids.push_back(v), pts.push_back(p.pos[v]);
  std::vector<std::uint32_t> out;
  median_gap = inf;
  farthest = inf;
  if (pts.empty()) return out;
  farthest = 0;
  const KdTree tree(pts, false);
  std::vector<double> gaps;
  const std::size_t step = std::max<std::size_t>(1, other.size() / 512);
  for (std::size_t i = 0; i < other.size(); i += step) {
    double d2;
    const auto k = tree.nearest(q.pos[other[i]], inf, d2);
    if (k == KdTree::none) continue;
    gaps.push_back(std::sqrt(d2));
    farthest = std::max(farthest, g.dist[ids[k]]);
    // A stretch of the other loop that sticks out of this part (shapes that differ) lies over
    // none of it: its nearest points say nothing about the overlap.
    if (std::sqrt(d2) <= max_gap) out.push_back(ids[k]);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  if (!gaps.empty()) {
    std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
    median_gap = gaps[gaps.size() / 2];
  }
  return out;
}

// Per-vertex Gaussian curvature by angle defect over the vertex's area; border vertices take
// the mean of their interior neighbours'.
inline std::vector<double> gaussian_curvature(const MeshGraph& g, const std::vector<char>& border) {
  const std::size_t n = g.size();
  std::vector<double> angle(n, 0.0);
  for (const auto& t : g.triangles)
    for (int k = 0; k < 3; ++k) {
      const V3 a = sub(g.points[t[(k + 1) % 3]], g.points[t[k]]), b = sub(g.points[t[(k + 2) % 3]], g.points[t[k]]);
      const double na = norm(a), nb = norm(b);
      if (na > 0 && nb > 0) angle[t[k]] += std::acos(std::clamp(dot(a, b) / (na * nb), -1.0, 1.0));
    }
  std::vector<double> K(n, 0.0);
  for (std::size_t v = 0; v < n; ++v)
    if (!border[v] && g.areas[v] > 0) K[v] = (2 * pi - angle[v]) / g.areas[v];
  for (std::size_t v = 0; v < n; ++v) {
    if (!border[v]) continue;
    double s = 0;
    int c = 0;
    for (std::uint32_t i = g.offsets[v]; i < g.offsets[v + 1]; ++i)
      if (!border[g.targets[i]]) s += K[g.targets[i]], ++c;
    K[v] = c ? s / c : 0;
  }
  return K;
}

// The area-weighted normal of vertex v of p at its current position (zero when degenerate).
inline V3 vertex_normal(const Part& p, std::uint32_t v) {
  V3 n{0, 0, 0};
  for (std::uint32_t i = p.vt_off[v]; i < p.vt_off[v + 1]; ++i) {
    const auto& t = p.tris[p.vt[i]];
    const V3 c = cross(sub(p.pos[t[1]], p.pos[t[0]]), sub(p.pos[t[2]], p.pos[t[0]]));
    for (int k = 0; k < 3; ++k) n[k] += c[k];
  }
  const double l = norm(n);
  if (l > 0)
    for (int k = 0; k < 3; ++k) n[k] /= l;
  return n;
}

inline void vertex_normals(const Part& p, const Zone& z, std::vector<V3>& out) {
  out.assign(z.region.size(), V3{0, 0, 0});
  for (std::size_t r = 0; r < z.region.size(); ++r) out[r] = vertex_normal(p, z.vertex[z.region[r]]);
}

}  // namespace snapping

}  // namespace internal
}  // namespace graft
