// SPDX-License-Identifier: GPL-3.0-or-later
// DatabaseSearch/20: one query (a box on the cow's back, its faces removed) against 20 models
// (19 other sample meshes scaled into the cow's box, and a re-meshed, perturbed copy of the
// cow), coarse to fine over 3 levels; beside DatabaseSearch_baseline/20: the same search at
// the finest level only, every site of every model. Both on the same database, rasterized
// once before timing (as the library caches it).
#include "../tests/support/database_scenes.h"

#include <graft/applications/database.h>

#include <benchmark/benchmark.h>

#include <string>

namespace {

struct Setup {
  graft::SurfaceMesh input;
  std::array<double, 6> box{};
  graft::ModelDatabase db;
};

const Setup& setup() {
  static const Setup s = [] {
    Setup x;
    graft::SurfaceMesh cow;
    graft::read_mesh(std::string(GRAFT_SAMPLE_DATA_DIR) + "/cow.off", cow);
    const double diag = graft::scenes::diagonal(graft::scenes::box_of(cow));
    x.box = graft::scenes::box_near(cow, {-0.1, 0.4, 0.0}, 0.08 * diag);
    x.input = graft::scenes::with_hole(cow, x.box, 0.5);
    auto d = graft::scenes::sample_database(GRAFT_SAMPLE_DATA_DIR, cow, "cow", 19);
    x.db = graft::ModelDatabase(std::move(d.models), std::move(d.names));
    return x;
  }();
  return s;
}

void run(benchmark::State& state, bool coarse_to_fine) {
  const Setup& s = setup();
  graft::SearchOptions opt;
  opt.coarse_to_fine = coarse_to_fine;
  std::string chosen;
  for (auto _ : state) chosen = s.db.search(s.input, s.box, opt).name;
  state.counters["models"] = static_cast<double>(s.db.size());
  state.counters["found_the_copy"] = chosen == "cow_copy" ? 1 : 0;
}

void DatabaseSearch(benchmark::State& state) { run(state, true); }
void DatabaseSearch_baseline(benchmark::State& state) { run(state, false); }

}  // namespace

BENCHMARK(DatabaseSearch)->Name("DatabaseSearch/20")->Unit(benchmark::kMillisecond);
BENCHMARK(DatabaseSearch_baseline)->Name("DatabaseSearch_baseline/20")->Unit(benchmark::kMillisecond);
