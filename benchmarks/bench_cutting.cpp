// SPDX-License-Identifier: GPL-3.0-or-later
// StrokeCut/93k: one stroke across the cow's front leg on cow.off after two Loop subdivisions
// (92,864 faces), the cutter built beforehand, beside StrokeCut_baseline/93k: the same cut with
// the cutter (face adjacency, normals, AABB tree) built for the stroke.
#include <graft/cutting/stroke_cut.h>
#include <graft/io/read_mesh.h>

#include <CGAL/subdivision_method_3.h>
#include <benchmark/benchmark.h>

#include <algorithm>
#include <string>

namespace {

const graft::SurfaceMesh& refined_cow() {
  static const graft::SurfaceMesh m = [] {
    graft::SurfaceMesh c;
    graft::read_mesh(std::string(GRAFT_SAMPLE_DATA_DIR) + "/cow.off", c);
    CGAL::Subdivision_method_3::Loop_subdivision(c, CGAL::parameters::number_of_iterations(2));
    return c;
  }();
  return m;
}

const std::vector<std::array<double, 3>> leg_stroke{{0.126, -0.2, 0.061}, {0.126, -0.2, 0.075}, {0.126, -0.2, 0.089}};

void StrokeCut(benchmark::State& state) {
  const graft::StrokeCutter cutter(refined_cow());
  graft::StrokeCutResult r;
  for (auto _ : state) r = cutter.cut(leg_stroke);
  state.counters["faces"] = static_cast<double>(refined_cow().number_of_faces());
  state.SetLabel(std::string(graft::to_string(r.status)) + (r.message.empty() ? "" : ": " + r.message));
  state.counters["cut_length"] = r.cut_length;
  state.counters["ok"] = r.status == graft::StrokeCutStatus::cut;
  state.counters["ms_split"] = r.timings.split_ms;
  state.counters["ms_stroke"] = r.timings.stroke_ms;
  state.counters["ms_loop"] = r.timings.loop_ms;
  state.counters["ms_cut"] = r.timings.cut_ms;
  state.counters["ms_smooth"] = r.timings.smooth_ms;
  state.counters["small_part"] =
      static_cast<double>(std::min(r.parts[0].number_of_faces(), r.parts[1].number_of_faces()));
  state.counters["loop_faces"] = static_cast<double>(r.loop_faces.size());
}

void StrokeCut_baseline(benchmark::State& state) {
  graft::StrokeCutResult r;
  for (auto _ : state) {
    const graft::StrokeCutter cutter(refined_cow());
    r = cutter.cut(leg_stroke);
  }
  state.counters["cut_length"] = r.cut_length;
  state.counters["ok"] = r.status == graft::StrokeCutStatus::cut;
}

}  // namespace

BENCHMARK(StrokeCut)->Name("StrokeCut/93k")->Unit(benchmark::kMillisecond);
BENCHMARK(StrokeCut_baseline)->Name("StrokeCut_baseline/93k")->Unit(benchmark::kMillisecond);
