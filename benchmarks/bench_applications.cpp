// SPDX-License-Identifier: GPL-3.0-or-later
// The model database's search. One query (a box on the cow's back, its faces removed) against:
// - DatabaseSearch/20: 19 other sample meshes scaled into the cow's box and a re-meshed,
//   perturbed copy of the cow, searched as placed (the paper's aligned database, translation
//   only), coarse to fine; DatabaseSearch_baseline/20: the same with every model refined.
// - DatabaseSearch_turned/20: the same database with the copy turned and moved, searched in
//   any orientation.
// - DatabaseSearch_turned/200: 200 models, the 20 sample meshes each at 10 scales and
//   orientations, the copy turned among them.
// - FillHole/cow: fill_hole() on the same hole from DatabaseSearch/20's database (the search,
//   then the rim join); FillHole_compose/cow: the same with the composition only (rim_join
//   false, the repair as it was before the rim join), the baseline.
// - Restore/cow: restore() on a dent in the cow's back (the search, the cut, the rim join);
//   Restore_compose/cow: the same by the composition only.
// Every database is sampled once before timing (as the library caches it).
#include "../tests/support/database_scenes.h"

#include <graft/applications/database.h>
#include <graft/applications/repair.h>
#include <graft/core/mesh_report.h>
#include <graft/core/transform_mesh.h>

#include <benchmark/benchmark.h>

#include <string>

namespace {

struct Setup {
  graft::SurfaceMesh input, dented;
  std::array<double, 6> box{};
  graft::ModelDatabase aligned, turned, large;
};

const Setup& setup() {
  static const Setup s = [] {
    Setup x;
    graft::SurfaceMesh cow;
    graft::read_mesh(std::string(GRAFT_SAMPLE_DATA_DIR) + "/cow.off", cow);
    const double diag = graft::scenes::diagonal(graft::scenes::box_of(cow));
    x.box = graft::scenes::box_near(cow, {-0.1, 0.4, 0.0}, 0.08 * diag);
    x.input = graft::scenes::with_hole(cow, x.box, 0.5);
    x.dented = graft::scenes::dented_in_box(cow, x.box);
    auto d = graft::scenes::sample_database(GRAFT_SAMPLE_DATA_DIR, cow, "cow", 19);
    x.aligned = graft::ModelDatabase(d.models, d.names);
    const graft::Transform motion = graft::parse_transform("rotate:1,2,-1,137;translate:0.4,-2,1");
    graft::transform_mesh(d.models.back(), motion);
    x.turned = graft::ModelDatabase(d.models, d.names);
    std::vector<graft::SurfaceMesh> many;
    std::vector<std::string> names;
    for (std::size_t i = 0; i < d.models.size(); ++i)
      for (int k = 0; k < (d.names[i] == "cow_copy" ? 1 : 10); ++k) {
        graft::SurfaceMesh m = d.models[i];
        if (d.names[i] != "cow_copy")
          graft::transform_mesh(m, graft::Transform::rotation(1 + k, 2 - k, 0.5 * k, 37.0 * k)
                                       .then(graft::Transform::scaling(0.6 + 0.15 * k)));
        many.push_back(std::move(m));
        names.push_back(d.names[i] + (d.names[i] == "cow_copy" ? "" : "_" + std::to_string(k)));
      }
    while (many.size() < 200) many.push_back(many[many.size() % 10]), names.push_back("extra" + std::to_string(many.size()));
    x.large = graft::ModelDatabase(std::move(many), std::move(names));
    return x;
  }();
  return s;
}

void run(benchmark::State& state, const graft::ModelDatabase& db, bool coarse_to_fine, bool turned) {
  const Setup& s = setup();
  graft::SearchOptions opt;
  opt.coarse_to_fine = coarse_to_fine;
  opt.turned = turned;
  std::string chosen;
  for (auto _ : state) chosen = db.search(s.input, s.box, opt).name;
  state.counters["models"] = static_cast<double>(db.size());
  state.counters["found_the_copy"] = chosen == "cow_copy" ? 1 : 0;
}

void DatabaseSearch(benchmark::State& state) { run(state, setup().aligned, true, false); }
void DatabaseSearch_baseline(benchmark::State& state) { run(state, setup().aligned, false, false); }
void DatabaseSearch_turned(benchmark::State& state) { run(state, setup().turned, true, true); }
void DatabaseSearch_turned_200(benchmark::State& state) { run(state, setup().large, true, true); }

void repair_run(benchmark::State& state, bool fill, bool rim_join) {
  const Setup& s = setup();
  graft::RepairOptions opt;
  opt.rim_join = rim_join;
  graft::RepairResult r;
  graft::SurfaceMesh out;
  for (auto _ : state)
    r = fill ? graft::fill_hole(s.input, s.box, s.aligned, opt, out) : graft::restore(s.dented, s.box, s.aligned, opt, out);
  state.counters["repaired"] = r.status == graft::RepairStatus::repaired ? 1 : 0;
  state.counters["closed"] = graft::inspect_mesh(out).closed ? 1 : 0;
  state.counters["rim_join"] = r.join == "rim" ? 1 : 0;
  state.counters["curtain"] = r.join == "rim" && r.rim.join == "curtain" ? 1 : 0;  // else the zip
}

void FillHole(benchmark::State& state) { repair_run(state, true, true); }
void FillHole_compose(benchmark::State& state) { repair_run(state, true, false); }
void Restore(benchmark::State& state) { repair_run(state, false, true); }
void Restore_compose(benchmark::State& state) { repair_run(state, false, false); }

}  // namespace

BENCHMARK(FillHole)->Name("FillHole/cow")->Unit(benchmark::kMillisecond);
BENCHMARK(FillHole_compose)->Name("FillHole_compose/cow")->Unit(benchmark::kMillisecond);
BENCHMARK(Restore)->Name("Restore/cow")->Unit(benchmark::kMillisecond);
BENCHMARK(Restore_compose)->Name("Restore_compose/cow")->Unit(benchmark::kMillisecond);
BENCHMARK(DatabaseSearch)->Name("DatabaseSearch/20")->Unit(benchmark::kMillisecond);
BENCHMARK(DatabaseSearch_baseline)->Name("DatabaseSearch_baseline/20")->Unit(benchmark::kMillisecond);
BENCHMARK(DatabaseSearch_turned)->Name("DatabaseSearch_turned/20")->Unit(benchmark::kMillisecond);
BENCHMARK(DatabaseSearch_turned_200)->Name("DatabaseSearch_turned/200")->Unit(benchmark::kMillisecond);
