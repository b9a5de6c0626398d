// SPDX-License-Identifier: GPL-3.0-or-later
// MinCut/<size>: the voxel min cut of graft on the five grid sizes of the paper's Table 1,
// with weights from two rasterized real meshes (armadillo, and a copy turned by 8 degrees and
// shifted: two overlapping surfaces, constrained at the head of one and the feet of the
// other), beside MinCut_baseline/<size>: the same cut on a boost::adjacency_list built the way
// Boost's examples build one (tests/support/reference_min_cut.h).
#include "support/reference_min_cut.h"

#include <graft/composition/compose.h>
#include <graft/composition/min_cut.h>
#include <graft/composition/rasterize.h>
#include <graft/core/selection.h>
#include <graft/core/transform_mesh.h>
#include <graft/io/read_mesh.h>

#include <CGAL/Polygon_mesh_processing/bbox.h>
#include <benchmark/benchmark.h>

#include <map>
#include <string>

namespace {

struct Pair {
  graft::SurfaceMesh a, b;
  std::vector<std::size_t> keep_a, keep_b;
  CGAL::Bbox_3 box;
};

const Pair& armadillo_pair() {
  static const Pair p = [] {
    Pair q;
    graft::read_mesh(std::string(GRAFT_SAMPLE_DATA_DIR) + "/armadillo.off", q.a);
    q.b = q.a;
    graft::transform_mesh(q.b, graft::parse_transform("rotate:0,1,0,8;translate:2,1,-1"));
    q.box = CGAL::Polygon_mesh_processing::bbox(q.a) + CGAL::Polygon_mesh_processing::bbox(q.b);
    const double y0 = q.box.ymin(), dy = q.box.ymax() - q.box.ymin();
    for (auto f : q.a.faces())
      if (q.a.point(q.a.target(q.a.halfedge(f))).y() > y0 + 0.75 * dy) q.keep_a.push_back(f.idx());
    for (auto f : q.b.faces())
      if (q.b.point(q.b.target(q.b.halfedge(f))).y() < y0 + 0.2 * dy) q.keep_b.push_back(f.idx());
    return q;
  }();
  return p;
}

// The pair rasterized into exactly nx x ny x nz cubic voxels covering the union's box.
const graft::VoxelRaster& raster(std::uint32_t nx, std::uint32_t ny, std::uint32_t nz) {
  static std::map<std::array<std::uint32_t, 3>, graft::VoxelRaster> cache;
  auto& r = cache[{nx, ny, nz}];
  if (r.bits.empty()) {
    const Pair& p = armadillo_pair();
    const double ext[3] = {p.box.xmax() - p.box.xmin(), p.box.ymax() - p.box.ymin(), p.box.zmax() - p.box.zmin()};
    const std::uint32_t dims[3] = {nx, ny, nz};
    double h = 0;
    for (int k = 0; k < 3; ++k) h = std::max(h, 1.02 * ext[k] / dims[k]);
    r.grid.h = h;
    r.grid.dims = {nx, ny, nz};
    const double lo[3] = {p.box.xmin(), p.box.ymin(), p.box.zmin()};
    for (int k = 0; k < 3; ++k) r.grid.origin[k] = lo[k] + 0.5 * ext[k] - 0.5 * h * dims[k];
    r.bits.assign(r.grid.size(), 0);
    graft::rasterize_surface(p.a, p.keep_a, graft::voxel_a, graft::voxel_keep_a, r);
    graft::rasterize_surface(p.b, p.keep_b, graft::voxel_b, graft::voxel_keep_b, r);
  }
  return r;
}

void MinCut(benchmark::State& state) {
  const auto& r = raster(state.range(0), state.range(1), state.range(2));
  graft::MinCutResult cut;
  for (auto _ : state) {
    cut = graft::min_cut(r);
    benchmark::DoNotOptimize(cut.labels.data());
  }
  state.counters["bytes_per_voxel"] = cut.bytes_per_voxel;
  state.counters["voxels"] = static_cast<double>(r.grid.size());
  state.counters["cost"] = cut.cost;
  state.counters["intersection_voxels"] = static_cast<double>(cut.kinds[2]);
}

void MinCut_baseline(benchmark::State& state) {
  const auto& r = raster(state.range(0), state.range(1), state.range(2));
  graft::test::ReferenceCut cut;
  for (auto _ : state) {
    cut = graft::test::reference_min_cut(r);
    benchmark::DoNotOptimize(cut.labels.data());
  }
  state.counters["bytes_per_voxel"] = cut.bytes_per_voxel;
  state.counters["voxels"] = static_cast<double>(r.grid.size());
  state.counters["cost"] = cut.cost;
}

// The grid sizes of Table 1.
void table1_sizes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"nx", "ny", "nz"});
  for (auto s :
       std::vector<std::array<int, 3>>{{34, 56, 26}, {84, 61, 37}, {155, 71, 142}, {104, 76, 92}, {29, 32, 29}})
    b->Args({s[0], s[1], s[2]});
}

