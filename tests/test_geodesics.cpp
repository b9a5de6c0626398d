// SPDX-License-Identifier: GPL-3.0-or-later
// The mesh graph, bounded Dijkstra (plain and unfolded) and the GeoTree, against exact
// geodesics (CGAL's Surface_mesh_shortest_path) and brute force.
#include "test_support.h"

#include <graft/geodesics/geotree.h>
#include <graft/io/read_mesh.h>

#include <CGAL/Surface_mesh_shortest_path.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>


using namespace graft;

namespace {

SurfaceMesh load(const std::string& name) {
  SurfaceMesh m;
  read_mesh(test::sample(name).string(), m);
  return m;
}

// Exact geodesic distances from vertex `v` to every vertex (vertices in vertices(m) order).
std::vector<double> exact_distances(const SurfaceMesh& m, std::uint32_t v) {
  using Traits = CGAL::Surface_mesh_shortest_path_traits<Kernel, SurfaceMesh>;
  CGAL::Surface_mesh_shortest_path<Traits> sp(m);
  sp.add_source_point(*(m.vertices().begin() + v));
  std::vector<double> d;
  for (auto u : m.vertices()) d.push_back(sp.shortest_distance_to_source_points(u).first);
  return d;
}

// A flat square [0,1]^2 triangulated from a jittered grid: geodesics are straight lines.
test::Soup flat_patch(int cells, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  test::Soup s;
  const double h = 1.0 / cells;
  for (int j = 0; j <= cells; ++j)
    for (int i = 0; i <= cells; ++i) {
      const bool inner = i > 0 && j > 0 && i < cells && j < cells;
      s.points.push_back({h * (i + (inner ? jitter(rng) : 0)), h * (j + (inner ? jitter(rng) : 0)), 0.0});
    }
  auto id = [&](int i, int j) { return static_cast<std::size_t>(j * (cells + 1) + i); };
  for (int j = 0; j < cells; ++j)
    for (int i = 0; i < cells; ++i) {
      if ((i + j) % 2) {
        s.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
        s.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      } else {
        s.faces.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
        s.faces.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      }
    }
  return s;
}

double bbox_diagonal(const MeshGraph& g) {
  std::array<double, 3> lo = g.points[0], hi = lo;
  for (const auto& p : g.points)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
  return std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                   (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

// The mean over leaves of the largest distance from a leaf's centre to its vertices, doubled.
double leaf_diameter(const GeoTree& t) {
  const int leaf = t.levels() - 1;
  double sum = 0;
  for (std::uint32_t p = 0; p < t.patch_count(leaf); ++p) {
    double r = 0;
    const auto& c = t.graph().points[t.patch_centre(leaf, p)];
    for (auto i = t.patch_begin(leaf, p); i < t.patch_end(leaf, p); ++i) {
      const auto& x = t.graph().points[t.vertex_order()[i]];
      r = std::max(
          r, std::sqrt((x[0] - c[0]) * (x[0] - c[0]) + (x[1] - c[1]) * (x[1] - c[1]) + (x[2] - c[2]) * (x[2] - c[2])));
    }
    sum += 2 * r;
  }
  return sum / static_cast<double>(t.patch_count(leaf));
}

}  // namespace

TEST(MeshGraph, EdgesAreSymmetricAndMeasured) {
  const MeshGraph g = mesh_graph(test::to_mesh(test::cube_soup()));
  ASSERT_EQ(g.size(), 8u);
  EXPECT_EQ(g.triangles.size(), 12u);
  EXPECT_EQ(g.targets.size(), 2u * 18u);  // 12 cube edges + 6 face diagonals, both ways
  double area = 0;
  for (std::uint32_t v = 0; v < g.size(); ++v) area += g.areas[v];
  EXPECT_NEAR(area, 6.0, 1e-12);  // the cube's area, shared out among its vertices
  for (std::uint32_t v = 0; v < g.size(); ++v) {
    for (std::uint32_t a = g.offsets[v]; a < g.offsets[v + 1]; ++a) {
      const auto& p = g.points[v];
      const auto& q = g.points[g.targets[a]];
      EXPECT_NEAR(
          g.lengths[a],
          std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2])),
          1e-12);
      const std::uint32_t w = g.targets[a];
      EXPECT_TRUE(std::find(g.targets.begin() + g.offsets[w], g.targets.begin() + g.offsets[w + 1], v) !=
                  g.targets.begin() + g.offsets[w + 1]);
    }
  }
  // The triangle overload builds the same graph.
  const internal::Mesh_arrays arrays = internal::to_arrays(test::to_mesh(test::cube_soup()));
  std::vector<std::array<std::uint32_t, 3>> tris;
  for (const auto& f : arrays.faces) tris.push_back({f[0], f[1], f[2]});
  const MeshGraph t = mesh_graph(arrays.points, tris);
  EXPECT_EQ(t.points, g.points);
  EXPECT_EQ(t.offsets, g.offsets);
  EXPECT_EQ(t.targets, g.targets);
  EXPECT_EQ(t.lengths, g.lengths);
  EXPECT_EQ(t.areas, g.areas);
  EXPECT_EQ(t.triangles, g.triangles);
  EXPECT_EQ(t.vertex_triangles, g.vertex_triangles);
  test::expect_error([&] { mesh_graph({}, {}); }, ErrorCategory::invalid_mesh, {"no vertices"});
  test::expect_error([&] { mesh_graph({{0, 0, 0}}, {{0, 1, 2}}); }, ErrorCategory::invalid_mesh, {"does not exist"});
  internal::Mesh_arrays bad;
  test::expect_error([&] { mesh_graph(bad); }, ErrorCategory::invalid_mesh, {"no vertices"});
  bad.points = {{0, 0, 0}, {1, 0, std::nan("")}, {0, 1, 0}};
  bad.faces = {{0, 1, 2}};
  test::expect_error([&] { mesh_graph(bad); }, ErrorCategory::invalid_mesh, {"NaN"});
}

