// SPDX-License-Identifier: GPL-3.0-or-later
// Reading, inspecting and drawing meshes. Baselines: CGAL's own read_polygon_mesh (which
// neither repairs, orients outward, nor reports), and nothing for the renderer.
#include <graft/core/mesh_report.h>
#include <graft/io/read_mesh.h>
#include <graft/render/render.h>
#include <graft/render/render_mesh.h>

#include <CGAL/boost/graph/IO/polygon_mesh_io.h>

#include <benchmark/benchmark.h>

#include <string>

namespace {

std::string sample(const char* name) { return std::string(GRAFT_SAMPLE_DATA_DIR) + "/" + name; }

void ReadMesh(benchmark::State& state, const char* name) {
  for (auto _ : state) {
    graft::SurfaceMesh m;
    graft::read_mesh(sample(name), m);
    benchmark::DoNotOptimize(m.number_of_faces());
  }
}

void ReadMesh_baseline(benchmark::State& state, const char* name) {
  for (auto _ : state) {
    graft::SurfaceMesh m;
    if (!CGAL::IO::read_polygon_mesh(sample(name), m)) state.SkipWithError("CGAL could not read the file");
    benchmark::DoNotOptimize(m.number_of_faces());
  }
}

void InspectMesh(benchmark::State& state, const char* name, bool self_intersections) {
  graft::SurfaceMesh m;
  graft::read_mesh(sample(name), m);
  graft::InspectOptions opt;
  opt.self_intersections = self_intersections;
  for (auto _ : state) benchmark::DoNotOptimize(graft::inspect_mesh(m, opt).components);
  state.counters["faces"] = static_cast<double>(m.number_of_faces());
}

void Render(benchmark::State& state, const char* name) {
  graft::SurfaceMesh m;
  graft::read_mesh(sample(name), m);
  const std::vector<graft::render::RenderMesh> drawn{graft::render::to_render_mesh(m)};
  graft::render::RenderOptions opt;
  opt.size = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(graft::render::render(drawn, opt).rgb.data());
}

}  // namespace

BENCHMARK_CAPTURE(ReadMesh, armadillo, "armadillo.off")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(ReadMesh_baseline, armadillo, "armadillo.off")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(InspectMesh, armadillo, "armadillo.off", false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(InspectMesh, armadillo_self_intersections, "armadillo.off", true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(Render, armadillo, "armadillo.off")->Arg(800)->Unit(benchmark::kMillisecond);
