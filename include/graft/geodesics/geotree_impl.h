// SPDX-License-Identifier: GPL-3.0-or-later
// Definitions for geotree.h. Compiled once into graft::instances (src/instances/geodesics.cpp);
// include it in exactly one file of a header-only build.
#pragma once

#include <graft/core/error.h>
#include <graft/core/internal/parallel.h>
#include <graft/geodesics/geotree.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <string>
#include <utility>

namespace graft {
namespace internal {

constexpr std::uint32_t geo_none = std::numeric_limits<std::uint32_t>::max();
constexpr double geo_inf = std::numeric_limits<double>::infinity();

using GeoHeap = std::vector<std::pair<double, std::uint32_t>>;

inline void heap_push(GeoHeap& h, double d, std::uint32_t v) {
  h.emplace_back(d, v);
  std::push_heap(h.begin(), h.end(), std::greater<std::pair<double, std::uint32_t>>());
}
inline std::pair<double, std::uint32_t> heap_pop(GeoHeap& h) {
  std::pop_heap(h.begin(), h.end(), std::greater<std::pair<double, std::uint32_t>>());
  const auto top = h.back();
  h.pop_back();
  return top;
}

inline double distance3(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  const double x = a[0] - b[0], y = a[1] - b[1], z = a[2] - b[2];
  return std::sqrt(x * x + y * y + z * z);
}

// Clustering of one vertex set (all vertices, or one patch) into regions around seeds. The
// set is `verts`, and a vertex w belongs to it when mask[w] == id; per-vertex arrays are the
// tree builder's, sized n, and only the set's entries are written, so sets can be clustered
// in parallel.
struct Clusterer {
  const MeshGraph& g;
  const std::vector<std::uint32_t>& mask;
  std::vector<double>& dist;
  std::vector<std::uint32_t>& region;
  double anisotropy;
  GeoHeap heap;

  // Multi-source Dijkstra: region[] and dist[] of every vertex of the set reachable from a
  // seed. A step into w from region i costs its length times 1 + a (1 - n_w . N_i).
  void grow(const std::vector<std::uint32_t>& verts, std::uint32_t id, const std::vector<std::uint32_t>& seeds,
            const std::vector<std::array<double, 3>>& seed_normals) {
    for (auto v : verts) dist[v] = geo_inf, region[v] = geo_none;
    heap.clear();
    for (std::uint32_t i = 0; i < seeds.size(); ++i) {
      dist[seeds[i]] = 0;
      region[seeds[i]] = i;
      heap_push(heap, 0.0, seeds[i]);
    }
    while (!heap.empty()) {
      const auto [d, v] = heap_pop(heap);
      if (d > dist[v]) continue;
      const auto& nr = seed_normals[region[v]];
      for (std::uint32_t a = g.offsets[v]; a < g.offsets[v + 1]; ++a) {
        const std::uint32_t w = g.targets[a];
        if (mask[w] != id) continue;
        const auto& nw = g.normals[w];
        const double c = nw[0] * nr[0] + nw[1] * nr[1] + nw[2] * nr[2];
        const double nd = d + g.lengths[a] * (1.0 + anisotropy * (1.0 - c));
        if (nd < dist[w] || (nd == dist[w] && region[v] < region[w])) {
          dist[w] = nd;
          region[w] = region[v];
          heap_push(heap, nd, w);
        }
      }
    }
  }

  // Adds `count` seeds by farthest-point sampling (plain geodesic distance) to `seeds`; a
  // vertex no seed reaches counts as the farthest. Ties go to the smaller vertex index.
  void farthest_points(const std::vector<std::uint32_t>& verts, std::uint32_t id, std::vector<std::uint32_t>& seeds,
                       std::size_t count) {
    for (auto v : verts) dist[v] = geo_inf;
    auto relax_from = [&](std::uint32_t s) {
      heap.clear();
      dist[s] = 0;
      heap_push(heap, 0.0, s);
      while (!heap.empty()) {
        const auto [d, v] = heap_pop(heap);
        if (d > dist[v]) continue;
        for (std::uint32_t a = g.offsets[v]; a < g.offsets[v + 1]; ++a) {
          const std::uint32_t w = g.targets[a];
          if (mask[w] != id) continue;
          const double nd = d + g.lengths[a];
          if (nd < dist[w]) dist[w] = nd, heap_push(heap, nd, w);
        }
      }
    };
    for (auto s : seeds) relax_from(s);
    for (std::size_t k = 0; k < count; ++k) {
      std::uint32_t best = geo_none;
      for (auto v : verts) {
        if (g.offsets[v] == g.offsets[v + 1]) continue;  // isolated: Lloyd gives it a patch of its own
        if (best == geo_none || dist[v] > dist[best] || (dist[v] == dist[best] && v < best)) best = v;
      }
      if (best == geo_none || dist[best] == 0) return;  // every vertex is a seed already
      seeds.push_back(best);
      relax_from(best);
    }
  }

  std::array<double, 3> mean_normal(const std::vector<std::uint32_t>& verts, std::uint32_t r) const {
    std::array<double, 3> s{0.0, 0.0, 0.0};
    for (auto v : verts)
      if (region[v] == r)
        for (int k = 0; k < 3; ++k) s[k] += g.areas[v] * g.normals[v][k];
    const double l = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    if (l > 0)
      for (auto& c : s) c /= l;
    return s;
  }