TEST(BoundedDijkstra, UnfoldingFollowsStraightLinesOnAPlane) {
  const MeshGraph g = mesh_graph(test::to_mesh(flat_patch(40, 7)));
  BoundedDijkstra plain(g), unfolded(g, true);
  const std::uint32_t source = 20 * 41 + 20;  // the middle vertex
  plain.run({{source, 0.0}}, 10.0);
  unfolded.run({{source, 0.0}}, 10.0);
  double worst_plain = 0, worst_unfolded = 0;
  const auto& s = g.points[source];
  for (std::uint32_t v = 0; v < g.size(); ++v) {
    const auto& p = g.points[v];
    const double e = std::hypot(p[0] - s[0], p[1] - s[1]);
    if (e < 0.1) continue;
    EXPECT_GE(unfolded.distance(v), e * (1 - 1e-9));  // never shorter than the straight line
    worst_plain = std::max(worst_plain, plain.distance(v) / e - 1);
    worst_unfolded = std::max(worst_unfolded, unfolded.distance(v) / e - 1);
  }
  EXPECT_LT(worst_unfolded, 0.04);
  for (std::size_t i = 1; i < unfolded.settled().size(); ++i)  // settled in order of distance
    EXPECT_LE(unfolded.distance(unfolded.settled()[i - 1]), unfolded.distance(unfolded.settled()[i]));
  EXPECT_GT(worst_plain, 0.05);  // what the unfolding buys
  // Bounded: nothing beyond the radius is settled, everything within it is.
  unfolded.run({{source, 0.0}}, 0.2);
  for (std::uint32_t v = 0; v < g.size(); ++v) {
    const auto& p = g.points[v];
    if (unfolded.distance(v) < BoundedDijkstra::infinity) EXPECT_LE(unfolded.distance(v), 0.2);
    if (std::hypot(p[0] - s[0], p[1] - s[1]) < 0.18) EXPECT_LT(unfolded.distance(v), 0.2);
  }
  test::expect_error([&] { unfolded.run({{99999, 0.0}}, 1.0); }, ErrorCategory::invalid_argument, {"out of range"});
}

