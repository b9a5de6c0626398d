// SPDX-License-Identifier: GPL-3.0-or-later
// GeoTreeBuild/<size> and GeoTreeQuery/<size> (500 random neighbourhoods, as vertices) beside
// GeoTreeQuery_baseline/<size>: the same 500 queries by bounded Dijkstra on the mesh edges.
// Meshes: cow.off after two Loop subdivisions (46k vertices) and fandisk_large.off after
// three (1.01M vertices). Radii: 2% to 10% of the bounding-box diagonal, seeded.
#include <graft/geodesics/geotree.h>
#include <graft/io/read_mesh.h>

#include <CGAL/subdivision_method_3.h>
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <random>
#include <string>

namespace {

struct Case {
  graft::MeshGraph graph;
  std::vector<std::pair<std::uint32_t, double>> queries;  // (vertex, radius)
};

const Case& mesh_case(const std::string& name, int loops) {
  static std::map<std::string, Case> cases;
  auto it = cases.find(name);
  if (it != cases.end()) return it->second;
  graft::SurfaceMesh m;
  graft::read_mesh(std::string(GRAFT_SAMPLE_DATA_DIR) + "/" + name, m);
  CGAL::Subdivision_method_3::Loop_subdivision(m, CGAL::parameters::number_of_iterations(loops));
  Case c;
  c.graph = graft::mesh_graph(m);
  std::array<double, 3> lo = c.graph.points[0], hi = lo;
  for (const auto& p : c.graph.points)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
  const double diag = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                (hi[2] - lo[2]) * (hi[2] - lo[2]));
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> r(0.02 * diag, 0.1 * diag);
  for (int q = 0; q < 500; ++q) c.queries.emplace_back(static_cast<std::uint32_t>(rng() % c.graph.size()), r(rng));
  return cases.emplace(name, std::move(c)).first->second;
}

const graft::GeoTree& tree_of(const Case& c) {
  static std::map<const Case*, graft::GeoTree> trees;
  auto it = trees.find(&c);
  if (it == trees.end()) it = trees.emplace(&c, graft::GeoTree(c.graph)).first;
  return it->second;
}

void GeoTreeBuild(benchmark::State& state, const char* name, int loops) {
  const Case& c = mesh_case(name, loops);
  std::size_t patches = 0;
  for (auto _ : state) {
    const graft::GeoTree t(c.graph);
    patches = t.patch_count(t.levels() - 1);
    benchmark::DoNotOptimize(patches);
  }
  state.counters["vertices"] = static_cast<double>(c.graph.size());
  state.counters["leaves"] = static_cast<double>(patches);
}

void GeoTreeQuery(benchmark::State& state, const char* name, int loops) {
  const Case& c = mesh_case(name, loops);
  const graft::GeoTree& t = tree_of(c);
  graft::GeoNeighbourhood nb;
  std::size_t answered = 0;
  for (auto _ : state) {
    answered = 0;
    for (const auto& [v, r] : c.queries) {
      t.query(v, r, nb);
      answered += nb.vertices.size();
    }
    benchmark::DoNotOptimize(answered);
  }
  state.counters["vertices_per_query"] = static_cast<double>(answered) / 500.0;
}

void GeoTreeQuery_baseline(benchmark::State& state, const char* name, int loops) {
  const Case& c = mesh_case(name, loops);
  graft::BoundedDijkstra dijkstra(c.graph);
  std::size_t answered = 0;
  for (auto _ : state) {
    answered = 0;
    for (const auto& [v, r] : c.queries) answered += dijkstra.run({{v, 0.0}}, r);
    benchmark::DoNotOptimize(answered);
  }
  state.counters["vertices_per_query"] = static_cast<double>(answered) / 500.0;
}

}  // namespace

BENCHMARK_CAPTURE(GeoTreeBuild, 46k, "cow.off", 2)->Name("GeoTreeBuild/46k")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(GeoTreeQuery, 46k, "cow.off", 2)->Name("GeoTreeQuery/46k")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(GeoTreeQuery_baseline, 46k, "cow.off", 2)
    ->Name("GeoTreeQuery_baseline/46k")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(GeoTreeBuild, 1M, "fandisk_large.off", 3)
    ->Name("GeoTreeBuild/1M")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(GeoTreeQuery, 1M, "fandisk_large.off", 3)->Name("GeoTreeQuery/1M")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(GeoTreeQuery_baseline, 1M, "fandisk_large.off", 3)
    ->Name("GeoTreeQuery_baseline/1M")
    ->Unit(benchmark::kMillisecond);