  // Lloyd: grow regions, move each free seed to the region's vertex nearest its area-weighted
  // centroid, repeat. The first `fixed` seeds stay. Unreached vertices get seeds of their own.
  // Leaves region[] set for every vertex of the set and returns the final seeds.
  std::vector<std::uint32_t> lloyd(const std::vector<std::uint32_t>& verts, std::uint32_t id,
                                   std::vector<std::uint32_t> seeds, std::size_t fixed, int iterations) {
    std::vector<std::array<double, 3>> normals(seeds.size());
    for (std::size_t i = 0; i < seeds.size(); ++i) normals[i] = g.normals[seeds[i]];
    for (int it = 0;; ++it) {
      grow(verts, id, seeds, normals);
      bool added = false;
      // Components no seed reaches get one seed each (found by a flood from their smallest
      // vertex), then one more growth for all of them.
      std::vector<std::uint32_t> stack;
      for (auto v : verts) {
        if (region[v] != geo_none) continue;
        seeds.push_back(v);
        normals.push_back(g.normals[v]);
        added = true;
        region[v] = static_cast<std::uint32_t>(seeds.size() - 1);
        stack.assign(1, v);
        while (!stack.empty()) {
          const std::uint32_t x = stack.back();
          stack.pop_back();
          for (std::uint32_t a = g.offsets[x]; a < g.offsets[x + 1]; ++a) {
            const std::uint32_t w = g.targets[a];
            if (mask[w] == id && region[w] == geo_none) region[w] = region[v], stack.push_back(w);
          }
        }
      }
      if (added) grow(verts, id, seeds, normals);
      if (it >= iterations && !added) break;
      if (it >= iterations + 4) break;  // safety: components are seeded once each
      // Area-weighted centroids and mean normals per region.
      std::vector<std::array<double, 4>> c(seeds.size(), {0.0, 0.0, 0.0, 0.0});
      std::vector<std::array<double, 3>> nsum(seeds.size(), {0.0, 0.0, 0.0});
      for (auto v : verts) {
        const double a = std::max(g.areas[v], 1e-300);
        auto& cr = c[region[v]];
        for (int k = 0; k < 3; ++k) cr[k] += a * g.points[v][k], nsum[region[v]][k] += a * g.normals[v][k];
        cr[3] += a;
      }
      std::vector<std::uint32_t> next = seeds;
      std::vector<double> best(seeds.size(), geo_inf);
      for (std::size_t i = 0; i < fixed && i < seeds.size(); ++i) best[i] = -1;  // stays
      for (auto v : verts) {
        const std::uint32_t r = region[v];
        if (best[r] < 0) continue;
        const std::array<double, 3> m{c[r][0] / c[r][3], c[r][1] / c[r][3], c[r][2] / c[r][3]};
        const double d = distance3(g.points[v], m);
        if (d < best[r] || (d == best[r] && v < next[r])) best[r] = d, next[r] = v;
      }
      for (std::size_t i = 0; i < seeds.size(); ++i) {
        const double l = std::sqrt(nsum[i][0] * nsum[i][0] + nsum[i][1] * nsum[i][1] + nsum[i][2] * nsum[i][2]);
        normals[i] =
            l > 0 ? std::array<double, 3>{nsum[i][0] / l, nsum[i][1] / l, nsum[i][2] / l} : g.normals[seeds[i]];
      }
      const bool moved = next != seeds;
      seeds = next;
      if (!moved && it >= 1) {
        grow(verts, id, seeds, normals);
        break;
      }
    }
    return seeds;
  }
};

// Dijkstra over the patches of one level, through their kept distances: from `sources`
// (patch, distance), settling patches in order of distance until `stop` says so or `radius`
// is passed. Scratch arrays are sized to the level and reset sparsely.
// Triangles of patch centres (three patches that meet at a mesh triangle), with the kept
// distances between them as sides: fast-marching updates over them straighten paths that
// would otherwise zig-zag from centre to centre.
struct PatchTriangles {
  std::vector<std::array<std::uint32_t, 3>> corner;
  std::vector<std::array<double, 3>> side;  // |c0 c1|, |c1 c2|, |c2 c0|
  std::vector<std::uint32_t> begin, of;     // the triangles at each patch (CSR)
};

struct PatchDijkstra {
  std::vector<double> dist;
  std::vector<char> done;
  std::vector<std::uint32_t> touched;
  GeoHeap heap;
  const PatchTriangles* triangles = nullptr;