namespace {
// Mean relative errors against CGAL's exact geodesics from 4 random sources, over every other
// vertex: of BoundedDijkstra with unfolding (`unfolded`) and of plain Dijkstra on the edges
// (`plain`, signed: it is never shorter).
struct GeodesicErrors {
  double unfolded = 0, plain = 0, plain_shorter = 0;
};
GeodesicErrors geodesic_errors(const char* name) {
  const SurfaceMesh m = load(name);
  const MeshGraph g = mesh_graph(m);
  BoundedDijkstra unfolded(g, true), plain(g);
  std::mt19937 rng(11);
  GeodesicErrors e;
  long count = 0;
  for (int s = 0; s < 4; ++s) {
    const std::uint32_t v = rng() % g.size();
    const std::vector<double> exact = exact_distances(m, v);
    unfolded.run({{v, 0.0}}, BoundedDijkstra::infinity);
    plain.run({{v, 0.0}}, BoundedDijkstra::infinity);
    for (std::uint32_t u = 0; u < g.size(); ++u) {
      if (exact[u] <= 0) continue;
      EXPECT_LT(unfolded.distance(u), BoundedDijkstra::infinity) << "vertex " << u << " not reached";
      e.unfolded += std::abs(unfolded.distance(u) / exact[u] - 1);
      e.plain += plain.distance(u) / exact[u] - 1;
      e.plain_shorter = std::max(e.plain_shorter, 1 - plain.distance(u) / exact[u]);
      ++count;
    }
  }
  EXPECT_GT(count, 1000);
  e.unfolded /= static_cast<double>(count);
  e.plain /= static_cast<double>(count);
  std::printf("%s: unfolded mean error %.3f%%, plain Dijkstra %.2f%% long\n", name, 100 * e.unfolded, 100 * e.plain);
  return e;
}
}  // namespace

// The README's figures (geodesics row, measured 2026-12-21 from these 4 sources): with
// fast-marching updates the mean error against CGAL's exact geodesics is 0.63% on camel and
// 0.94% on cow (held below 0.7% and 1%), where plain Dijkstra is 5-8% long (5.0% and 7.2%).
TEST(BoundedDijkstra, UnfoldingIsCloseToExactGeodesics) {
  const GeodesicErrors camel = geodesic_errors("camel.off");
  EXPECT_LT(camel.unfolded, 0.007);
  EXPECT_GT(camel.plain, 0.045);
  EXPECT_LT(camel.plain, 0.08);
  EXPECT_LT(camel.plain_shorter, 1e-6);  // a path along the edges is never shorter than the geodesic
  const GeodesicErrors cow = geodesic_errors("cow.off");
  EXPECT_LT(cow.unfolded, 0.010);
  EXPECT_GT(cow.plain, 0.045);
  EXPECT_LT(cow.plain, 0.08);
  EXPECT_LT(cow.plain_shorter, 1e-6);
}

TEST(GeoTree, NeighbourhoodsMatchExactGeodesics) {
  const SurfaceMesh m = load("camel.off");
  const GeoTree tree(mesh_graph(m));
  ASSERT_GE(tree.levels(), 2);
  const double leaf = leaf_diameter(tree);
  std::mt19937 rng(5);
  GeoNeighbourhood nb;
  // Radii from one to six leaf diameters (the camel's leaves span ~7% of its bounding-box
  // diagonal), so that some queries are answered at the leaves and some a level up.
  const std::vector<double> factors{1, 2, 3, 6};
  std::vector<double> recall(factors.size(), 0), precision(factors.size(), 0);
  double worst = 1;
  const int sources = 8;
  for (int s = 0; s < sources; ++s) {
    const std::uint32_t v = rng() % tree.size();
    const std::vector<double> exact = exact_distances(m, v);
    for (std::size_t k = 0; k < factors.size(); ++k) {
      const double r = factors[k] * leaf;
      tree.query(v, r, nb);
      std::set<std::uint32_t> got(nb.vertices.begin(), nb.vertices.end());
      ASSERT_EQ(got.size(), nb.vertices.size()) << "a vertex listed twice";
      std::size_t truth = 0, hit = 0;
      for (std::uint32_t u = 0; u < tree.size(); ++u)
        if (exact[u] < r) ++truth, hit += got.count(u);
      ASSERT_GT(truth, 0u);
      recall[k] += double(hit) / truth / sources;
      precision[k] += double(hit) / std::max<std::size_t>(1, got.size()) / sources;
      worst = std::min({worst, double(hit) / truth, double(hit) / std::max<std::size_t>(1, got.size())});
      EXPECT_TRUE(got.count(v));
    }
  }
  for (std::size_t k = 0; k < factors.size(); ++k) {
    std::printf("radius %.0f leaf diameters: recall %.3f precision %.3f\n", factors[k], recall[k], precision[k]);
    // Within one leaf of r the answer is decided patch by patch: the finer the radius, the
    // larger that share. From two leaf diameters on, 95% both ways.
    EXPECT_GE(recall[k], factors[k] >= 2 ? 0.95 : 0.9) << "radius " << factors[k] << " leaf diameters";
    EXPECT_GE(precision[k], 0.95) << "radius " << factors[k] << " leaf diameters";
  }
  EXPECT_GE(worst, 0.8);
}

