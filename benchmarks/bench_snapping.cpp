// SPDX-License-Identifier: GPL-3.0-or-later
// Snap/hand_camel: SnapPaste's puppet (Table 1: hand + camel, about 96k faces there), snap and
// merge, with hand.off and camel.off refined by two Loop subdivisions; beside
// Snap_baseline/hand_camel, the same snap with every point's transform summed over its whole
// neighbourhood vertex by vertex (no GeoTree aggregation). Snap/1M: the same scene with parts
// refined to about 1M faces (the snapping region is the same surface, with more points).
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

void run(benchmark::State& state, int hand_loops, int camel_loops, bool aggregate, bool merge) {
  const auto& p = puppet(hand_loops, camel_loops);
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
void Snap_1M(benchmark::State& s) { run(s, 4, 3, true, false); }
void Snap_1M_merge(benchmark::State& s) { run(s, 4, 3, true, true); }

}  // namespace

BENCHMARK(Snap_hand_camel)->Name("Snap/hand_camel")->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(Snap_baseline_hand_camel)->Name("Snap_baseline/hand_camel")->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(Snap_1M)->Name("Snap/1M")->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(Snap_1M_merge)->Name("Snap/1M+merge")->Unit(benchmark::kMillisecond)->Iterations(1);
