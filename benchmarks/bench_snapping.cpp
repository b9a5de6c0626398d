// SPDX-License-Identifier: GPL-3.0-or-later
// Snap/hand_camel: SnapPaste's puppet (Table 1: hand + camel, about 96k faces there), snap and
// merge, with hand.off and camel.off refined by two Loop subdivisions; beside
// Snap_baseline/hand_camel, the same snap with every point's transform summed over its whole
// neighbourhood vertex by vertex (no GeoTree aggregation).
// Snap/1M: the same scene and snapping region, the parts refined to about 1.2M faces beyond
// 4.75 loop radii of their open ends (each such face split into 16): the time should follow
// the snapping region, not the mesh. Snap/1M+merge: the same, merged.
// Snap/1M_uniform: the hand Loop-subdivided twice more and the camel once more (906k faces):
// the snapping regions are the same surface with 12 times the points.
#include "support/snap_scenes.h"

#include <graft/snapping/snap.h>

#include <benchmark/benchmark.h>

#include <map>
#include <string>

namespace {

const graft::scenes::Puppet& puppet(int hand_loops, int camel_loops) {
  static std::map<std::pair<int, int>, graft::scenes::Puppet> cache;
  auto it = cache.find({hand_loops, camel_loops});
  if (it == cache.end())
    it = cache
             .emplace(std::make_pair(hand_loops, camel_loops),
                      graft::scenes::puppet(GRAFT_SAMPLE_DATA_DIR, hand_loops, camel_loops))
             .first;
  return it->second;
}

const graft::scenes::Puppet& refined_puppet() {
  static const graft::scenes::Puppet p = graft::scenes::puppet_refined_beyond(GRAFT_SAMPLE_DATA_DIR, 2, 2, 4.75, 2);
  return p;
}

void run_on(benchmark::State& state, const graft::scenes::Puppet& p, bool aggregate, bool merge);

void run(benchmark::State& state, int hand_loops, int camel_loops, bool aggregate, bool merge) {
  run_on(state, puppet(hand_loops, camel_loops), aggregate, merge);
}

void run_on(benchmark::State& state, const graft::scenes::Puppet& p, bool aggregate, bool merge) {
  graft::SnapOptions opt;
  opt.aggregate = aggregate;
  opt.merge = merge;
  graft::SnapResult r;
  graft::SurfaceMesh oa, ob, merged;
  for (auto _ : state) r = graft::snap(p.hand, p.head, opt, oa, ob, merge ? &merged : nullptr);
  state.SetLabel(graft::to_string(r.status));
  state.counters["faces"] = static_cast<double>(p.hand.number_of_faces() + p.head.number_of_faces());
  state.counters["region_vertices"] =
      r.pairs.empty() ? 0.0 : static_cast<double>(r.pairs[0].region_vertices_a + r.pairs[0].region_vertices_b);
  state.counters["zone_vertices"] = static_cast<double>(r.zone_vertices_a + r.zone_vertices_b);
  state.counters["iterations"] = r.iterations;
  state.counters["ms_regions"] = r.ms_regions;
  state.counters["ms_correspondence"] = r.ms_correspondence;
  state.counters["ms_transforms"] = r.ms_transforms;
  state.counters["ms_merge"] = r.ms_merge;
  state.counters["mean_after_over_before"] = r.mean_before > 0 ? r.mean_after / r.mean_before : 0;
}

void Snap_hand_camel(benchmark::State& s) { run(s, 2, 2, true, true); }
void Snap_baseline_hand_camel(benchmark::State& s) { run(s, 2, 2, false, true); }
void Snap_1M(benchmark::State& s) { run_on(s, refined_puppet(), true, false); }
void Snap_1M_merge(benchmark::State& s) { run_on(s, refined_puppet(), true, true); }
void Snap_1M_uniform(benchmark::State& s) { run(s, 4, 3, true, false); }

}  // namespace

BENCHMARK(Snap_hand_camel)->Name("Snap/hand_camel")->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(Snap_baseline_hand_camel)->Name("Snap_baseline/hand_camel")->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(Snap_1M)->Name("Snap/1M")->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(Snap_1M_merge)->Name("Snap/1M+merge")->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(Snap_1M_uniform)->Name("Snap/1M_uniform")->Unit(benchmark::kMillisecond)->Iterations(1);