TEST(GeoTree, PatchesAreOfSimilarAreaAndNested) {
  const GeoTree tree(mesh_graph(load("armadillo.off")));
  ASSERT_GE(tree.levels(), 3);
  const auto& g = tree.graph();
  for (int l = 0; l < tree.levels(); ++l) {
    std::vector<double> area;
    for (std::uint32_t p = 0; p < tree.patch_count(l); ++p) {
      double a = 0;
      for (auto i = tree.patch_begin(l, p); i < tree.patch_end(l, p); ++i) a += g.areas[tree.vertex_order()[i]];
      area.push_back(a);
      const auto kept = tree.patch_neighbours(l, p);
      for (std::size_t i = 1; i < kept.size(); ++i) EXPECT_LE(kept[i - 1].second, kept[i].second);  // nearest first
      // The centre is in its patch; a patch's vertices are in its parent.
      const std::uint32_t c = tree.patch_centre(l, p);
      EXPECT_EQ(tree.patch_of(l, c), p);
      if (l > 0) {
        const std::uint32_t up = tree.parent(l, p);
        EXPECT_GE(tree.patch_begin(l, p), tree.patch_begin(l - 1, up));
        EXPECT_LE(tree.patch_end(l, p), tree.patch_end(l - 1, up));
      }
    }
    std::sort(area.begin(), area.end());
    const double median = area[area.size() / 2];
    std::size_t within = 0;
    for (double a : area) within += a >= median / 3 && a <= median * 3;
    EXPECT_GE(double(within) / area.size(), 0.9) << "level " << l;  // 90% within 3x of the median
    EXPECT_LE(area.back() / area.front(), 20.0) << "level " << l;
  }
  std::vector<char> seen(tree.size(), 0);
  for (auto v : tree.vertex_order()) seen[v]++;
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), static_cast<long>(tree.size()));
}

TEST(GeoTree, FollowsCreasesWithAnisotropy) {
  const MeshGraph g = mesh_graph(load("fandisk.off"));
  auto spread = [&](double anisotropy) {  // mean 1 - cos between vertex and leaf mean normals
    GeoTreeOptions o;
    o.anisotropy = anisotropy;
    const GeoTree t(g, o);
    const int leaf = t.levels() - 1;
    double sum = 0;
    for (std::uint32_t p = 0; p < t.patch_count(leaf); ++p) {
      std::array<double, 3> n{0, 0, 0};
      for (auto i = t.patch_begin(leaf, p); i < t.patch_end(leaf, p); ++i)
        for (int k = 0; k < 3; ++k) n[k] += g.areas[t.vertex_order()[i]] * g.normals[t.vertex_order()[i]][k];
      const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      for (auto i = t.patch_begin(leaf, p); i < t.patch_end(leaf, p); ++i) {
        const auto& nv = g.normals[t.vertex_order()[i]];
        sum += g.areas[t.vertex_order()[i]] * (1 - (nv[0] * n[0] + nv[1] * n[1] + nv[2] * n[2]) / l);
      }
    }
    return sum;
  };
  EXPECT_LT(spread(4.0), 0.8 * spread(0.0));
}

TEST(GeoTree, SumsOverANeighbourhoodMatchBruteForce) {
  const GeoTree tree(mesh_graph(load("elephant.off")));
  const std::vector<PointMoments> per_vertex = tree.vertex_moments();
  const std::vector<PointMoments> sums = tree.patch_sums(per_vertex);
  GeoNeighbourhood nb;
  std::mt19937 rng(2);
  for (int q = 0; q < 50; ++q) {
    const std::uint32_t v = rng() % tree.size();
    tree.query(v, 0.05 + 0.3 * (rng() % 100) / 100.0, nb);
    const PointMoments fast = tree.sum(nb, per_vertex, sums);
    PointMoments slow;
    for (auto u : nb.vertices) slow += per_vertex[u];
    EXPECT_DOUBLE_EQ(fast.weight, static_cast<double>(nb.vertices.size()));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(fast.sum[k], slow.sum[k], 1e-9 * (1 + std::abs(slow.sum[k])));
    for (int k = 0; k < 6; ++k) EXPECT_NEAR(fast.outer[k], slow.outer[k], 1e-9 * (1 + std::abs(slow.outer[k])));
  }
}

