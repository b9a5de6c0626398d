// SPDX-License-Identifier: GPL-3.0-or-later
// What every pipeline promises beyond its own results: the same output with 1, 2 and 4
// threads, a prompt and clean stop when the progress callback cancels, and each documented
// status produced by an input made for it (see status_coverage.txt).
#include "support/compose_scenes.h"
#include "support/database_scenes.h"
#include "support/pipeline_checks.h"
#include "support/snap_scenes.h"
#include "test_support.h"

#include <graft/applications/database.h>
#include <graft/applications/repair.h>
#include <graft/composition/compose.h>
#include <graft/composition/min_cut.h>
#include <graft/composition/rasterize.h>
#include <graft/core/mesh_report.h>
#include <graft/core/selection.h>
#include <graft/core/transform_mesh.h>
#include <graft/cutting/stroke_cut.h>
#include <graft/geodesics/geotree.h>
#include <graft/io/read_mesh.h>
#include <graft/registration/align.h>
#include <graft/snapping/snap.h>

#include <CGAL/Polygon_mesh_processing/bbox.h>

#include <cmath>
#include <memory>

namespace graft::test {
namespace {

constexpr double pi = 3.14159265358979323846;

SurfaceMesh load(const char* name) {
  SurfaceMesh m;
  read_mesh(sample(name), m);
  return m;
}

// Two soups as one (the second's indices shifted).
Soup joined(Soup a, const Soup& b) {
  const std::size_t base = a.points.size();
  a.points.insert(a.points.end(), b.points.begin(), b.points.end());
  for (auto f : b.faces) {
    for (auto& v : f) v += base;
    a.faces.push_back(f);
  }
  return a;
}

void append(std::vector<double>& d, const std::vector<double>& more) { d.insert(d.end(), more.begin(), more.end()); }
void append(std::vector<double>& d, const Transform& t) { d.insert(d.end(), t.matrix().begin(), t.matrix().end()); }
// A registration's result as numbers: its transform (12), rms, fitness, iterations.
template <class R>
std::vector<double> registration_figures(const R& r) {
  std::vector<double> d;
  append(d, r.transform);
  d.push_back(r.rms);
  d.push_back(r.fitness);
  d.push_back(r.iterations);
  return d;
}

// Two tori of the same shape, one shifted and meshed differently: they cross everywhere.
// The cow and the bull of the README's example: the cow's head on the bull's rear.
struct CowBull {
  SurfaceMesh cow = load("cow.off"), bull = load("bull.off");
  std::vector<std::size_t> head, body;
  CowBull() {
    head = select_faces(cow, parse_selection("box:0.3,-1,-1,1,1,1"));
    body = select_faces(bull, parse_selection("box:0,-1,-1,1,1,1"));
    transform_mesh(bull, parse_transform("mirror:1,0,0"));
  }
};

// The cow split across x at its middle into two parts sharing a band; the rear part turned a
// little (the snapping tests' scene).
struct SplitCow {
  SurfaceMesh lower, upper;
  SplitCow() {
    const SurfaceMesh cow = load("cow.off");
    const auto b = CGAL::Polygon_mesh_processing::bbox(cow);
    const double x0 = 0.5 * (b.xmin() + b.xmax()), d = 0.06 * (b.xmax() - b.xmin());
    lower = scenes::faces_where(cow, [&](const Point_3& c) { return c.x() < x0 + d; });
    upper = scenes::faces_where(cow, [&](const Point_3& c) { return c.x() > x0 - d; });
    scenes::move(upper, Transform::rotation(0.3, 1, 0.2, 3, {x0 + 0.25, 0.5 * (b.ymin() + b.ymax()), 0}));
  }
};

// The stroke across the cow's front leg of the README's `graft cut` example.
const std::vector<std::array<double, 3>> leg_stroke{{0.128, -0.2, 0.061}, {0.128, -0.2, 0.075}, {0.128, -0.2, 0.089}};

}  // namespace

// ---------------------------------------------------------------------------------------------
// The same output with 1, 2 and 4 threads.

TEST(Threads, ComposeGivesTheSameMesh) {
  GRAFT_SKIP_WITHOUT_TBB();
  const CowBull s;
  ComposeOptions opt;
  opt.resolution = 64;
  const auto d = expect_same_with_1_2_4_threads([&] {
    SurfaceMesh out;
    const ComposeResult r = compose(s.cow, s.head, s.bull, s.body, opt, out);
    EXPECT_EQ(r.status, ComposeStatus::composed) << r.message;
    std::vector<double> d = mesh_data(out);
    for (auto o : r.face_origin) d.push_back(static_cast<double>(o));
    d.push_back(r.cut_cost);
    return d;
  });
  EXPECT_GT(d[1], 5000);  // faces: both models are in it
}

TEST(Threads, RasterizeGivesTheSameBits) {
  GRAFT_SKIP_WITHOUT_TBB();
  const SurfaceMesh m = load("armadillo.off");
  const auto b = CGAL::Polygon_mesh_processing::bbox(m);
  VoxelRaster empty;
  empty.grid.h = (b.xmax() - b.xmin()) / 100;
  empty.grid.origin = {b.xmin() - empty.grid.h, b.ymin() - empty.grid.h, b.zmin() - empty.grid.h};
  for (int k = 0; k < 3; ++k)
    empty.grid.dims[k] = static_cast<std::uint32_t>(std::ceil((b.max(k) - b.min(k)) / empty.grid.h)) + 2;
  empty.bits.assign(empty.grid.size(), 0);
  const auto keep = faces_where(m, [&](const Point_3& p) { return p.y() > 0.5 * (b.ymin() + b.ymax()); });
  const auto d = expect_same_with_1_2_4_threads([&] {
    VoxelRaster r = empty;
    rasterize_surface(m, keep, voxel_a, voxel_keep_a, r);
    return std::vector<double>(r.bits.begin(), r.bits.end());
  });
  std::size_t marked = 0, kept = 0;
  for (double x : d) marked += x != 0, kept += (static_cast<int>(x) & voxel_keep_a) != 0;
  EXPECT_GT(marked, 10000u);
  EXPECT_GT(kept, 1000u);
  EXPECT_LT(kept, marked);
}

TEST(Threads, AlignGivesTheSameTransform) {
  GRAFT_SKIP_WITHOUT_TBB();
  const SurfaceMesh a = load("camel.off");
  const Transform t = parse_transform("rotate:1,2,3,140;translate:0.3,-0.2,0.5");
  const SurfaceMesh b = transformed_copy(a, t);
  const auto head = select_faces(a, parse_selection("sphere:0,0.39,0.5,0.2"));
  const auto d = expect_same_with_1_2_4_threads([&] {
    const AlignResult r = align_parts(a, head, b, head);
    EXPECT_TRUE(r.converged);
    return registration_figures(r);
  });
  // And it is the right one: t then the result is the identity.
  Transform::Matrix m;
  std::copy(d.begin(), d.begin() + 12, m.begin());
  const Transform back = t.then(Transform::from_matrix(m));
  for (const auto& p : std::vector<std::array<double, 3>>{{0, 0.39, 0.5}, {0.1, -0.3, -0.4}}) {
    const auto q = back.apply(p);
    EXPECT_NEAR(q[0], p[0], 1e-3);
    EXPECT_NEAR(q[1], p[1], 1e-3);
    EXPECT_NEAR(q[2], p[2], 1e-3);
  }
}

TEST(Threads, IcpGivesTheSameTransform) {
  GRAFT_SKIP_WITHOUT_TBB();
  const SurfaceMesh a = load("elephant.off");
  const SurfaceMesh b = transformed_copy(a, parse_transform("rotate:1,1,0,8;translate:0.02,0.01,0"));
  IcpOptions opt;
  opt.max_correspondence_distance = 0.2;
  opt.max_iterations = 50;
  const auto d = expect_same_with_1_2_4_threads([&] {
    const IcpResult r = icp_meshes(a, b, Transform(), opt);
    EXPECT_TRUE(r.converged);
    EXPECT_LT(r.rms, 1e-4);
    return registration_figures(r);
  });
  EXPECT_GT(d[14], 1);  // iterations
}

TEST(Threads, GeoTreeIsTheSameTree) {
  GRAFT_SKIP_WITHOUT_TBB();
  const MeshGraph g = mesh_graph(load("camel.off"));
  const auto d = expect_same_with_1_2_4_threads([&] {
    const GeoTree t(g);
    std::vector<double> d(t.vertex_order().begin(), t.vertex_order().end());
    d.push_back(t.levels());
    for (int l = 0; l < t.levels(); ++l) {
      d.push_back(t.patch_count(l));
      for (std::uint32_t p = 0; p < t.patch_count(l); ++p) {
        d.push_back(t.patch_centre(l, p));
        for (const auto& [q, dist] : t.patch_neighbours(l, p)) d.push_back(q), d.push_back(dist);
      }
    }
    GeoNeighbourhood nb;
    t.query(100, 0.2, nb);
    d.insert(d.end(), nb.vertices.begin(), nb.vertices.end());
    return d;
  });
  EXPECT_GT(d.size(), g.size() + 100);
}

TEST(Threads, SnapGivesTheSameMeshes) {
  GRAFT_SKIP_WITHOUT_TBB();
  const SplitCow s;
  const auto d = expect_same_with_1_2_4_threads([&] {
    SurfaceMesh oa, ob, merged;
    const SnapResult r = snap(s.lower, s.upper, SnapOptions(), oa, ob, &merged);
    EXPECT_EQ(r.status, SnapStatus::snapped) << r.message;
    std::vector<double> d = mesh_data(oa);
    append(d, mesh_data(ob));
    append(d, mesh_data(merged));
    d.push_back(r.mean_after);
    return d;
  });
  EXPECT_GT(d.size(), 3 * s.lower.number_of_vertices());
}

// Runs of one process give the same output whatever the heap holds: CGAL 5.5's corefinement and
// self-intersection search rank boxes by their memory addresses, so the order of what they
// produce changes with the heap unless the pipeline puts it in an order of its own. Each run
// here follows allocations of another size.
TEST(Determinism, RepeatedRunsGiveTheSameMeshes) {
  auto runs = [](auto&& f) {
    std::vector<std::vector<double>> d;
    for (int k = 0; k < 4; ++k) {
      std::vector<std::unique_ptr<char[]>> churn;
      for (int i = 0; i < 50 * (k + 1); ++i) churn.emplace_back(new char[64 + 997 * ((i * 7 + k) % 13)]);
      d.push_back(f());
    }
    for (int k = 1; k < 4; ++k) EXPECT_TRUE(d[k] == d[0]) << "run " << k << " differs from run 0";
    return d[0];
  };
  const Tori t;
  const auto c = runs([&] {
    ComposeOptions opt;
    opt.resolution = 48;
    SurfaceMesh out;
    EXPECT_EQ(compose(t.a, t.left_a(), t.b, t.right_b(), opt, out).status, ComposeStatus::composed);
    return mesh_data(out);
  });
  EXPECT_GT(c.size(), 1000u);
  const SplitCow s;
  const auto m = runs([&] {
    SurfaceMesh oa, ob, merged;
    EXPECT_EQ(snap(s.lower, s.upper, SnapOptions(), oa, ob, &merged).status, SnapStatus::snapped);
    return mesh_data(merged);
  });
  EXPECT_GT(m.size(), 1000u);
}

// ---------------------------------------------------------------------------------------------
// Cancelling through the progress callback at the first, a middle and the last report.

TEST(Cancel, Compose) {
  const Tori t;
  expect_cancellable("compose", [&](ProgressCallback cb) {
    ComposeOptions opt;
    opt.resolution = 48;
    opt.progress = std::move(cb);
    SurfaceMesh out;
    const ComposeResult r = compose(t.a, t.left_a(), t.b, t.right_b(), opt, out);
    Outcome o;
    o.cancelled = r.status == ComposeStatus::cancelled;
    if (!o.cancelled) EXPECT_EQ(r.status, ComposeStatus::composed) << r.message;
    o.empty = out.is_empty();
    o.data = mesh_data(out);
    return o;
  });
}

TEST(Cancel, ComposeWithoutStitching) {
  const Tori t;
  expect_cancellable("compose --no-stitch", [&](ProgressCallback cb) {
    ComposeOptions opt;
    opt.resolution = 48;
    opt.stitch = false;
    opt.progress = std::move(cb);
    SurfaceMesh out_a, out_b;
    const ComposeResult r = compose(t.a, t.left_a(), t.b, t.right_b(), opt, out_a, &out_b);
    Outcome o;
    o.cancelled = r.status == ComposeStatus::cancelled;
    o.empty = out_a.is_empty() && out_b.is_empty();
    o.data = mesh_data(out_a);
    append(o.data, mesh_data(out_b));
    return o;
  });
}

TEST(Cancel, Align) {
  const SurfaceMesh a = load("camel.off");
  const SurfaceMesh b = transformed_copy(a, parse_transform("rotate:1,2,3,140;translate:0.3,-0.2,0.5"));
  const auto head = select_faces(a, parse_selection("sphere:0,0.39,0.5,0.2"));
  expect_cancellable("align_parts", [&](ProgressCallback cb) {
    AlignOptions opt;
    opt.progress = std::move(cb);
    const AlignResult r = align_parts(a, head, b, head, opt);
    Outcome o;
    o.cancelled = r.cancelled;
    if (o.cancelled) EXPECT_FALSE(r.converged);
    if (o.cancelled) EXPECT_EQ(r.status, AlignStatus::cancelled);
    o.empty = r.cancelled;  // align writes nothing; its transform is not to be used when cancelled
    append(o.data, r.transform);
    o.data.push_back(r.rms);
    return o;
  });
}

TEST(Cancel, Icp) {
  const SurfaceMesh a = load("elephant.off");
  const SurfaceMesh b = transformed_copy(a, parse_transform("rotate:1,1,0,8;translate:0.02,0.01,0"));
  int full_iterations = 0;
  expect_cancellable("icp", [&](ProgressCallback cb) {
    IcpOptions opt;
    opt.max_correspondence_distance = 0.2;
    opt.max_iterations = 50;
    opt.progress = std::move(cb);
    const IcpResult r = icp_meshes(a, b, Transform(), opt);
    Outcome o;
    o.cancelled = r.cancelled;
    if (r.cancelled) {
      EXPECT_FALSE(r.converged);
      EXPECT_LT(r.iterations, full_iterations);  // it stopped early
    } else {
      full_iterations = r.iterations;
    }
    o.empty = r.cancelled;
    append(o.data, r.transform);
    o.data.push_back(r.rms);
    return o;
  });
}

TEST(Cancel, Snap) {
  const SplitCow s;
  expect_cancellable("snap", [&](ProgressCallback cb) {
    SnapOptions opt;
    opt.progress = std::move(cb);
    SurfaceMesh oa, ob, merged;
    const SnapResult r = snap(s.lower, s.upper, opt, oa, ob, &merged);
    Outcome o;
    o.cancelled = r.status == SnapStatus::cancelled;
    if (!o.cancelled) EXPECT_EQ(r.status, SnapStatus::snapped) << r.message;
    o.empty = oa.is_empty() && ob.is_empty() && merged.is_empty();
    o.data = mesh_data(oa);
    append(o.data, mesh_data(ob));
    append(o.data, mesh_data(merged));
    return o;
  });
}

TEST(Cancel, StrokeCut) {
  const StrokeCutter cutter(load("cow.off"));
  expect_cancellable("cut", [&](ProgressCallback cb) {
    StrokeCutOptions opt;
    opt.progress = std::move(cb);
    const StrokeCutResult r = cutter.cut(leg_stroke, opt);
    Outcome o;
    o.cancelled = r.status == StrokeCutStatus::cancelled;
    if (!o.cancelled) EXPECT_EQ(r.status, StrokeCutStatus::cut) << r.message;
    o.empty = r.parts[0].is_empty() && r.parts[1].is_empty();
    o.data = mesh_data(r.parts[0]);
    append(o.data, mesh_data(r.parts[1]));
    return o;
  });
}

TEST(Cancel, GeoTreeBuild) {
  const MeshGraph g = mesh_graph(load("camel.off"));
  expect_cancellable("GeoTree", [&](ProgressCallback cb) {
    return outcome_or_cancelled([&] {
      GeoTreeOptions opt;
      opt.progress = std::move(cb);
      const GeoTree t(g, opt);
      Outcome o;
      o.empty = false;
      o.data.assign(t.vertex_order().begin(), t.vertex_order().end());
      for (std::uint32_t p = 0; p < t.patch_count(t.levels() - 1); ++p) o.data.push_back(t.patch_centre(t.levels() - 1, p));
      return o;
    });
  });
}

namespace {
struct RepairScene {
  SurfaceMesh cow = load("cow.off");
  std::array<double, 6> box;
  ModelDatabase db;
  RepairScene() {
    box = scenes::box_near(cow, {-0.1, 0.4, 0.0}, 0.08 * scenes::diagonal(scenes::box_of(cow)));
    auto d = scenes::sample_database(GRAFT_SAMPLE_DATA_DIR, cow, "cow", 1);
    db = ModelDatabase(std::move(d.models), std::move(d.names));
  }
};
const RepairScene& repair_scene() {
  static const RepairScene s;
  return s;
}
Outcome repair_outcome(const RepairResult& r, const SurfaceMesh& out) {
  Outcome o;
  o.cancelled = r.status == RepairStatus::not_composed && r.compose.status == ComposeStatus::cancelled;
  // (the cow's hole is filled with a flawed seam today: the result is written all the same)
  if (!o.cancelled) EXPECT_TRUE(r.status == RepairStatus::repaired || r.status == RepairStatus::flawed) << r.message;
  o.empty = out.is_empty();
  o.data = mesh_data(out);
  return o;
}
}  // namespace

// The database (its models are sampled and indexed in parallel, its search scores and refines
// models in parallel) and restore, which adds the composition: the same with 1, 2 and 4 threads.
TEST(Threads, DatabaseAndRestoreGiveTheSameResults) {
  GRAFT_SKIP_WITHOUT_TBB();
  const RepairScene& s = repair_scene();
  const SurfaceMesh holed = scenes::with_hole(s.cow, s.box, 0.5);
  const auto d = expect_same_with_1_2_4_threads([&] {
    auto models = scenes::sample_database(GRAFT_SAMPLE_DATA_DIR, s.cow, "cow", 2);
    const ModelDatabase db(std::move(models.models), std::move(models.names));
    std::vector<double> d;
    for (std::size_t m = 0; m < db.size(); ++m)
      for (const auto& p : db.samples(m).points) d.insert(d.end(), p.begin(), p.end());
    const SearchResult r = db.search(holed, s.box);
    EXPECT_EQ(r.name, "cow_copy");
    append(d, r.placement);
    for (const auto& m : r.models) {
      d.push_back(m.score), d.push_back(m.coarse), d.push_back(static_cast<double>(m.model));
      append(d, m.placement);
    }
    return d;
  });
  EXPECT_GT(d.size(), 1000u);
  const SurfaceMesh dented = scenes::dented_in_box(s.cow, s.box);
  const auto r = expect_same_with_1_2_4_threads([&] {
    SurfaceMesh out;
    const RepairResult rr = restore(dented, s.box, s.db, RepairOptions(), out);
    EXPECT_EQ(rr.status, RepairStatus::repaired) << rr.message;
    return mesh_data(out);
  });
  EXPECT_GT(r.size(), 3 * s.cow.number_of_vertices());
}

// fill_hole and restore report progress through their composition (the search and the ICP
// are short); a cancel there is the status not_composed, compose.status cancelled.
TEST(Cancel, FillHoleAndRestore) {
  const RepairScene& s = repair_scene();
  const SurfaceMesh holed = scenes::with_hole(s.cow, s.box, 0.5);
  expect_cancellable("fill_hole", [&](ProgressCallback cb) {
    RepairOptions opt;
    opt.compose.progress = std::move(cb);
    SurfaceMesh out;
    const RepairResult r = fill_hole(holed, s.box, s.db, opt, out);
    return repair_outcome(r, out);
  });
  // A dent at the surface point nearest the box's centre.
  const SurfaceMesh dented = scenes::dented_in_box(s.cow, s.box);
  expect_cancellable("restore", [&](ProgressCallback cb) {
    RepairOptions opt;
    opt.compose.progress = std::move(cb);
    SurfaceMesh out;
    const RepairResult r = restore(dented, s.box, s.db, opt, out);
    return repair_outcome(r, out);
  });
}

TEST(Cancel, Deformation) {
  const SurfaceMesh m = scenes::capsule(1.0, 3.0);
  const RigidDeformer deformer(m, faces_where(m, [](const Point_3& p) { return p.x() < -1.5; }),
                               faces_where(m, [](const Point_3& p) { return p.x() > 1.5; }));
  expect_cancellable("deform", [&](ProgressCallback cb) {
    ComposeOptions opt;
    opt.progress = std::move(cb);
    SurfaceMesh out;
    const ComposeResult r = deformer.apply(Transform::rotation(0, 0, 1, 60), opt, out);
    Outcome o;
    o.cancelled = r.status == ComposeStatus::cancelled;
    if (!o.cancelled) EXPECT_EQ(r.status, ComposeStatus::composed) << r.message;
    o.empty = out.is_empty();
    o.data = mesh_data(out);
    return o;
  });
}

// The database search reports its stages (coarse, refine); a cancel throws Error(cancelled) before the next.
TEST(Cancel, DatabaseSearch) {
  const RepairScene& s = repair_scene();
  const SurfaceMesh holed = scenes::with_hole(s.cow, s.box, 0.5);
  expect_cancellable("database search", [&](ProgressCallback cb) {
    return outcome_or_cancelled([&] {
      SearchOptions opt;
      opt.progress = std::move(cb);
      const SearchResult r = s.db.search(holed, s.box, opt);
      EXPECT_EQ(r.name, "cow_copy");
      Outcome o;
      o.empty = false;
      o.data.push_back(static_cast<double>(r.model));
      append(o.data, r.placement);
      for (const auto& m : r.models) o.data.push_back(m.score), o.data.push_back(m.coarse);
      return o;
    });
  });
}

// The segment selection runs CGAL's SDF and segmentation; a cancel throws Error(cancelled).
TEST(Cancel, SegmentSelection) {
  const SurfaceMesh m = scenes::capsule(1.0, 3.0);
  expect_cancellable("segment selection", [&](ProgressCallback cb) {
    return outcome_or_cancelled([&] {
      SelectionOptions opt;
      opt.progress = std::move(cb);
      const std::vector<std::size_t> faces = select_faces(m, SegmentSelection{{2.5, 0, 0}}, opt);
      Outcome o;
      o.empty = faces.empty();
      o.data.assign(faces.begin(), faces.end());
      return o;
    });
  });
}

// ---------------------------------------------------------------------------------------------
// progress.h: "always with fraction 1 when a stage ends". Each pipeline's reports, stage by
// stage: the last report of every stage has fraction 1, and fractions do not go down within a
// stage before it ends.

namespace {
void expect_stages_end_at_one(const CancelProbe& p) {
  ASSERT_FALSE(p.reports.empty());
  for (std::size_t i = 0; i < p.reports.size(); ++i) {
    const auto& [stage, fraction] = p.reports[i];
    const bool last_of_stage = i + 1 == p.reports.size() || p.reports[i + 1].first != stage;
    if (last_of_stage) EXPECT_EQ(fraction, 1.0) << "stage '" << stage << "' (report " << i << ") ends at " << fraction;
    // (a stage may run again under its name, as align's ICP runs do: after a 1, it starts anew)
    if (!last_of_stage && fraction < 1.0)
      EXPECT_LE(fraction, p.reports[i + 1].second) << "stage '" << stage << "' goes back";
  }
}
}  // namespace

TEST(ProgressContract, AlignIcpAndCutEndEveryStageAtOne) {
  {
    const auto p = std::make_shared<CancelProbe>();
    const SurfaceMesh a = load("camel.off");
    const SurfaceMesh b = transformed_copy(a, parse_transform("rotate:1,2,3,140;translate:0.3,-0.2,0.5"));
    AlignOptions opt;
    opt.progress = probe_callback(p);
    align_parts(a, {}, b, {}, opt);
    SCOPED_TRACE("align_parts");
    expect_stages_end_at_one(*p);
  }
  {
    const auto p = std::make_shared<CancelProbe>();
    const SurfaceMesh a = load("elephant.off");
    IcpOptions opt;
    opt.max_correspondence_distance = 0.2;
    opt.progress = probe_callback(p);
    icp_meshes(a, transformed_copy(a, parse_transform("rotate:1,1,0,8")), Transform(), opt);
    SCOPED_TRACE("icp");
    expect_stages_end_at_one(*p);
  }
  {
    const auto p = std::make_shared<CancelProbe>();
    StrokeCutOptions opt;
    opt.progress = probe_callback(p);
    ASSERT_EQ(StrokeCutter(load("cow.off")).cut(leg_stroke, opt).status, StrokeCutStatus::cut);
    SCOPED_TRACE("cut");
    expect_stages_end_at_one(*p);
  }
}

TEST(ProgressContract, ComposeEndsEveryStageAtOne) {
  const auto p = std::make_shared<CancelProbe>();
  const Tori t;
  ComposeOptions opt;
  opt.resolution = 32;
  opt.progress = probe_callback(p);
  SurfaceMesh out;
  ASSERT_EQ(compose(t.a, t.left_a(), t.b, t.right_b(), opt, out).status, ComposeStatus::composed);
  expect_stages_end_at_one(*p);
}

TEST(ProgressContract, GeoTreeEndsEveryStageAtOne) {
  const auto p = std::make_shared<CancelProbe>();
  GeoTreeOptions opt;
  opt.progress = probe_callback(p);
  const GeoTree t(mesh_graph(load("camel.off")), opt);
  expect_stages_end_at_one(*p);
}

TEST(ProgressContract, SnapEndsEveryStageAtOne) {
  const auto p = std::make_shared<CancelProbe>();
  const SplitCow s;
  SnapOptions opt;
  opt.progress = probe_callback(p);
  SurfaceMesh oa, ob, merged;
  ASSERT_EQ(snap(s.lower, s.upper, opt, oa, ob, &merged).status, SnapStatus::snapped);
  expect_stages_end_at_one(*p);
}

// ---------------------------------------------------------------------------------------------
// Statuses that no other test produces.

// A kept part of one model that does not reach the transition volume: a torus kept far away,
// joined (as one mesh) to the torus that crosses the other model inside the volume.
TEST(Status, ComposeNoKeepAAndNoKeepB) {
  const Soup crossing = torus_soup(1.0, 0.2, {0, 0, 0}, 48, 24), other = torus_soup(1.0, 0.2, {0.05, 0.02, 0}, 40, 20);
  const Soup far = torus_soup(0.5, 0.1, {10, 0, 0}, 24, 12);
  const SurfaceMesh a = to_mesh(joined(crossing, far)), b = to_mesh(other);
  const std::vector<std::size_t> far_faces = faces_where(a, [](const Point_3& p) { return p.x() > 5; });
  const std::vector<std::size_t> right_b = faces_where(b, [](const Point_3& p) { return p.x() > 0.7; });
  const std::vector<std::size_t> left_a = faces_where(a, [](const Point_3& p) { return p.x() < -0.7; });
  ComposeOptions opt;
  opt.resolution = 48;
  opt.volume = std::array<double, 6>{-1.5, -1.5, -0.5, 1.5, 1.5, 0.5};
  SurfaceMesh out;
  ComposeResult r = compose(a, far_faces, b, right_b, opt, out);
  EXPECT_EQ(r.status, ComposeStatus::no_keep_a) << r.message;
  EXPECT_NE(r.message.find("A"), std::string::npos) << r.message;
  EXPECT_TRUE(out.is_empty());
  // The same with the models' roles swapped.
  r = compose(b, right_b, a, far_faces, opt, out);
  EXPECT_EQ(r.status, ComposeStatus::no_keep_b) << r.message;
  EXPECT_TRUE(out.is_empty());
  // And the kept part that does reach the volume composes.
  r = compose(a, left_a, b, right_b, opt, out);
  EXPECT_EQ(r.status, ComposeStatus::composed) << r.message;
  EXPECT_FALSE(out.is_empty());
}

TEST(Status, MinCutNoKeepB) {
  VoxelRaster r;
  r.grid.h = 1;
  r.grid.origin = {0, 0, 0};
  r.grid.dims = {4, 1, 1};
  r.bits = {voxel_a | voxel_keep_a, voxel_a | voxel_b, voxel_b, voxel_b};
  EXPECT_EQ(min_cut(r).status, CutStatus::no_keep_b);
  r.bits[3] |= voxel_keep_b;
  const MinCutResult cut = min_cut(r);
  ASSERT_EQ(cut.status, CutStatus::cut);
  EXPECT_EQ(cut.labels[0], 0);
  EXPECT_EQ(cut.labels[3], 1);
}

// A torus cut by a stroke across its tube: the loop round the tube does not cut it in two.
TEST(Status, StrokeCutNotSeparating) {
  const SurfaceMesh torus = to_mesh(torus_soup(1.0, 0.3, {0, 0, 0}, 96, 32));
  const StrokeCutter cutter(torus);
  std::vector<std::array<double, 3>> stroke;  // over the outside of the tube at u = 0
  for (int i = -6; i <= 6; ++i) {
    const double v = pi / 3 * i / 6;
    stroke.push_back({1.0 + 0.3 * std::cos(v), 0.0, 0.3 * std::sin(v)});
  }
  const StrokeCutResult r = cutter.cut(stroke);
  EXPECT_EQ(r.status, StrokeCutStatus::not_separating) << to_string(r.status) << ": " << r.message;
  EXPECT_FALSE(r.message.empty());
  EXPECT_TRUE(r.parts[0].is_empty() && r.parts[1].is_empty());
}

// A ribbon one quad wide with a stroke along it: the stroke's ends cannot be joined round it.
TEST(Status, StrokeCutNoLoop) {
  Soup ribbon;
  const int n = 60;
  for (int i = 0; i <= n; ++i) {
    ribbon.points.push_back({0.1 * i, 0, 0});
    ribbon.points.push_back({0.1 * i, 0.1, 0});
  }
  for (int i = 0; i < n; ++i) {
    const std::size_t a = 2 * i, b = 2 * i + 1, c = 2 * i + 2, d = 2 * i + 3;
    ribbon.faces.push_back({a, c, d});
    ribbon.faces.push_back({a, d, b});
  }
  const StrokeCutter cutter(to_mesh(ribbon));
  std::vector<std::array<double, 3>> stroke;
  for (int i = 0; i <= 20; ++i) stroke.push_back({1.5 + 0.15 * i, 0.05, 0});
  const StrokeCutResult r = cutter.cut(stroke);
  EXPECT_EQ(r.status, StrokeCutStatus::no_loop) << to_string(r.status) << ": " << r.message;
  EXPECT_FALSE(r.message.empty());
  EXPECT_TRUE(r.parts[0].is_empty() && r.parts[1].is_empty());
}

// fill_hole on a cow without a hole: the copy is found, but none of its surface in the box is
// away from the input's, so nothing of it can be kept.
TEST(Status, RepairNoConstraint) {
  const RepairScene& s = repair_scene();
  SurfaceMesh out;
  const RepairResult r = fill_hole(s.cow, s.box, s.db, RepairOptions(), out);
  EXPECT_EQ(r.status, RepairStatus::no_constraint) << to_string(r.status) << ": " << r.message;
  EXPECT_EQ(r.match.name, "cow_copy");
  EXPECT_EQ(r.keep_model, 0u);
  EXPECT_FALSE(r.message.empty());
  EXPECT_TRUE(out.is_empty());
}

// A composition that fails inside a repair: here cancelled on its first report.
TEST(Status, RepairNotComposed) {
  const RepairScene& s = repair_scene();
  RepairOptions opt;
  opt.compose.progress = [](std::string_view, double) { return false; };
  SurfaceMesh out;
  const RepairResult r = fill_hole(scenes::with_hole(s.cow, s.box, 0.5), s.box, s.db, opt, out);
  EXPECT_EQ(r.status, RepairStatus::not_composed) << r.message;
  EXPECT_EQ(r.compose.status, ComposeStatus::cancelled);
  EXPECT_TRUE(out.is_empty());
}

// Each pipeline's cancelled status, from a callback that cancels at once.
TEST(Status, CancelledAtOnce) {
  const auto stop = [](std::string_view, double) { return false; };
  const Tori t;
  ComposeOptions co;
  co.resolution = 32;
  co.progress = stop;
  SurfaceMesh out;
  EXPECT_EQ(compose(t.a, t.left_a(), t.b, t.right_b(), co, out).status, ComposeStatus::cancelled);
  EXPECT_TRUE(out.is_empty());
  const SplitCow s;
  SnapOptions so;
  so.progress = stop;
  SurfaceMesh oa, ob;
  EXPECT_EQ(snap(s.lower, s.upper, so, oa, ob).status, SnapStatus::cancelled);
  EXPECT_TRUE(oa.is_empty() && ob.is_empty());
  StrokeCutOptions sc;
  sc.progress = stop;
  EXPECT_EQ(StrokeCutter(load("cow.off")).cut(leg_stroke, sc).status, StrokeCutStatus::cancelled);
}

}  // namespace graft::test