// Compose/104x76x92: the whole composition (rasterize, cut, clip, stitch, smooth) of a cow's
// head onto a bull's body, on a grid of exactly that size (voxel side 0.01).
void Compose(benchmark::State& state) {
  static const auto input = [] {
    struct In {
      graft::SurfaceMesh cow, bull;
      std::vector<std::size_t> head, body;
    } in;
    graft::read_mesh(std::string(GRAFT_SAMPLE_DATA_DIR) + "/cow.off", in.cow);
    graft::read_mesh(std::string(GRAFT_SAMPLE_DATA_DIR) + "/bull.off", in.bull);
    in.head = graft::select_faces(in.cow, graft::parse_selection("box:0.3,-1,-1,1,1,1"));
    in.body = graft::select_faces(in.bull, graft::parse_selection("box:0,-1,-1,1,1,1"));
    graft::transform_mesh(in.bull, graft::parse_transform("mirror:1,0,0"));
    return in;
  }();
  graft::ComposeOptions opt;
  opt.volume = std::array<double, 6>{-0.52, -0.38, -0.46, 0.52, 0.38, 0.46};
  opt.voxel_size = 0.01;
  graft::ComposeResult r;
  std::size_t faces = 0;
  for (auto _ : state) {
    graft::SurfaceMesh out;
    r = graft::compose(input.cow, input.head, input.bull, input.body, opt, out);
    faces = out.number_of_faces();
  }
  state.SetLabel(std::to_string(r.grid.dims[0]) + "x" + std::to_string(r.grid.dims[1]) + "x" +
                 std::to_string(r.grid.dims[2]) + " " + graft::to_string(r.status));
  state.counters["faces"] = static_cast<double>(faces);
  state.counters["ms_rasterize"] = r.ms_rasterize;
  state.counters["ms_cut"] = r.ms_cut;
  state.counters["ms_clip"] = r.ms_clip;
  state.counters["ms_stitch"] = r.ms_stitch;
}

// Compose/default_grid: the same composition on compose()'s default grid (the models' box and a
// voxel of padding, voxel side 0.01: 102x76x92), where the models are joined exactly on the
// transition surface (with the transition volume above, the voxel clip and zipper join them).
// Compose/default_grid_surface_seam: the same without the seam's strips (seam_strip.h), the
// seam as the transition surface's own triangles: what the strips cost, in the same run.
void Compose_default_grid(benchmark::State& state, bool strips) {
  graft::SurfaceMesh cow, bull;
  graft::read_mesh(std::string(GRAFT_SAMPLE_DATA_DIR) + "/cow.off", cow);
  graft::read_mesh(std::string(GRAFT_SAMPLE_DATA_DIR) + "/bull.off", bull);
  const auto head = graft::select_faces(cow, graft::parse_selection("box:0.3,-1,-1,1,1,1"));
  const auto body = graft::select_faces(bull, graft::parse_selection("box:0,-1,-1,1,1,1"));
  graft::transform_mesh(bull, graft::parse_transform("mirror:1,0,0"));
  graft::ComposeOptions opt;
  opt.voxel_size = 0.01;
  opt.seam_strips = strips;
  graft::ComposeResult r;
  std::size_t faces = 0;
  for (auto _ : state) {
    graft::SurfaceMesh out;
    r = graft::compose(cow, head, bull, body, opt, out);
    faces = out.number_of_faces();
  }
  state.SetLabel(std::to_string(r.grid.dims[0]) + "x" + std::to_string(r.grid.dims[1]) + "x" +
                 std::to_string(r.grid.dims[2]) + " " + graft::to_string(r.status) +
                 (r.exact_seam ? " exact" : " voxel clip"));
  state.counters["faces"] = static_cast<double>(faces);
  state.counters["ms_rasterize"] = r.ms_rasterize;
  state.counters["ms_cut"] = r.ms_cut;
  state.counters["ms_clip"] = r.ms_clip;
  state.counters["ms_stitch"] = r.ms_stitch;
}

}  // namespace

BENCHMARK_CAPTURE(Compose_default_grid, strips, true)->Name("Compose/default_grid")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(Compose_default_grid, surface, false)
    ->Name("Compose/default_grid_surface_seam")
    ->Unit(benchmark::kMillisecond);
BENCHMARK(Compose)->Name("Compose/104x76x92")->Unit(benchmark::kMillisecond);
BENCHMARK(MinCut)->Apply(table1_sizes)->Unit(benchmark::kMillisecond);
BENCHMARK(MinCut_baseline)->Apply(table1_sizes)->Unit(benchmark::kMillisecond)->Iterations(1);
