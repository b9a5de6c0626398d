// SPDX-License-Identifier: GPL-3.0-or-later
// StrokeCut/93k: one stroke across the cow's front leg on cow.off after two Loop subdivisions
// (92,864 faces), the cutter built beforehand, beside StrokeCut_baseline/93k: the same cut with
// the cutter (face adjacency, normals, AABB tree) built for the stroke.
// StrokeCut/1M: three points across the camel's front leg on camel.off after three Loop
// subdivisions (1,250,304 faces), the cutter built beforehand; StrokeCut_preview/*: the same
// without building the parts (make_parts false: the sides of every face, the loop, the cut's
// length); StrokeCutterBuild/1M: building that cutter. The first cut after the build sizes the
// cutter's scratch memory: ms_first_cut, apart from the timed cuts.
#include <graft/cutting/stroke_cut.h>
#include <graft/io/read_mesh.h>

#include <CGAL/subdivision_method_3.h>
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <string>

namespace {

// A sample mesh after `iterations` Loop subdivisions.
graft::SurfaceMesh refined(const std::string& name, int iterations) {
  graft::SurfaceMesh m;
  graft::read_mesh(std::string(GRAFT_SAMPLE_DATA_DIR) + "/" + name, m);
  CGAL::Subdivision_method_3::Loop_subdivision(m, CGAL::parameters::number_of_iterations(iterations));
  return m;
}
const graft::SurfaceMesh& refined_cow() {
  static const graft::SurfaceMesh m = refined("cow.off", 2);
  return m;
}
const graft::SurfaceMesh& refined_camel() {
  static const graft::SurfaceMesh m = refined("camel.off", 3);
  return m;
}

const std::vector<std::array<double, 3>> camel_leg_stroke{
    {0.028131390135868975, -0.28304436144262995, 0.032759552571455783},
    {0.040570873463395919, -0.27774068105352284, 0.021268188949406949},
    {0.036483040958099344, -0.27606766954266637, 0.005014085362627518}};

const std::vector<std::array<double, 3>> leg_stroke{{0.126, -0.2, 0.061}, {0.126, -0.2, 0.075}, {0.126, -0.2, 0.089}};

void report(benchmark::State& state, const graft::SurfaceMesh& m, const graft::StrokeCutResult& r) {
  state.counters["faces"] = static_cast<double>(m.number_of_faces());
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
  state.counters["band_faces"] = static_cast<double>(r.band_faces);
}

// One stroke on `m` with the cutter built beforehand (parts built or not).
void cut_on(benchmark::State& state, const graft::SurfaceMesh& m, const std::vector<std::array<double, 3>>& stroke,
            bool parts) {
  const graft::StrokeCutter cutter(m);
  graft::StrokeCutOptions opt;
  opt.make_parts = parts;
  // The first cut after building the cutter sizes its scratch memory for the mesh (a stamped
  // array per stage): timed apart, the loop times the cuts after it.
  const auto t0 = std::chrono::steady_clock::now();
  graft::StrokeCutResult r = cutter.cut(stroke, opt);
  const double first = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  for (auto _ : state) r = cutter.cut(stroke, opt);
  report(state, m, r);
  state.counters["ms_first_cut"] = first;
}

void StrokeCut(benchmark::State& state) { cut_on(state, refined_cow(), leg_stroke, true); }
void StrokeCut_preview(benchmark::State& state) { cut_on(state, refined_cow(), leg_stroke, false); }
void StrokeCut_1M(benchmark::State& state) { cut_on(state, refined_camel(), camel_leg_stroke, true); }
void StrokeCut_preview_1M(benchmark::State& state) { cut_on(state, refined_camel(), camel_leg_stroke, false); }

void StrokeCutterBuild_1M(benchmark::State& state) {
  const graft::SurfaceMesh& m = refined_camel();
  for (auto _ : state) {
    graft::StrokeCutter cutter(m);
    benchmark::DoNotOptimize(&cutter);
  }
  state.counters["faces"] = static_cast<double>(m.number_of_faces());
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
BENCHMARK(StrokeCut_preview)->Name("StrokeCut_preview/93k")->Unit(benchmark::kMillisecond);
BENCHMARK(StrokeCut_1M)->Name("StrokeCut/1M")->Unit(benchmark::kMillisecond);
BENCHMARK(StrokeCut_preview_1M)->Name("StrokeCut_preview/1M")->Unit(benchmark::kMillisecond);
BENCHMARK(StrokeCutterBuild_1M)->Name("StrokeCutterBuild/1M")->Unit(benchmark::kMillisecond)->Iterations(1);