  template <class Arcs, class Visit>
  void run(std::size_t patches, const std::vector<std::pair<std::uint32_t, double>>& sources, double radius,
           const Arcs& arcs, Visit&& visit) {
    if (dist.size() < patches) dist.assign(patches, geo_inf), done.assign(patches, 0);
    for (auto p : touched) dist[p] = geo_inf, done[p] = 0;
    touched.clear();
    heap.clear();
    for (const auto& [p, d] : sources) {
      if (!(d < dist[p]) || d > radius) continue;
      if (dist[p] == geo_inf) touched.push_back(p);
      dist[p] = d;
      heap_push(heap, d, p);
    }
    while (!heap.empty()) {
      const auto [d, p] = heap_pop(heap);
      if (done[p] || d > dist[p]) continue;
      done[p] = 1;
      if (!visit(p, d)) return;
      auto offer = [&](std::uint32_t q, double nd) {
        if (done[q] || !(nd < dist[q]) || nd > radius) return;
        if (dist[q] == geo_inf) touched.push_back(q);
        dist[q] = nd;
        heap_push(heap, nd, q);
      };
      arcs(p, [&](std::uint32_t q, double w) { offer(q, d + w); });
      if (!triangles) continue;
      for (std::uint32_t i = triangles->begin[p]; i < triangles->begin[p + 1]; ++i) {
        const auto& c = triangles->corner[triangles->of[i]];
        const auto& sd = triangles->side[triangles->of[i]];
        const int k = c[0] == p ? 0 : c[1] == p ? 1 : 2;  // p, then a and b around the triangle
        const std::uint32_t a = c[(k + 1) % 3], b = c[(k + 2) % 3];
        const double pa = sd[k], ab = sd[(k + 1) % 3], bp = sd[(k + 2) % 3];
        // Never below d: patches stay settled in order of distance (lists come out sorted).
        if (done[a] && !done[b]) offer(b, std::max(d, unfold_distance(d, dist[a], pa, bp, ab)));
        if (done[b] && !done[a]) offer(a, std::max(d, unfold_distance(d, dist[b], bp, pa, ab)));
      }
    }
  }
};

}  // namespace internal

GeoTree::GeoTree(MeshGraph graph, const GeoTreeOptions& options) : options_(options), graph_(std::move(graph)) {
  using namespace internal;
  if (options.top_patches < 0)
    throw Error(ErrorCategory::invalid_argument, "GeoTree: top_patches must be >= 0",
                "0 chooses it from the mesh size");
  if (options.depth < -1 || options.depth > 12)
    throw Error(ErrorCategory::invalid_argument, "GeoTree: depth must be in [-1, 12]", "-1 chooses it from leaf_size");
  if (options.leaf_size < 1) throw Error(ErrorCategory::invalid_argument, "GeoTree: leaf_size must be >= 1");
  if (options.neighbours < 1) throw Error(ErrorCategory::invalid_argument, "GeoTree: neighbours (m) must be >= 1");
  if (!(options.anisotropy >= 0) || !std::isfinite(options.anisotropy))
    throw Error(ErrorCategory::invalid_argument, "GeoTree: anisotropy must be a finite number >= 0");
  if (options.lloyd_iterations < 0)
    throw Error(ErrorCategory::invalid_argument, "GeoTree: lloyd_iterations must be >= 0");
  const std::size_t n = graph_.size();
  if (n == 0) throw Error(ErrorCategory::invalid_mesh, "GeoTree: the mesh has no vertices");
  Progress progress(options.progress);
  const std::size_t leaf_size = static_cast<std::size_t>(options.leaf_size);
  std::size_t k = options.top_patches > 0 ? static_cast<std::size_t>(options.top_patches)
                                          : std::max<std::size_t>(1, std::min<std::size_t>(64, n / leaf_size));
  k = std::min(k, n);
  int depth = options.depth;
  if (depth < 0) {
    const double ratio = static_cast<double>(n) / (static_cast<double>(k) * static_cast<double>(leaf_size));
    depth = ratio <= 1 ? 0 : std::clamp(static_cast<int>(std::lround(std::log(ratio) / std::log(4.0))), 0, 12);
  }

  // --- clustering, top-down ---------------------------------------------------------------
  std::vector<double> dist(n, geo_inf);
  std::vector<std::uint32_t> region(n, geo_none), mask(n, 0);
  std::vector<std::uint32_t> all(n);
  std::iota(all.begin(), all.end(), 0u);
  levels_.resize(static_cast<std::size_t>(depth) + 1);
  {
    Clusterer cl{graph_, mask, dist, region, options.anisotropy, {}};
    std::vector<std::uint32_t> seeds{0};
    cl.farthest_points(all, 0, seeds, 1);  // start from the vertex farthest from vertex 0
    seeds.erase(seeds.begin());
    cl.farthest_points(all, 0, seeds, k - 1);
    seeds = cl.lloyd(all, 0, seeds, 0, options.lloyd_iterations);
    if (seeds.size() > 16384)
      throw Error(ErrorCategory::resource_limit,
                  "GeoTree: the mesh has " + std::to_string(seeds.size()) + " connected pieces (or isolated vertices)",
                  "weld the mesh, or remove isolated vertices and tiny pieces first");
    // Patches in seed order; vertices of a patch by index.
    Level& top = levels_[0];
    top.centre = seeds;
    std::vector<std::uint32_t> count(seeds.size() + 1, 0);
    for (std::uint32_t v = 0; v < n; ++v) ++count[region[v] + 1];
    top.begin.assign(seeds.size() + 1, 0);
    for (std::size_t p = 0; p < seeds.size(); ++p) top.begin[p + 1] = top.begin[p] + count[p + 1];
    order_.assign(n, 0);
    std::vector<std::uint32_t> fill(top.begin.begin(), top.begin.end() - 1);
    for (std::uint32_t v = 0; v < n; ++v) order_[fill[region[v]]++] = v;
    top.parent.assign(seeds.size(), geo_none);
  }
  if (!progress.report("geotree clustering", 1.0 / (depth + 2)))
    throw Error(ErrorCategory::cancelled, "GeoTree: cancelled");
  for (int l = 0; l < depth; ++l) {
    Level& up = levels_[l];
    Level& down = levels_[l + 1];
    const std::size_t np = up.centre.size();
    for (std::uint32_t p = 0; p < np; ++p)
      for (std::uint32_t i = up.begin[p]; i < up.begin[p + 1]; ++i) mask[order_[i]] = p;
    // Each patch splits on its own (in parallel; disjoint vertices): child seeds, labels.
    // Into four on average, by area: a patch twice the level's mean area gets eight children,
    // one half of it two, so that the leaves come out of similar size.
    std::vector<double> area(np, 0.0);
    for (std::uint32_t p = 0; p < np; ++p)
      for (std::uint32_t i = up.begin[p]; i < up.begin[p + 1]; ++i) area[p] += graph_.areas[order_[i]];
    const double mean_area = std::accumulate(area.begin(), area.end(), 0.0) / static_cast<double>(np);
    std::vector<std::vector<std::uint32_t>> child_seeds(np);
    internal::for_blocks(np, 4, [&](std::size_t b, std::size_t e) {
      Clusterer cl{graph_, mask, dist, region, options.anisotropy, {}};
      for (std::size_t p = b; p < e; ++p) {
        const std::vector<std::uint32_t> verts(order_.begin() + up.begin[p], order_.begin() + up.begin[p + 1]);
        std::vector<std::uint32_t> seeds{up.centre[p]};
        const double share = mean_area > 0 ? 4.0 * area[p] / mean_area : 4.0;
        const std::size_t children = std::clamp<std::size_t>(static_cast<std::size_t>(std::lround(share)), 1, 8);
        cl.farthest_points(verts, static_cast<std::uint32_t>(p), seeds, std::min(children, verts.size()) - 1);
        child_seeds[p] = cl.lloyd(verts, static_cast<std::uint32_t>(p), seeds, 1, options.lloyd_iterations);
      }
    });
    std::vector<std::uint32_t> first_child(np + 1, 0);
    for (std::size_t p = 0; p < np; ++p) first_child[p + 1] = first_child[p] + child_seeds[p].size();
    const std::size_t nc = first_child[np];
    down.centre.resize(nc);
    down.parent.resize(nc);
    down.begin.assign(nc + 1, 0);
    up.child0.assign(np, 0);
    for (std::uint32_t p = 0; p < np; ++p) {
      up.child0[p] = first_child[p];
      for (std::uint32_t c = 0; c < child_seeds[p].size(); ++c) {
        down.centre[first_child[p] + c] = child_seeds[p][c];
        down.parent[first_child[p] + c] = p;
      }
      // Reorder the patch's range by child, vertices of a child by index.
      std::vector<std::uint32_t> verts(order_.begin() + up.begin[p], order_.begin() + up.begin[p + 1]);
      std::sort(verts.begin(), verts.end());
      std::vector<std::uint32_t> count(child_seeds[p].size() + 1, 0);
      for (auto v : verts) ++count[region[v] + 1];
      std::uint32_t at = up.begin[p];
      for (std::uint32_t c = 0; c < child_seeds[p].size(); ++c) {
        down.begin[first_child[p] + c] = at;
        at += count[c + 1];
      }
      std::vector<std::uint32_t> fill(child_seeds[p].size());
      for (std::uint32_t c = 0; c < fill.size(); ++c) fill[c] = down.begin[first_child[p] + c];
      for (auto v : verts) order_[fill[region[v]]++] = v;
    }
    down.begin[nc] = static_cast<std::uint32_t>(n);
    if (!progress.report("geotree clustering", (l + 2.0) / (depth + 2)))
      throw Error(ErrorCategory::cancelled, "GeoTree: cancelled");
  }
  const int leaf = depth;
  levels_[leaf].child0.assign(levels_[leaf].centre.size(), geo_none);
  position_.assign(n, 0);
  for (std::uint32_t i = 0; i < n; ++i) position_[order_[i]] = i;
  leaf_of_.assign(n, 0);
  {
    const Level& lv = levels_[leaf];
    for (std::uint32_t p = 0; p < lv.centre.size(); ++p)
      for (std::uint32_t i = lv.begin[p]; i < lv.begin[p + 1]; ++i) leaf_of_[order_[i]] = p;
  }
  for (auto& lv : levels_) {
    lv.first_index = total_patches_;
    total_patches_ += lv.centre.size();
    lv.radius.assign(lv.centre.size(), 0.0);
    for (std::uint32_t p = 0; p < lv.centre.size(); ++p)
      for (std::uint32_t i = lv.begin[p]; i < lv.begin[p + 1]; ++i)
        lv.radius[p] = std::max(lv.radius[p], distance3(graph_.points[order_[i]], graph_.points[lv.centre[p]]));
    lv.max_radius = *std::max_element(lv.radius.begin(), lv.radius.end());
  }

  // --- adjacency of patches, per level ----------------------------------------------------
  std::vector<std::vector<std::uint32_t>> adjacent(levels_.size());  // CSR per level
  std::vector<std::vector<std::uint32_t>> adjacent_begin(levels_.size());
  for (int l = leaf; l >= 0; --l) {
    const std::size_t np = levels_[l].centre.size();
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
    if (l == leaf) {
      for (std::uint32_t v = 0; v < n; ++v)
        for (std::uint32_t a = graph_.offsets[v]; a < graph_.offsets[v + 1]; ++a)
          if (leaf_of_[v] != leaf_of_[graph_.targets[a]]) pairs.emplace_back(leaf_of_[v], leaf_of_[graph_.targets[a]]);
    } else {
      const Level& down = levels_[l + 1];
      for (std::uint32_t c = 0; c < down.centre.size(); ++c)
        for (std::uint32_t i = adjacent_begin[l + 1][c]; i < adjacent_begin[l + 1][c + 1]; ++i) {
          const std::uint32_t a = down.parent[c], b = down.parent[adjacent[l + 1][i]];
          if (a != b) pairs.emplace_back(a, b);
        }
    }
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    adjacent_begin[l].assign(np + 1, 0);
    for (const auto& pr : pairs) ++adjacent_begin[l][pr.first + 1], adjacent[l].push_back(pr.second);
    for (std::size_t p = 0; p < np; ++p) adjacent_begin[l][p + 1] += adjacent_begin[l][p];
  }
  for (std::size_t l = 0; l < levels_.size(); ++l) {
    levels_[l].adj_begin = adjacent_begin[l];
    levels_[l].adj = adjacent[l];
  }

  // --- kept distances, bottom-up ------------------------------------------------------------
  PatchTriangles leaf_triangles;
  auto make_leaf_triangles = [&] {
    PatchTriangles t;
    const Level& lf = levels_[leaf];
    auto kept = [&](std::uint32_t a, std::uint32_t b) {
      for (std::uint32_t i = lf.list_begin[a]; i < lf.list_begin[a + 1]; ++i)
        if (lf.list_patch[i] == b) return lf.list_dist[i];
      return geo_inf;
    };
    std::vector<std::array<std::uint32_t, 3>> found;
    for (const auto& tri : graph_.triangles) {
      std::array<std::uint32_t, 3> c{leaf_of_[tri[0]], leaf_of_[tri[1]], leaf_of_[tri[2]]};
      if (c[0] == c[1] || c[1] == c[2] || c[0] == c[2]) continue;
      std::sort(c.begin(), c.end());
      found.push_back(c);
    }
    std::sort(found.begin(), found.end());
    found.erase(std::unique(found.begin(), found.end()), found.end());
    for (const auto& c : found) {
      const std::array<double, 3> sd{std::min(kept(c[0], c[1]), kept(c[1], c[0])),
                                     std::min(kept(c[1], c[2]), kept(c[2], c[1])),
                                     std::min(kept(c[2], c[0]), kept(c[0], c[2]))};
      if (sd[0] == geo_inf || sd[1] == geo_inf || sd[2] == geo_inf) continue;
      t.corner.push_back(c);
      t.side.push_back(sd);
    }
    t.begin.assign(lf.centre.size() + 1, 0);
    for (const auto& c : t.corner)
      for (auto p : c) ++t.begin[p + 1];
    for (std::size_t p = 0; p < lf.centre.size(); ++p) t.begin[p + 1] += t.begin[p];
    t.of.resize(t.begin.back());
    std::vector<std::uint32_t> fill(t.begin.begin(), t.begin.end() - 1);
    for (std::uint32_t i = 0; i < t.corner.size(); ++i)
      for (auto p : t.corner[i]) t.of[fill[p]++] = i;
    return t;
  };
  auto leaf_node = [&](int l, std::uint32_t p) {
    for (; l < leaf; ++l) p = levels_[l].child0[p];
    return p;
  };
  const std::size_t m = static_cast<std::size_t>(options.neighbours);
  for (int l = leaf; l >= 1; --l) {
    Level& lv = levels_[l];
    const std::size_t np = lv.centre.size();
    std::vector<std::vector<std::pair<std::uint32_t, double>>> lists(np);
    lv.reach.assign(np, geo_inf);
    // The search from p's centre, run(visit), meets nodes (vertices, or leaves) in order of
    // distance; owner[node] is the patch that node is the centre of. Kept: the first m
    // patches met and every patch p touches.
    auto collect = [&](std::size_t p, const std::vector<std::uint32_t>& owner, std::vector<char>& flag, auto&& run) {
      std::size_t missing = 0;
      for (std::uint32_t i = adjacent_begin[l][p]; i < adjacent_begin[l][p + 1]; ++i)
        flag[adjacent[l][i]] = 1, ++missing;
      auto& found = lists[p];
      run([&](std::uint32_t node, double d) {
        const std::uint32_t q = owner[node];
        if (q == geo_none || q == p) return true;
        if (found.size() < m || flag[q]) {
          found.emplace_back(q, d);
          if (flag[q]) flag[q] = 0, --missing;
        }
        return found.size() < m || missing > 0;
      });
      for (std::uint32_t i = adjacent_begin[l][p]; i < adjacent_begin[l][p + 1]; ++i) flag[adjacent[l][i]] = 0;
    };
    if (l == leaf) {
      std::vector<std::uint32_t> owner(n, geo_none);
      for (std::uint32_t p = 0; p < np; ++p) owner[lv.centre[p]] = p;
      struct Scratch {
        BoundedDijkstra dij;
        std::vector<char> flag;
      };
      internal::for_blocks_with(
          np, 16,
          [&] {
            return Scratch{BoundedDijkstra(graph_, true), std::vector<char>(np, 0)};
          },
          [&](std::size_t b, std::size_t e, Scratch& s) {
            for (std::size_t p = b; p < e; ++p)
              collect(p, owner, s.flag, [&](auto&& visit) { s.dij.run({{lv.centre[p], 0.0}}, geo_inf, visit); });
          });
    } else {
      // Over the leaves' kept distances (not the level below's: errors would add up level by
      // level), with fast-marching updates; each centre is a leaf's centre, down the chain of
      // first children.
      const Level& down = levels_[leaf];
      std::vector<std::uint32_t> owner(down.centre.size(), geo_none);
      for (std::uint32_t p = 0; p < np; ++p) owner[leaf_node(l, p)] = p;
      struct Scratch {
        PatchDijkstra dij;
        std::vector<char> flag;
      };
      auto arcs = [&](std::uint32_t c, auto&& relax) {
        for (std::uint32_t i = down.list_begin[c]; i < down.list_begin[c + 1]; ++i)
          relax(down.list_patch[i], down.list_dist[i]);
      };
      internal::for_blocks_with(
          np, 16,
          [&] {
            Scratch s{PatchDijkstra(), std::vector<char>(np, 0)};
            s.dij.triangles = &leaf_triangles;
            return s;
          },
          [&](std::size_t b, std::size_t e, Scratch& s) {
            for (std::size_t p = b; p < e; ++p)
              collect(p, owner, s.flag, [&](auto&& visit) {
                s.dij.run(down.centre.size(), {{leaf_node(l, static_cast<std::uint32_t>(p)), 0.0}}, geo_inf, arcs,
                          visit);
              });
          });
    }
    lv.list_begin.assign(np + 1, 0);
    for (std::uint32_t p = 0; p < np; ++p) {
      lv.reach[p] = lists[p].size() >= m ? lists[p][m - 1].second : geo_inf;
      lv.list_begin[p + 1] = lv.list_begin[p] + static_cast<std::uint32_t>(lists[p].size());
      for (const auto& [q, d] : lists[p]) lv.list_patch.push_back(q), lv.list_dist.push_back(d);
    }
    if (l == leaf) leaf_triangles = make_leaf_triangles();
    if (!progress.report("geotree distances", 0.5 + 0.5 * (leaf - l + 1.0) / (leaf + 1)))
      throw Error(ErrorCategory::cancelled, "GeoTree: cancelled");
  }
  // Level 0: all pairs, over level 1's patch graph (or the mesh when there is no level 1).
  {
    Level& top = levels_[0];
    const std::size_t np = top.centre.size();
    top_matrix_.assign(np * np, geo_inf);
    if (leaf == 0) {
      std::vector<std::uint32_t> centre_of(n, geo_none);
      for (std::uint32_t p = 0; p < np; ++p) centre_of[top.centre[p]] = p;
      internal::for_blocks_with(
          np, 2, [&] { return BoundedDijkstra(graph_, true); },
          [&](std::size_t b, std::size_t e, BoundedDijkstra& dij) {
            for (std::size_t p = b; p < e; ++p) {
              std::size_t left = np;
              dij.run({{top.centre[p], 0.0}}, geo_inf, [&](std::uint32_t v, double d) {
                if (centre_of[v] != geo_none) top_matrix_[p * np + centre_of[v]] = d, --left;
                return left > 0;
              });
            }
          });
    } else {
      const Level& down = levels_[leaf];
      std::vector<std::uint32_t> owner(down.centre.size(), geo_none);
      for (std::uint32_t p = 0; p < np; ++p) owner[leaf_node(0, p)] = p;
      auto arcs = [&](std::uint32_t c, auto&& relax) {
        for (std::uint32_t i = down.list_begin[c]; i < down.list_begin[c + 1]; ++i)
          relax(down.list_patch[i], down.list_dist[i]);
      };
      internal::for_blocks_with(
          np, 2,
          [&] {
            return PatchDijkstra{{}, {}, {}, {}, &leaf_triangles};
          },
          [&](std::size_t b, std::size_t e, PatchDijkstra& dij) {
            for (std::size_t p = b; p < e; ++p) {
              std::size_t left = np;
              dij.run(down.centre.size(), {{leaf_node(0, static_cast<std::uint32_t>(p)), 0.0}}, geo_inf, arcs,
                      [&](std::uint32_t c, double d) {
                        if (owner[c] != geo_none) top_matrix_[p * np + owner[c]] = d, --left;
                        return left > 0;
                      });
            }
          });
    }
    // Symmetric by construction up to the graph's direction: keep the smaller of the two.
    for (std::size_t p = 0; p < np; ++p)
      for (std::size_t q = p + 1; q < np; ++q) {
        const double d = std::min(top_matrix_[p * np + q], top_matrix_[q * np + p]);
        top_matrix_[p * np + q] = top_matrix_[q * np + p] = d;
      }
    // Its lists, for patch_neighbours() and uniformity: everything, nearest first.
    top.list_begin.assign(np + 1, 0);
    top.reach.assign(np, geo_inf);
    for (std::uint32_t p = 0; p < np; ++p) {
      std::vector<std::pair<double, std::uint32_t>> row;
      for (std::uint32_t q = 0; q < np; ++q)
        if (q != p && top_matrix_[p * np + q] < geo_inf) row.emplace_back(top_matrix_[p * np + q], q);
      std::sort(row.begin(), row.end());
      top.list_begin[p + 1] = top.list_begin[p] + static_cast<std::uint32_t>(row.size());
      for (const auto& [d, q] : row) top.list_patch.push_back(q), top.list_dist.push_back(d);
    }
  }
  progress.report("geotree distances", 1.0);
}

std::uint32_t GeoTree::patch_of(int level, std::uint32_t v) const {
  if (level < 0 || level >= levels() || v >= size())
    throw Error(ErrorCategory::invalid_argument, "GeoTree::patch_of: level or vertex out of range");
  std::uint32_t p = leaf_of_[v];
  for (int l = levels() - 1; l > level; --l) p = levels_[l].parent[p];
  return p;
}

std::vector<std::pair<std::uint32_t, double>> GeoTree::patch_neighbours(int level, std::uint32_t p) const {
  std::vector<std::pair<std::uint32_t, double>> out;
  const Level& lv = levels_[level];
  for (std::uint32_t i = lv.list_begin[p]; i < lv.list_begin[p + 1]; ++i)
    out.emplace_back(lv.list_patch[i], lv.list_dist[i]);
  return out;
}

std::vector<PointMoments> GeoTree::vertex_moments(const std::vector<double>& weights) const {
  if (!weights.empty() && weights.size() != size())
    throw Error(ErrorCategory::invalid_argument, "GeoTree::vertex_moments: one weight per vertex, or none");
  std::vector<PointMoments> out(size());
  for (std::size_t v = 0; v < size(); ++v) {
    const double w = weights.empty() ? 1.0 : weights[v];
    const auto& p = graph_.points[v];
    PointMoments& m = out[v];
    m.weight = w;
    m.sum = {w * p[0], w * p[1], w * p[2]};
    m.outer = {w * p[0] * p[0], w * p[0] * p[1], w * p[0] * p[2], w * p[1] * p[1], w * p[1] * p[2], w * p[2] * p[2]};
  }
  return out;
}

void GeoTree::query(std::uint32_t v, double r, GeoNeighbourhood& out, int max_patches) const {
  using namespace internal;
  if (v >= size()) throw Error(ErrorCategory::invalid_argument, "GeoTree::query: the vertex is out of range");
  if (!(r >= 0)) throw Error(ErrorCategory::invalid_argument, "GeoTree::query: the radius must be a number >= 0");
  if (max_patches < 1) throw Error(ErrorCategory::invalid_argument, "GeoTree::query: max_patches must be >= 1");
  if (levels_.empty())
    throw Error(ErrorCategory::invalid_argument, "GeoTree::query: the tree is empty (default-constructed)");
  out.patches.clear();
  out.distances.clear();
  out.vertices.clear();
  out.whole.clear();
  out.partial.clear();
  const int leaf = levels() - 1;
  std::vector<std::uint32_t> anc(levels_.size());
  anc[leaf] = leaf_of_[v];
  for (int l = leaf; l > 0; --l) anc[l - 1] = levels_[l].parent[anc[l]];
  // The level: the finest at which about max_patches patches cover r.
  const double m = options_.neighbours;
  int level = 0;
  for (int l = leaf; l >= 1; --l) {
    const Level& lv = levels_[l];
    const std::uint32_t p = anc[l];
    double count = 0;
    if (r <= lv.reach[p]) {
      const auto b = lv.list_dist.begin() + lv.list_begin[p], e = lv.list_dist.begin() + lv.list_begin[p + 1];
      count = 1.0 + static_cast<double>(std::lower_bound(b, e, r) - b);
    } else {
      const double ratio = r / std::max(lv.reach[p], 1e-300);
      count = m * ratio * ratio;
    }
    if (count <= max_patches) {
      level = l;
      break;
    }
  }
  out.level = level;
  const auto& x = graph_.points;
  const auto& xv = x[v];
  // Per-level distance scratch, reset sparsely.
  if (out.scratch_dist.size() != levels_.size()) {
    out.scratch_dist.assign(levels_.size(), {});
    out.scratch_touched.assign(levels_.size(), {});
  }
  for (int l = 0; l <= leaf; ++l) {
    auto& dist = out.scratch_dist[l];
    if (dist.size() != patch_count(l)) {  // another tree: start afresh
      dist.assign(patch_count(l), geo_inf);
      out.scratch_touched[l].clear();
    }
    for (auto q : out.scratch_touched[l]) dist[q] = geo_inf;
    out.scratch_touched[l].clear();
  }
  auto set = [&](int l, std::uint32_t q, double d) {
    auto& dist = out.scratch_dist[l];
    if (dist[q] == geo_inf) out.scratch_touched[l].push_back(q);
    dist[q] = d;
  };
  auto& heap = out.scratch_heap;
  // Dijkstra over the kept distances of level l, from the seeds already set, relaxing only
  // into patches `allowed` admits, up to `bound`.
  auto spread = [&](int l, double bound, auto&& allowed) {
    const Level& lv = levels_[l];
    auto& dist = out.scratch_dist[l];
    heap.clear();
    for (auto q : out.scratch_touched[l]) heap_push(heap, dist[q], q);
    while (!heap.empty()) {
      const auto [d, q] = heap_pop(heap);
      if (d > dist[q] || d > bound) continue;
      for (std::uint32_t i = lv.list_begin[q]; i < lv.list_begin[q + 1]; ++i) {
        const std::uint32_t t = lv.list_patch[i];
        const double nd = d + lv.list_dist[i];
        if (nd < dist[t] && nd <= bound && allowed(t)) set(l, t, nd), heap_push(heap, nd, t);
      }
    }
  };
  auto max_radius = [&](int l) { return levels_[l].max_radius; };
  {
    // Distances to the centres near v, finest level first: v's leaf and the leaves it lists,
    // their kept distances corrected for where v lies in its leaf (exact on a plane), spread
    // over the leaves' kept distances. Each coarser level starts from the centres the finer
    // one reached (a patch shares its centre with its first child) and spreads over its own
    // kept distances: far patches are reached in few long hops, near ones measured finely.
    const Level& lf = levels_[leaf];
    const std::uint32_t p = anc[leaf];
    const auto& xp = x[lf.centre[p]];
    set(leaf, p, distance3(xv, xp));
    for (std::uint32_t i = lf.list_begin[p]; i < lf.list_begin[p + 1]; ++i) {
      const std::uint32_t q = lf.list_patch[i];
      const double e_vq = distance3(xv, x[lf.centre[q]]);
      const double d = std::max(e_vq, lf.list_dist[i] + e_vq - distance3(xp, x[lf.centre[q]]));
      if (d < out.scratch_dist[leaf][q]) set(leaf, q, d);
    }
    auto everywhere = [](std::uint32_t) { return true; };
    for (int l = leaf;; --l) {
      // How far this level must reach: r at the answer's level, else far enough to seed every
      // patch the next level up lists for v's patch.
      const double bound =
          l == level ? r + max_radius(l) : std::min(r + max_radius(l), levels_[l - 1].reach[anc[l - 1]]);
      if (l > 0) spread(l, bound, everywhere);
      if (l == level) break;
      const Level& up = levels_[l - 1];
      for (auto c : out.scratch_touched[l]) {
        const std::uint32_t q = levels_[l].parent[c];
        if (up.child0[q] == c && out.scratch_dist[l][c] < out.scratch_dist[l - 1][q])
          set(l - 1, q, out.scratch_dist[l][c]);
      }
    }
    if (level == 0) {  // all pairs: one relaxation through the matrix
      const std::size_t np = levels_[0].centre.size();
      std::vector<std::pair<std::uint32_t, double>> seeds;
      for (auto q : out.scratch_touched[0]) seeds.emplace_back(q, out.scratch_dist[0][q]);
      for (const auto& [s0, d0] : seeds)
        for (std::uint32_t q = 0; q < np; ++q) {
          const double d = d0 + top_matrix_[s0 * np + q];
          if (d < out.scratch_dist[0][q]) set(0, q, d);
        }
    }
  }
  // Classify: whole patches, straddling ones (refined a level down), or out.
  std::vector<std::uint32_t> straddle;
  auto classify = [&](int l, const std::vector<std::uint32_t>& candidates) {
    const Level& lv = levels_[l];
    straddle.clear();
    for (auto q : candidates) {
      const double d = out.scratch_dist[l][q];
      if (d == geo_inf || d - lv.radius[q] >= r) continue;
      if (d + lv.radius[q] < r)
        out.whole.emplace_back(l, q);
      else
        straddle.push_back(q);
    }
  };
  {
    std::vector<std::uint32_t> reached = out.scratch_touched[level];
    std::sort(reached.begin(), reached.end());
    for (auto q : reached)
      if (out.scratch_dist[level][q] < r) out.patches.push_back(q), out.distances.push_back(out.scratch_dist[level][q]);
    classify(level, reached);
  }
  // Straddling patches are replaced by their children: a child's distance comes from the
  // centres around it a level up (each patch's first child shares its centre), spread over
  // the finer kept distances within the straddling patches only.
  std::vector<char>& in_band = out.scratch_flag;  // all zero between uses
  for (int l = level; l < leaf && !straddle.empty(); ++l) {
    const Level& up = levels_[l];
    const Level& down = levels_[l + 1];
    if (in_band.size() < up.centre.size()) in_band.resize(up.centre.size(), 0);
    std::vector<std::uint32_t> marked;
    for (auto q : straddle) {
      in_band[q] = 1, marked.push_back(q);
      // The children of the patches around too: paths from inside reach the band through them,
      // and at the leaves their distances fit the gradients below.
      for (std::uint32_t i = up.adj_begin[q]; i < up.adj_begin[q + 1]; ++i)
        in_band[up.adj[i]] = 1, marked.push_back(up.adj[i]);
    }
    auto seed_child0 = [&](std::uint32_t q) {
      const double d = out.scratch_dist[l][q];
      if (d < geo_inf && d < out.scratch_dist[l + 1][up.child0[q]]) set(l + 1, up.child0[q], d);
    };
    for (auto q : straddle) {
      seed_child0(q);
      for (std::uint32_t i = up.adj_begin[q]; i < up.adj_begin[q + 1]; ++i) seed_child0(up.adj[i]);
    }
    spread(l + 1, r + max_radius(l + 1), [&](std::uint32_t c) { return in_band[down.parent[c]] != 0; });
    std::vector<std::uint32_t> children;
    for (auto q : straddle)
      for (std::uint32_t c = up.child0[q]; c < down.parent.size() && down.parent[c] == q; ++c) children.push_back(c);
    classify(l + 1, children);
    for (auto q : marked) in_band[q] = 0;
  }
  // Leaves that still straddle r, vertex by vertex. Far from v the distance is nearly linear
  // across a leaf: d(v, c) + g . (u - c), with the gradient g fitted (in the tangent plane, then
  // made unit) to the distances of the leaves around. Near v, or without enough neighbours,
  // d(v, c) + |u - v| - |c - v|, which is exact on a plane.
  const Level& lf = levels_[leaf];
  const auto& dl = out.scratch_dist[leaf];
  for (auto q : straddle) {
    const double d = dl[q];
    const auto& c = x[lf.centre[q]];
    std::array<double, 3> g{0.0, 0.0, 0.0};
    bool linear = false;
    if (d > 2 * lf.radius[q]) {
      const auto& nq = graph_.normals[lf.centre[q]];
      // A tangent basis (t1, t2) at the centre.
      std::array<double, 3> t1 =
          std::abs(nq[0]) < 0.9 ? std::array<double, 3>{0.0, -nq[2], nq[1]} : std::array<double, 3>{nq[2], 0.0, -nq[0]};
      const double l1 = std::sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]);
      if (l1 > 0) {
        for (auto& t : t1) t /= l1;
        const std::array<double, 3> t2{nq[1] * t1[2] - nq[2] * t1[1], nq[2] * t1[0] - nq[0] * t1[2],
                                       nq[0] * t1[1] - nq[1] * t1[0]};
        double a11 = 0, a12 = 0, a22 = 0, b1 = 0, b2 = 0;
        for (std::uint32_t i = lf.adj_begin[q]; i < lf.adj_begin[q + 1]; ++i) {
          const std::uint32_t a = lf.adj[i];
          if (dl[a] == geo_inf) continue;
          const auto& ca = x[lf.centre[a]];
          const std::array<double, 3> e{ca[0] - c[0], ca[1] - c[1], ca[2] - c[2]};
          const double e1 = e[0] * t1[0] + e[1] * t1[1] + e[2] * t1[2], e2 = e[0] * t2[0] + e[1] * t2[1] + e[2] * t2[2];
          a11 += e1 * e1, a12 += e1 * e2, a22 += e2 * e2, b1 += e1 * (dl[a] - d), b2 += e2 * (dl[a] - d);
        }
        const double det = a11 * a22 - a12 * a12;
        if (det > 1e-6 * (a11 + a22) * (a11 + a22)) {
          const double g1 = (a22 * b1 - a12 * b2) / det, g2 = (a11 * b2 - a12 * b1) / det;
          const double norm = std::hypot(g1, g2);
          if (norm > 0.2) {
            for (int k = 0; k < 3; ++k) g[k] = (g1 * t1[k] + g2 * t2[k]) / norm;
            linear = true;
          }
        }
      }
    }
    const double e_cv = distance3(c, xv);
    for (std::uint32_t i = lf.begin[q]; i < lf.begin[q + 1]; ++i) {
      const std::uint32_t u = order_[i];
      const double e_uv = distance3(x[u], xv);
      const double est =
          linear ? d + g[0] * (x[u][0] - c[0]) + g[1] * (x[u][1] - c[1]) + g[2] * (x[u][2] - c[2]) : d + e_uv - e_cv;
      if (std::max(e_uv, est) < r) out.partial.push_back(u);
    }
  }
  if (!out.list_vertices) return;
  for (const auto& [l, q] : out.whole)
    out.vertices.insert(out.vertices.end(), order_.begin() + levels_[l].begin[q],
                        order_.begin() + levels_[l].begin[q + 1]);
  out.vertices.insert(out.vertices.end(), out.partial.begin(), out.partial.end());
}

}  // namespace graft