TEST(GeoTree, QueriesAtTheExtremes) {
  const SurfaceMesh m = load("elephant.off");
  const GeoTree tree(mesh_graph(m));
  GeoNeighbourhood nb;
  tree.query(10, 0.0, nb);
  EXPECT_TRUE(nb.vertices.empty());
  tree.query(10, 1e9, nb);  // the whole (connected) mesh
  EXPECT_EQ(nb.vertices.size(), tree.size());
  test::expect_error([&] { tree.query(static_cast<std::uint32_t>(tree.size()), 1.0, nb); },
                     ErrorCategory::invalid_argument, {"out of range"});
  test::expect_error([&] { tree.query(0, -1.0, nb); }, ErrorCategory::invalid_argument, {"radius"});
  test::expect_error([&] { tree.query(0, std::nan(""), nb); }, ErrorCategory::invalid_argument, {"radius"});
  GeoTreeOptions bad;
  bad.neighbours = 0;
  test::expect_error([&] { GeoTree t(mesh_graph(m), bad); }, ErrorCategory::invalid_argument, {"neighbours"});
  bad = GeoTreeOptions();
  bad.depth = 20;
  test::expect_error([&] { GeoTree t(mesh_graph(m), bad); }, ErrorCategory::invalid_argument, {"depth"});
  // A tiny mesh: one patch per vertex at most, queries still answer.
  const GeoTree cube(mesh_graph(test::to_mesh(test::cube_soup())));
  cube.query(0, 10.0, nb);
  EXPECT_EQ(nb.vertices.size(), 8u);
}

TEST(GeoTree, SeveralPiecesAndIsolatedVertices) {
  // Two spheres apart, and a vertex no face uses: each piece answers on its own.
  test::Soup a = test::sphere_soup(1.0, {0, 0, 0}, 24, 48), b = test::sphere_soup(1.0, {5, 0, 0}, 24, 48);
  internal::Mesh_arrays arrays;
  for (const auto* s : {&a, &b}) {
    const std::uint32_t base = static_cast<std::uint32_t>(arrays.points.size());
    arrays.points.insert(arrays.points.end(), s->points.begin(), s->points.end());
    for (const auto& f : s->faces) {
      std::vector<std::uint32_t> poly;
      for (auto v : f) poly.push_back(base + static_cast<std::uint32_t>(v));
      arrays.faces.push_back(poly);
    }
  }
  arrays.points.push_back({10, 10, 10});
  const GeoTree tree(mesh_graph(arrays));
  GeoNeighbourhood nb;
  tree.query(0, 100.0, nb);  // everything on the first sphere, nothing else
  EXPECT_EQ(nb.vertices.size(), a.points.size());
  for (auto v : nb.vertices) EXPECT_LT(v, a.points.size());
  const std::uint32_t lonely = static_cast<std::uint32_t>(arrays.points.size() - 1);
  tree.query(lonely, 100.0, nb);
  EXPECT_EQ(nb.vertices, std::vector<std::uint32_t>{lonely});
  // The same neighbourhood object on a tree of another shape: no stale state.
  const GeoTree other(mesh_graph(load("camel.off")));
  other.query(5, 0.2, nb);
  GeoNeighbourhood fresh;
  other.query(5, 0.2, fresh);
  EXPECT_EQ(nb.vertices, fresh.vertices);
  tree.query(0, 0.5, nb);
  tree.query(0, 0.5, fresh);
  EXPECT_EQ(nb.vertices, fresh.vertices);
}

TEST(GeoTree, SameTreeForTheSameInput) {
  const MeshGraph g = mesh_graph(load("camel.off"));
  const GeoTree a(g), b(g);
  auto same = [](const GeoTree& x, const GeoTree& y) {
    EXPECT_EQ(x.vertex_order(), y.vertex_order());
    ASSERT_EQ(x.levels(), y.levels());
    for (int l = 0; l < x.levels(); ++l) {
      ASSERT_EQ(x.patch_count(l), y.patch_count(l));
      for (std::uint32_t p = 0; p < x.patch_count(l); ++p) {
        EXPECT_EQ(x.patch_centre(l, p), y.patch_centre(l, p));
        EXPECT_EQ(x.patch_neighbours(l, p), y.patch_neighbours(l, p));
      }
    }
  };
  same(a, b);
  EXPECT_GT(a.levels(), 1);
  // With 1, 2 and 4 threads: Threads.GeoTreeIsTheSameTree (test_pipelines.cpp).
}
