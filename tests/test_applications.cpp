// SPDX-License-Identifier: GPL-3.0-or-later
// The composition paper's applications: database search, hole filling, restoration, rigid
// deformation, scenes.
#include "support/database_scenes.h"
#include "test_support.h"

#include <graft/applications/database.h>
#include <graft/applications/repair.h>
#include <graft/applications/scene.h>
#include <graft/core/internal/new_crossings.h>
#include <graft/core/mesh_report.h>
#include <graft/core/selection.h>
#include <graft/core/transform_mesh.h>
#include <graft/io/write_mesh.h>

#include <CGAL/boost/graph/Face_filtered_graph.h>
#include <CGAL/boost/graph/copy_face_graph.h>
#include <CGAL/Polygon_mesh_processing/distance.h>
#include <CGAL/Polygon_mesh_processing/repair.h>
#include <CGAL/Polyhedron_3.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>

#include <gtest/gtest.h>

#include <cctype>
#include <chrono>
#include <fstream>
#include <set>

namespace graft {
namespace {

using test::one_sided_distance;
using test::sample;
namespace PMP = CGAL::Polygon_mesh_processing;

bool inside(const Point_3& p, const std::array<double, 6>& b) {
  return p.x() >= b[0] && p.x() <= b[3] && p.y() >= b[1] && p.y() <= b[4] && p.z() >= b[2] && p.z() <= b[5];
}

// The faces of `m` whose vertices all lie in the box.
SurfaceMesh part_in(const SurfaceMesh& m, const std::array<double, 6>& b) {
  SurfaceMesh out = m;
  std::vector<SurfaceMesh::Face_index> gone;
  for (auto f : out.faces()) {
    bool in = true;
    for (auto v : CGAL::vertices_around_face(out.halfedge(f), out)) in = in && inside(out.point(v), b);
    if (!in) gone.push_back(f);
  }
  for (auto f : gone) CGAL::Euler::remove_face(out.halfedge(f), out);
  out.collect_garbage();
  return out;
}

// How many vertices of `a` lying outside the box (farther than `margin`) have no vertex of `b`
// at exactly their place.
std::size_t moved_outside(const SurfaceMesh& a, const SurfaceMesh& b, const std::array<double, 6>& box, double margin) {
  std::set<std::array<double, 3>> at;
  for (auto v : b.vertices()) at.insert({b.point(v).x(), b.point(v).y(), b.point(v).z()});
  std::array<double, 6> grown = box;
  for (int k = 0; k < 3; ++k) grown[k] -= margin, grown[k + 3] += margin;
  std::size_t missing = 0;
  for (auto v : a.vertices())
    if (!inside(a.point(v), grown) && !at.count({a.point(v).x(), a.point(v).y(), a.point(v).z()})) ++missing;
  return missing;
}

// Repaired with the cow's copy into one closed manifold mesh.
void expect_repaired(const RepairResult& r, const SurfaceMesh& out) {
  ASSERT_EQ(r.status, RepairStatus::repaired) << r.message;
  EXPECT_EQ(r.match.name, "cow_copy");
  const MeshReport rep = inspect_mesh(out);
  EXPECT_TRUE(rep.closed);
  EXPECT_TRUE(rep.manifold());
  EXPECT_EQ(rep.components, 1u);
}

// Pairs of faces of `out` that cross, apart from pairs of faces that are the input's own
// (core/internal/new_crossings.h's rule, with every face of `out` that is exactly one of the
// input's counted as the input's).
std::size_t count_new_crossings_of(const SurfaceMesh& input, const SurfaceMesh& out) {
  const graft::internal::FaceCorners corners(input);
  std::vector<std::uint8_t> source(out.number_of_faces(), graft::internal::kUnknownSource);
  std::vector<char> unchanged(out.number_of_faces(), 0);
  for (auto f : out.faces())
    if (corners.contains(out, f)) source[f.idx()] = 0, unchanged[f.idx()] = 1;
  return graft::internal::count_new_crossings(out, source, unchanged);
}

struct CowScene {
  SurfaceMesh original;
  std::array<double, 6> box;
  double diag = 0;
  ModelDatabase db;
};

// The cow (x along the body, y up), a box on its back, and a database of 5 other sample meshes and a copy of the cow.
const CowScene& cow_scene() {
  static const CowScene s = [] {
    CowScene c;
    read_mesh(sample("cow.off"), c.original);
    c.diag = scenes::diagonal(scenes::box_of(c.original));
    c.box = scenes::box_near(c.original, {-0.1, 0.4, 0.0}, 0.08 * c.diag);  // on its back
    auto d = scenes::sample_database(GRAFT_SAMPLE_DATA_DIR, c.original, "cow", 5);
    c.db = ModelDatabase(std::move(d.models), std::move(d.names));
    return c;
  }();
  return s;
}

// How far `t` moves the points of `m`, at most (model units).
double largest_move(const SurfaceMesh& m, const Transform& t) {
  double worst = 0;
  for (auto v : m.vertices()) {
    const auto& p = m.point(v);
    const auto q = t.apply({p.x(), p.y(), p.z()});
    worst = std::max(worst, std::sqrt((q[0] - p.x()) * (q[0] - p.x()) + (q[1] - p.y()) * (q[1] - p.y()) +
                                      (q[2] - p.z()) * (q[2] - p.z())));
  }
  return worst;
}

TEST(DatabaseSearch, FindsTheCopyAndItsPlace) {
  const CowScene& s = cow_scene();
  const SurfaceMesh input = scenes::with_hole(s.original, s.box, 0.5);
  const SearchResult r = s.db.search(input, s.box);
  EXPECT_EQ(r.name, "cow_copy");
  ASSERT_EQ(r.models.size(), 6u);
  EXPECT_EQ(r.models.front().model, r.model);
  EXPECT_LT(r.score, 0.1);  // the re-meshed copy, with noise
  for (std::size_t i = 1; i < r.models.size(); ++i)
    if (r.models[i].refined) EXPECT_GT(r.models[i].score, 0.3) << s.db.name(r.models[i].model);
  // The copy is in the original's frame: its placement moves no point by more than 0.3% of
  // the diagonal.
  EXPECT_LT(largest_move(s.original, r.placement), 0.003 * s.diag);
  // Coarse to fine finds what refining every model finds.
  SearchOptions all;
  all.coarse_to_fine = false;
  const SearchResult b = s.db.search(input, s.box, all);
  EXPECT_EQ(b.name, r.name);
  EXPECT_DOUBLE_EQ(b.score, r.score);
  for (const auto& m : b.models) EXPECT_TRUE(m.refined);
}

// The same scene turned, moved and scaled: the copy is found and placed in any orientation,
// with the same score at any scale.
TEST(DatabaseSearch, FindsATurnedCopyAtAnyScale) {
  const CowScene& s = cow_scene();
  const SurfaceMesh input = scenes::with_hole(s.original, s.box, 0.5);
  const Transform motion = parse_transform("rotate:1,2,-1,137;translate:0.4,-2,1");
  std::vector<SurfaceMesh> models;
  std::vector<std::string> names;
  for (std::size_t i = 0; i < s.db.size(); ++i) {
    models.push_back(s.db.mesh(i));
    if (s.db.name(i) == "cow_copy") transform_mesh(models.back(), motion);
    names.push_back(s.db.name(i));
  }
  const ModelDatabase turned(models, names);
  const SearchResult r = turned.search(input, s.box);
  ASSERT_EQ(r.name, "cow_copy");
  EXPECT_LT(r.score, 0.1);
  EXPECT_EQ(r.models.front().how, "turned");
  // Moving the original by the motion and back by the placement leaves it where it was.
  EXPECT_LT(largest_move(s.original, motion.then(r.placement)), 0.003 * s.diag);
  // Searched as placed only (the paper's aligned database), the turned copy is not found.
  SearchOptions aligned;
  aligned.turned = false;
  const SearchResult a = turned.search(input, s.box, aligned);
  EXPECT_TRUE(a.name != "cow_copy" || a.score > 0.25) << a.name << " " << a.score;

  // Everything 20 times larger (another unit): the same choice and score.
  const Transform big = Transform::scaling(20);
  std::vector<SurfaceMesh> scaled = models;
  for (auto& m : scaled) transform_mesh(m, big);
  const ModelDatabase large(scaled, names);
  std::array<double, 6> box = s.box;
  for (auto& c : box) c *= 20;
  const SearchResult l = large.search(transformed_copy(input, big), box);
  EXPECT_EQ(l.name, "cow_copy");
  EXPECT_NEAR(l.score, r.score, 0.02);
}

TEST(DatabaseSearch, BadQueriesAndTheDiskCache) {
  const CowScene& s = cow_scene();
  test::expect_error(
      [&] {
        s.db.search(s.original, {0, 0, 0, -1, 1, 1});
      },
      ErrorCategory::invalid_argument, {"query box"});
  test::expect_error(
      [&] {
        s.db.search(s.original, {1e6, 1e6, 1e6, 1e6 + 1, 1e6 + 1, 1e6 + 1});
      },
      ErrorCategory::empty_selection, {"no surface"});
  test::expect_error([&] { ModelDatabase({}, {}); }, ErrorCategory::invalid_argument, {"no models"});
  DatabaseOptions few;
  few.samples = 10;
  test::expect_error([&] { ModelDatabase({s.original}, {"cow"}, few); }, ErrorCategory::invalid_argument, {"samples"});

  const auto dir = test::scratch_dir();
  for (const char* f : {"bull.off", "hand.off", "cow.off"}) std::filesystem::copy_file(sample(f), dir / f);
  const auto cache = dir / "db.cache";
  const ModelDatabase a = ModelDatabase::open(dir, {}, cache);
  EXPECT_FALSE(a.from_cache());
  ASSERT_TRUE(std::filesystem::exists(cache));
  const ModelDatabase b = ModelDatabase::open(dir, {}, cache);
  EXPECT_TRUE(b.from_cache());
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(b.name(1), "cow");
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(a.samples(i).points, b.samples(i).points);
    EXPECT_EQ(a.samples(i).normals, b.samples(i).normals);
    EXPECT_EQ(a.samples(i).size(), DatabaseOptions().samples);
    EXPECT_DOUBLE_EQ(a.area(i), b.area(i));
  }
  const SearchResult ra = a.search(s.original, s.box), rb = b.search(s.original, s.box);
  EXPECT_EQ(ra.name, "cow");
  EXPECT_LT(ra.score, 0.02);  // the model itself, in place
  EXPECT_EQ(rb.score, ra.score);
  EXPECT_EQ(rb.placement.matrix(), ra.placement.matrix());
  // Another options set does not read the cache.
  DatabaseOptions other;
  other.samples = 4096;
  const ModelDatabase c = ModelDatabase::open(dir, other, cache);
  EXPECT_FALSE(c.from_cache());
  EXPECT_EQ(c.samples(0).size(), 4096u);
  test::expect_error([&] { ModelDatabase::open(dir / "nothing"); }, ErrorCategory::io, {"not a folder"});
  // A cache never replaces a mesh: one of the files, or a name with a mesh's extension.
  const auto bull_bytes = test::read_text(dir / "bull.off");
  test::expect_error([&] { ModelDatabase::open(dir, {}, dir / "bull.off"); }, ErrorCategory::invalid_argument,
                     {"one of the database's meshes"});
  test::expect_error([&] { ModelDatabase::open(dir, {}, dir / "new.obj"); }, ErrorCategory::invalid_argument,
                     {"extension"});
  EXPECT_EQ(test::read_text(dir / "bull.off"), bull_bytes);
  EXPECT_FALSE(std::filesystem::exists(dir / "new.obj"));
  // A file rewritten with other content of the same size and the same modification time makes
  // the cache stale: it is compared by content.
  EXPECT_FALSE(ModelDatabase::open(dir, {}, cache).from_cache());  // the cache held the other options
  const ModelDatabase before = ModelDatabase::open(dir, {}, cache);
  ASSERT_TRUE(before.from_cache());
  {
    std::string text = test::read_text(dir / "hand.off");
    const auto when = std::filesystem::last_write_time(dir / "hand.off");
    // A digit after the first vertex's first decimal point: the vertex moves a little.
    const std::size_t at = text.find('.', text.find('\n', text.find('\n') + 1)) + 1;
    ASSERT_TRUE(at > 0 && at < text.size() && std::isdigit(static_cast<unsigned char>(text[at])));
    text[at] = text[at] == '1' ? '2' : '1';
    std::ofstream(dir / "hand.off", std::ios::binary) << text;
    std::filesystem::last_write_time(dir / "hand.off", when);
    ASSERT_EQ(std::filesystem::file_size(dir / "hand.off"), std::filesystem::file_size(sample("hand.off")));
  }
  const ModelDatabase after = ModelDatabase::open(dir, {}, cache);
  EXPECT_FALSE(after.from_cache());
  EXPECT_EQ(after.name(2), "hand");
  EXPECT_NE(after.samples(2).points, before.samples(2).points);
  EXPECT_EQ(after.samples(1).points, before.samples(1).points);
  EXPECT_TRUE(ModelDatabase::open(dir, {}, cache).from_cache());  // and the new cache is used
  // Building reports progress per model, and can be cancelled.
  DatabaseOptions counted;
  int reports = 0;
  counted.progress = [&](std::string_view stage, double) {
    EXPECT_EQ(stage, "database");
    return ++reports < 2;
  };
  test::expect_error([&] { ModelDatabase::open(dir, counted); }, ErrorCategory::cancelled, {"cancelled"});
  EXPECT_EQ(reports, 2);
}

TEST(HoleFilling, FillsACowsBackFromTheDatabase) {
  const CowScene& s = cow_scene();
  const SurfaceMesh input = scenes::with_hole(s.original, s.box, 0.5);
  ASSERT_FALSE(inspect_mesh(input).closed);
  SurfaceMesh out;
  const RepairResult r = fill_hole(input, s.box, s.db, RepairOptions(), out);
  expect_repaired(r, out);
  EXPECT_EQ(r.join, "rim");  // the copy's surface over the hole, zipped to its rim
  EXPECT_GT(r.rim.patch_faces, 0u);
  EXPECT_EQ(count_new_crossings_of(input, out), 0u);
  // Inside the box: near the original, both ways.
  const SurfaceMesh got = part_in(out, s.box), want = part_in(s.original, s.box);
  EXPECT_LT(one_sided_distance(got, s.original), 0.01 * s.diag);
  EXPECT_LT(one_sided_distance(want, out), 0.01 * s.diag);
  // Outside the box: the input itself.
  EXPECT_EQ(moved_outside(input, out, s.box, 0.0), 0u);
}

// A hole that reaches out of the box: the capsule's top opened over x in [-0.8, 0.8], the box
// only over x < 0.2. What is in the box is filled and the rest of the hole stays; the result
// has border edges the input did not have (where the patch meets the hole beyond the box), so
// it is flawed, not `repaired` (before, a box that did not hold all of the input's borders
// skipped the check, and such a result was called repaired).
TEST(HoleFilling, AHoleReachingOutOfTheBoxIsNotCalledFilled) {
  const SurfaceMesh capsule = scenes::capsule(1.0, 3.0);
  const SurfaceMesh holed = scenes::with_hole(capsule, {-0.8, 0.2, -0.7, 0.8, 1.3, 0.7}, 1.0);
  auto d = scenes::sample_database(GRAFT_SAMPLE_DATA_DIR, capsule, "capsule", 1);
  d.models.back() = capsule;
  transform_mesh(d.models.back(), Transform::translation(0.002, 0.001, -0.001));
  const ModelDatabase db(std::move(d.models), std::move(d.names));
  SurfaceMesh out;
  const std::array<double, 6> half{-1.4, -0.2, -1.3, 0.2, 1.3, 1.3};
  const RepairResult r = fill_hole(holed, half, db, RepairOptions(), out);
  ASSERT_EQ(r.match.name, "capsule_copy");
  ASSERT_EQ(r.status, RepairStatus::flawed) << r.message;
  EXPECT_NE(r.message.find("border edges the input did not have"), std::string::npos) << r.message;
  // Measured here: the result written has border edges that are not the input's.
  std::set<std::array<double, 6>> input_borders;
  for (auto h : holed.halfedges())
    if (holed.is_border(h)) {
      const auto &p = holed.point(holed.source(h)), &q = holed.point(holed.target(h));
      input_borders.insert({p.x(), p.y(), p.z(), q.x(), q.y(), q.z()});
    }
  std::size_t fresh = 0;
  for (auto h : out.halfedges())
    if (out.is_border(h)) {
      const auto &p = out.point(out.source(h)), &q = out.point(out.target(h));
      fresh += !input_borders.count({p.x(), p.y(), p.z(), q.x(), q.y(), q.z()});
    }
  EXPECT_GT(fresh, 0u);
  // The part of the hole in the box is covered: the top is back at x = -0.4.
  double top = -1;
  for (auto v : out.vertices()) {
    const auto& p = out.point(v);
    if (std::abs(p.x() + 0.4) < 0.15 && std::abs(p.z()) < 0.15) top = std::max(top, p.y());
  }
  EXPECT_GT(top, 0.97);
}

// A database model that is the input itself (the undamaged original of a mesh with a hole,
// made here as `graft fill-hole`'s users would: the faces with all corners in the box
// removed): the hole is filled with one closed surface that has no face twice. The model lies
// exactly on the input round the hole, where no transition volume can tell the two apart
// (the composition made 348 crossing pairs here, 2026-12-21); the rim join takes only the
// model's faces over the hole.
TEST(HoleFilling, FromAnExactCopyOfTheInput) {
  const CowScene& s = cow_scene();
  const std::array<double, 6> box{-0.19, 0.11, -0.1, 0.0, 0.31, 0.1};  // the README's fill-hole example
  SurfaceMesh holed = s.original;
  std::vector<SurfaceMesh::Face_index> gone;
  for (auto f : holed.faces()) {
    bool in = true;
    for (auto v : CGAL::vertices_around_face(holed.halfedge(f), holed)) in = in && inside(holed.point(v), box);
    if (in) gone.push_back(f);
  }
  ASSERT_FALSE(gone.empty());
  for (auto f : gone) CGAL::Euler::remove_face(holed.halfedge(f), holed);
  holed.collect_garbage();
  SurfaceMesh bull, hand;
  read_mesh(sample("bull.off"), bull);
  read_mesh(sample("hand.off"), hand);
  const ModelDatabase same({bull, s.original, hand}, {"bull", "cow", "hand"});  // as `graft fill-hole` with a folder
  SurfaceMesh out;
  const RepairResult r = fill_hole(holed, box, same, RepairOptions(), out);
  ASSERT_EQ(r.status, RepairStatus::repaired) << r.message;
  EXPECT_EQ(r.join, "rim");
  EXPECT_EQ(count_new_crossings_of(holed, out), 0u);
  EXPECT_LT(one_sided_distance(out, s.original), 3e-3 * s.diag);  // the cow's own surface, and the strip's chords
  const MeshReport rep = inspect_mesh(out);
  EXPECT_TRUE(rep.closed);
  EXPECT_EQ(rep.components, 1u);
  std::set<std::array<double, 9>> seen;
  std::size_t twice = 0;
  for (auto f : out.faces()) {
    std::vector<std::array<double, 3>> c;
    for (auto v : CGAL::vertices_around_face(out.halfedge(f), out))
      c.push_back({out.point(v).x(), out.point(v).y(), out.point(v).z()});
    std::sort(c.begin(), c.end());
    twice += !seen.insert({c[0][0], c[0][1], c[0][2], c[1][0], c[1][1], c[1][2], c[2][0], c[2][1], c[2][2]}).second;
  }
  EXPECT_EQ(twice, 0u) << "faces with the corners of another";
  // Written and read back, it is still one closed mesh.
  const auto dir = test::scratch_dir();
  write_mesh(dir / "filled.off", out);
  SurfaceMesh back;
  read_mesh(dir / "filled.off", back);
  const MeshReport rb = inspect_mesh(back);
  EXPECT_TRUE(rb.closed);
  EXPECT_EQ(rb.components, 1u);
}

TEST(HoleFilling, NoModelLikeTheBoxIsAStatus) {
  const CowScene& s = cow_scene();
  auto d = scenes::sample_database(GRAFT_SAMPLE_DATA_DIR, s.original, "cow", 5);
  d.models.pop_back();  // without the copy of the cow
  d.names.pop_back();
  const ModelDatabase others(std::move(d.models), std::move(d.names));
  SurfaceMesh out;
  const RepairResult r = fill_hole(scenes::with_hole(s.original, s.box, 0.5), s.box, others, RepairOptions(), out);
  EXPECT_EQ(r.status, RepairStatus::no_match);
  EXPECT_NE(r.message.find("max_score"), std::string::npos) << r.message;
  EXPECT_EQ(out.number_of_faces(), 0u);
}

TEST(HoleFilling, TakesAPolyhedron) {
  const CowScene& s = cow_scene();
  using Polyhedron = CGAL::Polyhedron_3<Kernel>;
  Polyhedron input, out;
  CGAL::copy_face_graph(scenes::with_hole(s.original, s.box, 0.5), input);
  const RepairResult r = fill_hole(input, s.box, s.db, RepairOptions(), out);
  // As on Surface_mesh (FillsACowsBackFromTheDatabase): repaired, closed.
  ASSERT_EQ(r.status, RepairStatus::repaired) << r.message;
  EXPECT_TRUE(CGAL::is_closed(out));
  EXPECT_EQ(r.match.name, "cow_copy");
  EXPECT_FALSE(out.empty());
  EXPECT_EQ(s.db.search(input, s.box).name, "cow_copy");
}

TEST(Restoration, ReplacesADentedPatch) {
  const CowScene& s = cow_scene();
  const SurfaceMesh input = scenes::dented_in_box(s.original, s.box);
  const SurfaceMesh input_part = part_in(input, s.box);
  ASSERT_GT(one_sided_distance(input_part, s.original), 0.01 * s.diag);  // the flaw is there
  SurfaceMesh out;
  const RepairResult r = restore(input, s.box, s.db, RepairOptions(), out);
  EXPECT_EQ(r.status, RepairStatus::repaired);
  expect_repaired(r, out);
  EXPECT_EQ(r.join, "rim");  // the dent cut out, the copy's surface zipped in
  EXPECT_EQ(count_new_crossings_of(input, out), 0u);
  EXPECT_LT(one_sided_distance(part_in(out, s.box), s.original), 0.005 * s.diag);
  EXPECT_EQ(moved_outside(input, out, s.box, 0.0), 0u);
}

// A dent well inside the box: cut out where the input strays from the copy, and the copy's
// surface zipped in (the rim join); outside the cut the input is kept as it was.
TEST(Restoration, CutsOutADentInsideTheBox) {
  const CowScene& s = cow_scene();
  const Point_3 centre(0.5 * (s.box[0] + s.box[3]), 0.5 * (s.box[1] + s.box[4]), 0.5 * (s.box[2] + s.box[5]));
  Point_3 at = s.original.point(*s.original.vertices().begin());
  for (auto v : s.original.vertices())
    if (CGAL::squared_distance(s.original.point(v), centre) < CGAL::squared_distance(at, centre))
      at = s.original.point(v);
  const double side = std::min({s.box[3] - s.box[0], s.box[4] - s.box[1], s.box[5] - s.box[2]});
  const SurfaceMesh input =
      scenes::dented(s.original, {at.x(), at.y(), at.z()}, 0.2 * side, 0.015 * s.diag, 0.001 * s.diag, 5);
  ASSERT_GT(one_sided_distance(part_in(input, s.box), s.original), 0.01 * s.diag);
  SurfaceMesh out;
  const RepairResult r = restore(input, s.box, s.db, RepairOptions(), out);
  expect_repaired(r, out);
  EXPECT_EQ(r.join, "rim");
  EXPECT_GT(r.rim.patch_faces, 0u);
  EXPECT_EQ(count_new_crossings_of(input, out), 0u);
  EXPECT_LT(one_sided_distance(part_in(out, s.box), s.original), 0.005 * s.diag);
  EXPECT_EQ(moved_outside(input, out, s.box, 0.0), 0u);
}

// (Restoration on a Polyhedron_3: Generic.RestoreTakesTheDentOut.)

// The rim join's scene: a capsule with a hole on its side (in `box`), a copy meshed otherwise
// (more segments and rings), the region round the box and the join's options.
struct CapsuleHole {
  SurfaceMesh capsule = scenes::capsule(1.0, 3.0);
  std::array<double, 6> box{-1.2, 0.2, -1.1, 1.2, 1.4, 1.1};
  SurfaceMesh holed = scenes::with_hole(capsule, box, 0.5);
  SurfaceMesh copy = scenes::capsule(1.0, 3.0, 10, 37, 45);
  std::array<double, 6> region{-1.7, -0.3, -1.6, 1.7, 1.9, 1.6};  // the box grown by 0.5
  RimPatchOptions ro = [] {
    RimPatchOptions o;
    o.gap = 0.03, o.offset = 0.06, o.follow = 0.05;
    return o;
  }();
};

// The rim join alone: the copy moved by a hundredth of the radius. The hole is closed with the
// copy's faces over it and a strip to its rim; the capsule's faces stay as they were.
TEST(RimPatch, ClosesAHoleFromAnotherMeshing) {
  CapsuleHole s;
  const SurfaceMesh &capsule = s.capsule, &holed = s.holed;
  const auto &box = s.box, &region = s.region;
  const RimPatchOptions& ro = s.ro;
  ASSERT_FALSE(inspect_mesh(holed).closed);
  SurfaceMesh& copy = s.copy;
  transform_mesh(copy, Transform::translation(0.004, 0.01, -0.003));
  SurfaceMesh out;
  const RimPatchResult r = patch_holes(holed, copy, box, region, ro, out);
  ASSERT_TRUE(r.ok) << r.failure << " (rims " << r.rims << ", patch " << r.patch_faces << ")";
  EXPECT_EQ(r.rims, 1u);
  EXPECT_GT(r.patch_faces, 0u);
  EXPECT_GT(r.strip_faces, 0u);
  EXPECT_LE(r.strip_deviation, ro.follow);
  const MeshReport rep = inspect_mesh(out);
  EXPECT_TRUE(rep.closed);
  EXPECT_TRUE(rep.manifold());
  EXPECT_EQ(rep.components, 1u);
  EXPECT_EQ(count_new_crossings_of(holed, out), 0u);
  EXPECT_LT(one_sided_distance(out, capsule), 0.03);  // the copy's surface: off by its move and meshing
  EXPECT_EQ(moved_outside(holed, out, box, 0.0), 0u);
  // The holed capsule's faces come first, in order: unchanged, but for those along the rim
  // that the curtain join split where the copy's surface passes through the rim.
  EXPECT_EQ(r.join, "curtain") << r.curtain_failure;
  ASSERT_GE(r.mesh_faces, holed.number_of_faces());
  auto corners = [](const SurfaceMesh& m, SurfaceMesh::Face_index f) {  // from the smallest point, in order
    std::vector<Point_3> c;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) c.push_back(m.point(v));
    std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
    return c;
  };
  std::vector<std::vector<Point_3>> first;
  for (auto f : out.faces())
    if (first.size() < r.mesh_faces) first.push_back(corners(out, f));
  // The faces away from the rim in order; the split ones cover what they covered.
  std::size_t at = 0;
  for (auto f : holed.faces()) {
    bool on_rim = false;
    for (auto h : CGAL::halfedges_around_face(holed.halfedge(f), holed))
      on_rim = on_rim || holed.is_border(holed.opposite(h));
    if (on_rim) continue;
    const auto c = corners(holed, f);
    while (at < first.size() && first[at] != c) ++at;
    ASSERT_LT(at, first.size()) << "a face away from the rim changed or moved";
    ++at;
  }
  auto area = [](const std::vector<Point_3>& c) { return std::sqrt(CGAL::squared_area(c[0], c[1], c[2])); };
  double before = 0, after = 0;
  for (auto f : holed.faces()) before += area(corners(holed, f));
  for (const auto& c : first) after += area(c);
  EXPECT_NEAR(after, before, 1e-9 * before);
  // A hole that reaches out of the box is not one of its holes; bad options are an Error.
  const std::array<double, 6> part{-1.2, 0.2, -1.1, 0.0, 1.4, 1.1};
  EXPECT_FALSE(patch_holes(holed, copy, part, region, ro, out).ok);
  RimPatchOptions bad = ro;
  bad.offset = 0;
  test::expect_error([&] { patch_holes(holed, copy, box, region, bad, out); }, ErrorCategory::invalid_argument,
                     {"offset"});
}

// The curtain join where the copy passes through the mesh at the rim: the copy is meshed
// otherwise (its facets cut inside the capsule's by up to 0.5% of the radius) and turned by
// half a degree, so that its curve on the curtain crosses the rim; the mesh's faces there are
// split at the crossings, and the result is closed, one piece, without new crossings, and on the copy
// inside the hole.
TEST(RimPatch, TheCurtainFollowsACopyThatCrossesTheRim) {
  CapsuleHole s;
  const SurfaceMesh& holed = s.holed;
  const SurfaceMesh& copy = s.copy;
  transform_mesh(s.copy, Transform::rotation(0, 0, 1, 0.5));  // up by x / 115: through the rim near x = 0
  SurfaceMesh out;
  const RimPatchResult r = patch_holes(holed, copy, s.box, s.region, s.ro, out);
  ASSERT_TRUE(r.ok) << r.failure;
  EXPECT_EQ(r.join, "curtain") << r.curtain_failure;
  EXPECT_GT(r.mesh_faces, holed.number_of_faces());  // rim faces split where the copy crosses the rim
  EXPECT_GT(r.strip_faces, 0u);
  EXPECT_LE(r.strip_deviation, 0.02);
  const MeshReport rep = inspect_mesh(out);
  EXPECT_TRUE(rep.closed);
  EXPECT_TRUE(rep.manifold());
  EXPECT_EQ(rep.components, 1u);
  EXPECT_EQ(count_new_crossings_of(holed, out), 0u);
  EXPECT_FALSE(CGAL::Polygon_mesh_processing::does_self_intersect(out));
  // The patch and the strip (the faces after the mesh's) lie on the copy, the strip within
  // its height (the rim's distance from the copy).
  {
    SurfaceMesh added;
    std::vector<SurfaceMesh::Face_index> later;
    std::size_t i = 0;
    for (auto f : out.faces())
      if (i++ >= r.mesh_faces) later.push_back(f);
    const CGAL::Face_filtered_graph<SurfaceMesh> part(out, later);
    CGAL::copy_face_graph(part, added);
    ASSERT_GT(added.number_of_faces(), 0u);
    EXPECT_LE(one_sided_distance(added, copy), 1.25 * r.strip_deviation);  // the wall leans a little
  }
  EXPECT_EQ(moved_outside(holed, out, s.box, 0.0), 0u);
}

// A hole pinched at a point: two wedges of the fan round a vertex on the capsule's top, on
// opposite sides, taken off (the vertex then duplicated, as a mesh reader or CGAL's repair
// leaves it). The curtain would touch itself at the pinch, so the faces round it are taken
// off first and the patch covers them; the result is closed, one piece, without new crossings.
TEST(RimPatch, ThePinchOfAHoleIsTakenOffBeforeTheCurtain) {
  CapsuleHole s;
  SurfaceMesh holed = s.capsule;
  SurfaceMesh::Vertex_index top;
  for (auto v : holed.vertices())
    if (top == SurfaceMesh::Vertex_index() ||
        CGAL::squared_distance(holed.point(v), Point_3(0, 1, 0)) < CGAL::squared_distance(holed.point(top), Point_3(0, 1, 0)))
      top = v;
  std::vector<SurfaceMesh::Face_index> fan;
  for (auto h : CGAL::halfedges_around_target(holed.halfedge(top), holed)) fan.push_back(holed.face(h));
  ASSERT_EQ(fan.size(), 6u);
  auto corners = [](const SurfaceMesh& m, SurfaceMesh::Face_index f) {
    std::vector<Point_3> c;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) c.push_back(m.point(v));
    std::sort(c.begin(), c.end());
    return c;
  };
  const std::vector<Point_3> left[2] = {corners(holed, fan[2]), corners(holed, fan[5])};  // the pinch's faces
  for (std::size_t k : {0u, 1u, 3u, 4u}) CGAL::Euler::remove_face(holed.halfedge(fan[k]), holed);
  CGAL::Polygon_mesh_processing::duplicate_non_manifold_vertices(holed);
  ASSERT_EQ(inspect_mesh(holed).border_edges, 8u);  // two wedges of two faces: four border edges each
  const std::array<double, 6> box{-0.5, 0.6, -0.5, 0.5, 1.2, 0.5};
  SurfaceMesh out;
  const RimPatchResult r = patch_holes(holed, s.copy, box, s.region, s.ro, out);
  ASSERT_TRUE(r.ok) << r.failure;
  EXPECT_EQ(r.join, "curtain") << r.curtain_failure;
  for (auto f : out.faces())  // the faces round the pinch are off
    for (const auto& c : left) EXPECT_NE(corners(out, f), c);
  const MeshReport rep = inspect_mesh(out);
  EXPECT_TRUE(rep.closed);
  EXPECT_TRUE(rep.manifold());
  EXPECT_EQ(rep.components, 1u);
  EXPECT_EQ(count_new_crossings_of(holed, out), 0u);
  EXPECT_FALSE(PMP::does_self_intersect(out));  // CGAL's own test: the capsule is clean
  EXPECT_EQ(moved_outside(holed, out, box, 0.0), 0u);
}

TEST(Deformation, BendsACapsuleAtItsMiddle) {
  const SurfaceMesh m = scenes::capsule(1.0, 3.0);
  std::vector<std::size_t> fixed, moving;
  for (auto f : m.faces()) {
    double x = 0;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) x += m.point(v).x() / 3;
    if (x < -1.5) fixed.push_back(f.idx());
    if (x > 1.5) moving.push_back(f.idx());
  }
  const RigidDeformer deformer(m, fixed, moving);  // selections made once, used for every angle
  for (double angle : {30.0, 60.0, 90.0}) {
    SCOPED_TRACE(angle);
    const Transform move = Transform::rotation(0, 0, 1, angle, {0, 0, 0});
    SurfaceMesh out;
    const ComposeResult r = deformer.apply(move, ComposeOptions(), out);
    ASSERT_EQ(r.status, ComposeStatus::composed) << r.message;
    const MeshReport rep = inspect_mesh(out);
    EXPECT_TRUE(rep.closed);
    EXPECT_TRUE(rep.manifold());
    EXPECT_EQ(rep.components, 1u);
    EXPECT_FALSE(PMP::does_self_intersect(out));
    std::set<std::array<double, 3>> at;
    for (auto v : out.vertices()) at.insert({out.point(v).x(), out.point(v).y(), out.point(v).z()});
    std::size_t lost_fixed = 0, lost_moving = 0;
    for (auto f : fixed)
      for (auto v : CGAL::vertices_around_face(m.halfedge(SurfaceMesh::Face_index(f)), m))
        lost_fixed += !at.count({m.point(v).x(), m.point(v).y(), m.point(v).z()});
    for (auto f : moving)
      for (auto v : CGAL::vertices_around_face(m.halfedge(SurfaceMesh::Face_index(f)), m)) {
        const auto q = move.apply({m.point(v).x(), m.point(v).y(), m.point(v).z()});
        lost_moving += !at.count(q);
      }
    EXPECT_EQ(lost_fixed, 0u);
    EXPECT_EQ(lost_moving, 0u);
  }
  // (on a Polyhedron_3: Generic.DeformerBendsACapsuleAsTheMotionSays)
  SurfaceMesh sink;
  test::expect_error([&] { deformer.apply(Transform::mirror(1, 0, 0), ComposeOptions(), sink); },
                     ErrorCategory::invalid_argument, {"mirrors"});
  test::expect_error([&] { RigidDeformer(m, {}, moving); }, ErrorCategory::empty_selection, {"fixed"});
}

TEST(Deformation, AForearmCutOffFromItsHandIsSplit) {
  // The man's left forearm turned by 45 degrees at the elbow (the gallery's Fig. 7): the cut
  // leaves the turned hand apart from the forearm, closed by the seam. The result is closed
  // and crosses nothing new, but in two pieces where the man is one: `split`, not composed.
  SurfaceMesh man;
  read_mesh(test::sample("man.off"), man);
  ASSERT_EQ(inspect_mesh(man).components, 1u);
  std::vector<std::size_t> fixed = select_faces(man, parse_selection("box:-0.08,-1,-1,0.08,1,1"));
  for (auto f : select_faces(man, parse_selection("box:-1,-1,0.22,1,1,1"))) fixed.push_back(f);
  std::sort(fixed.begin(), fixed.end());
  fixed.erase(std::unique(fixed.begin(), fixed.end()), fixed.end());
  const auto moving = select_faces(man, parse_selection("sphere:0.12,-0.1,-0.03,0.05"));
  SurfaceMesh out;
  const ComposeResult r =
      RigidDeformer(man, fixed, moving).apply(Transform::rotation(1, 0, 0, -45, {0.125, -0.075, 0.12}), ComposeOptions(), out);
  ASSERT_EQ(r.status, ComposeStatus::split) << to_string(r.status) << " " << r.message;
  EXPECT_TRUE(is_flawed(r.status));
  const MeshReport rep = inspect_mesh(out);
  EXPECT_EQ(rep.components, 2u);
  EXPECT_EQ(r.pieces, rep.components);
  EXPECT_TRUE(rep.closed);
  EXPECT_EQ(r.new_self_intersections, 0u);
}

TEST(Deformation, TwoTurnedHeadsJoinWhereTheCowsCoincide) {
  // The gallery's Fig. 10, first step: the cow's head turned left and right by deformation, the
  // two composed (body and left head from one, right head from the other). Near the neck the
  // two cows' surfaces coincide, so A's and B's cut curves lie on top of each other and the
  // seam between them is a row of triangles of no area; they are taken out (53 new crossing
  // pairs before 2026-12-25): one closed piece, no crossing pair but the cow's own 101 (in its
  // tail, kept from the left cow), with the seam's strips and without them.
  SurfaceMesh cow;
  read_mesh(test::sample("cow.off"), cow);
  const auto body = select_faces(cow, parse_selection("box:-0.6,-0.4,-0.3,0.1,0.4,0.3"));
  const RigidDeformer head(cow, body, select_faces(cow, parse_selection("sphere:0.42,0.17,0,0.12")));
  SurfaceMesh left, right, out;
  ASSERT_EQ(head.apply(Transform::rotation(0, 1, 0, -45, {0.22, 0.12, 0}), ComposeOptions(), left).status,
            ComposeStatus::composed);
  ASSERT_EQ(head.apply(Transform::rotation(0, 1, 0, 45, {0.22, 0.12, 0}), ComposeOptions(), right).status,
            ComposeStatus::composed);
  std::vector<std::size_t> keep_a = select_faces(left, parse_selection("box:-0.6,-0.4,-0.3,0.1,0.4,0.3"));
  for (auto f : select_faces(left, parse_selection("sphere:0.36,0.17,0.14,0.09"))) keep_a.push_back(f);
  std::sort(keep_a.begin(), keep_a.end());
  keep_a.erase(std::unique(keep_a.begin(), keep_a.end()), keep_a.end());
  const auto keep_b = select_faces(right, parse_selection("sphere:0.36,0.17,-0.14,0.09"));
  std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> own;
  PMP::self_intersections(cow, std::back_inserter(own));
  for (bool strips : {true, false}) {
    SCOPED_TRACE(strips);
    ComposeOptions o;
    o.resolution = 96;
    o.seam_strips = strips;
    const ComposeResult r = compose(left, keep_a, right, keep_b, o, out);
    EXPECT_EQ(r.status, ComposeStatus::composed) << to_string(r.status) << " " << r.message;
    EXPECT_TRUE(r.exact_seam);
    const MeshReport rep = inspect_mesh(out);
    EXPECT_TRUE(rep.closed && rep.manifold());
    EXPECT_EQ(rep.components, 1u);
    EXPECT_EQ(rep.degenerate_faces, 0u);
    std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> pairs;
    PMP::self_intersections(out, std::back_inserter(pairs));
    EXPECT_EQ(pairs.size(), own.size());
    EXPECT_EQ(r.new_self_intersections, 0u);
  }
}

// A figure built from four capsules in three compositions: a body, two arms, a leg.
constexpr const char* figure_scene = R"({"steps": [
  {"op": "load", "file": "body.off", "as": "body"},
  {"op": "load", "file": "arm.off", "as": "arm"},
  {"op": "move", "mesh": "arm", "transform": "rotate:0,0,1,90;translate:1.5,2,0", "as": "arm1"},
  {"op": "compose", "a": "body", "b": "arm1", "as": "one_arm", "keep_b": "box:0,2.5,-2,3,5,2",
   "keep_a": ["box:-5,-2,-2,0.7,2,2", "box:2.3,-2,-2,5,2,2", "box:0.7,-2,-2,2.3,-0.2,2"]},
  {"op": "move", "mesh": "arm", "transform": "rotate:0,0,1,90;translate:-1.5,2,0", "as": "arm2"},
  {"op": "compose", "a": "one_arm", "b": "arm2", "as": "two_arms", "keep_b": "box:-3,2.5,-2,0,5,2",
   "keep_a": ["box:-5,-2,-2,-2.3,2,2", "box:-0.7,-2,-2,5,5,2", "box:-2.3,-2,-2,-0.7,-0.2,2"]},
  {"op": "save", "mesh": "two_arms", "file": "two_arms.off"},
  {"op": "move", "mesh": "arm", "transform": "rotate:0,0,1,-90;translate:0,-2,0", "as": "leg"},
  {"op": "compose", "a": "two_arms", "b": "leg", "as": "figure", "keep_b": "box:-1,-5,-2,1,-2.5,2",
   "keep_a": ["box:-5,-2,-2,-0.8,5,2", "box:0.8,-2,-2,5,5,2", "box:-0.8,0.2,-2,0.8,5,2"]},
  {"op": "save", "mesh": "figure", "file": "figure.off"}
]})";

TEST(Scene, BuildsAFigureFromFourModels) {
  const auto dir = test::scratch_dir();
  write_mesh(dir / "body.off", scenes::capsule(1.0, 3.0));
  write_mesh(dir / "arm.off", scenes::capsule(0.5, 1.5));
  test::write_text(dir / "figure.json", figure_scene);
  std::vector<std::string> seen;
  const SceneReport r = run_scene(dir / "figure.json", [&](const SceneStep& s) { seen.push_back(s.op); });
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(r.steps.size(), 10u);
  EXPECT_EQ(seen.size(), 10u);
  EXPECT_EQ(r.steps[3].status, "composed");
  SurfaceMesh figure;
  read_mesh(dir / "figure.off", figure);
  const MeshReport rep = inspect_mesh(figure);
  EXPECT_TRUE(rep.closed);
  EXPECT_TRUE(rep.manifold());
  EXPECT_EQ(rep.components, 1u);
  EXPECT_EQ(rep.vertices + rep.faces - rep.edges, 2u);  // genus 0: the limbs are joined, not looped
  EXPECT_FALSE(PMP::does_self_intersect(figure));
  // All four parts are there: the far ends of the limbs and of the body.
  const auto b = scenes::box_of(figure);
  EXPECT_NEAR(b[0], -4.0, 1e-9);
  EXPECT_NEAR(b[3], 4.0, 1e-9);
  EXPECT_NEAR(b[4], 4.0, 1e-9);   // the arms' tips
  EXPECT_NEAR(b[1], -4.0, 1e-9);  // the leg's tip
}

TEST(Scene, AFailingStepStopsTheSceneAndKeepsWhatWasWritten) {
  const auto dir = test::scratch_dir();
  write_mesh(dir / "arm.off", scenes::capsule(0.5, 1.5));
  test::write_text(dir / "bad.json", R"({"steps": [
    {"op": "load", "file": "arm.off", "as": "arm"},
    {"op": "save", "mesh": "arm", "file": "copy.off"},
    {"op": "load", "file": "nobody.off", "as": "nobody"},
    {"op": "save", "mesh": "arm", "file": "never.off"}]})");
  const SceneReport r = run_scene(dir / "bad.json");
  EXPECT_FALSE(r.ok);
  ASSERT_EQ(r.steps.size(), 3u);
  EXPECT_NE(r.message.find("step 3 (load)"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("nobody.off"), std::string::npos) << r.message;
  EXPECT_TRUE(std::filesystem::exists(dir / "copy.off"));
  EXPECT_FALSE(std::filesystem::exists(dir / "never.off"));
  // Two parts that do not meet: compose's status stops the scene.
  test::write_text(dir / "apart.json", R"({"steps": [
    {"op": "load", "file": "arm.off", "as": "arm"},
    {"op": "move", "mesh": "arm", "transform": "translate:0,10,0", "as": "far"},
    {"op": "compose", "a": "arm", "b": "far", "keep_a": "box:-9,-9,-9,9,1,9", "keep_b": "box:-9,9,-9,9,19,9",
     "as": "x"}]})");
  const SceneReport apart = run_scene(dir / "apart.json");
  EXPECT_FALSE(apart.ok);
  EXPECT_EQ(apart.steps.back().status, "no_overlap");
  // A save over an input fails as it runs.
  const SceneReport over = run_scene_text(
      R"({"steps": [{"op": "load", "file": "arm.off"}, {"op": "save", "mesh": "arm", "file": "arm.off"}]})", dir);
  EXPECT_FALSE(over.ok);
  EXPECT_NE(over.message.find("step 2 (save)"), std::string::npos) << over.message;
  // A face list is read from the scene's folder, and the scene never saves over it.
  SurfaceMesh arm;
  read_mesh(dir / "arm.off", arm);
  std::string list;
  for (auto f : select_faces(arm, BoxSelection{{-9, -9, -9}, {-0.75, 9, 9}})) list += std::to_string(f) + " ";
  test::write_text(dir / "left.txt", list);
  const SceneReport faces = run_scene_text(
      R"({"steps": [{"op": "load", "file": "arm.off"},
                    {"op": "deform", "mesh": "arm", "keep_fixed": "faces:left.txt", "keep_moved": "box:0.75,-9,-9,9,9,9",
                     "move": "rotate:0,0,1,45", "as": "bent"},
                    {"op": "save", "mesh": "bent", "file": "left.txt"}]})",
      dir);
  ASSERT_EQ(faces.steps.size(), 3u) << faces.message;
  EXPECT_TRUE(faces.steps[1].ok) << faces.steps[1].message;
  EXPECT_FALSE(faces.steps[2].ok);
  EXPECT_EQ(test::read_text(dir / "left.txt"), list);
}

// The whole scene is checked before its first step runs: each fault below is refused with an
// Error naming the step and the field, and the scene's first step (a save) writes nothing.
TEST(Scene, IsCheckedWholeBeforeAnyStepRuns) {
  const auto dir = test::scratch_dir();
  write_mesh(dir / "arm.off", scenes::capsule(0.5, 1.5));
  const std::string head = R"({"steps": [{"op": "load", "file": "arm.off", "as": "arm"},
    {"op": "save", "mesh": "arm", "file": "written.off"}, )";
  const std::vector<std::pair<std::string, std::vector<std::string>>> faults{
      {R"({"op": "compose", "a": "arm", "b": "nobody", "keep_a": "box:-9,-9,-9,0,9,9", "keep_b": "box:0,-9,-9,9,9,9", "as": "x"})",
       {"step 3 (compose)", "no mesh named 'nobody'"}},
      {R"({"op": "explode"})", {"step 3 (explode)", "unknown op", "load, move"}},
      {R"({"file": "x.off"})", {"step 3 (?)", "needs \"op\""}},
      {R"(17)", {"step 3", "not an object"}},
      {R"({"op": "move", "mesh": "arm", "transfrom": "scale:2"})", {"step 3 (move)", "unknown field \"transfrom\""}},
      {R"({"op": "move", "mesh": "arm"})", {"step 3 (move)", "needs \"transform\""}},
      {R"({"op": "move", "mesh": "arm", "transform": "scale:0"})", {"step 3 (move)", "\"transform\"", "scale"}},
      {R"({"op": "deform", "mesh": "arm", "keep_fixed": "box:1,2", "keep_moved": "box:0,0,0,1,1,1", "move": "scale:2", "as": "d"})",
       {"step 3 (deform)", "\"keep_fixed\"", "box:x0,y0,z0,x1,y1,z1"}},
      {R"({"op": "deform", "mesh": "arm", "keep_fixed": [], "keep_moved": "box:0,0,0,1,1,1", "move": "scale:2", "as": "d"})",
       {"step 3 (deform)", "empty list of selections"}},
      {R"({"op": "compose", "a": "arm", "b": "arm", "keep_a": "faces:", "keep_b": "box:0,0,0,1,1,1", "as": "x"})",
       {"step 3 (compose)", "'faces:' needs a file name"}},
      {R"({"op": "compose", "a": "arm", "b": "arm", "keep_a": "box:0,0,0,1,1,1", "keep_b": "box:0,0,0,1,1,1", "resolution": 5000, "as": "x"})",
       {"step 3 (compose)", "\"resolution\" must be a whole number in 0..4096"}},
      {R"({"op": "snap", "a": "arm", "b": "arm", "iterations": 2.5, "as": "s"})", {"step 3 (snap)", "\"iterations\""}},
      {R"({"op": "cut", "mesh": "arm", "stroke": [[0, 0, 0], [1, 1]], "as": ["p", "q"]})",
       {"step 3 (cut)", "\"stroke\" points must be [x, y, z]"}},
      {R"({"op": "cut", "mesh": "arm", "stroke": [[0, 0, 0]], "as": "p"})", {"step 3 (cut)", "[name of part 1, name of part 2]"}},
      {R"({"op": "fill", "mesh": "arm", "database": "db", "box": [0, 0, 0], "as": "f"})", {"step 3 (fill)", "\"box\" must be 6 numbers"}},
      {R"({"op": "align", "mesh": "arm", "to": "arm", "scale": "yes"})", {"step 3 (align)", "\"scale\" must be true or false"}},
      {R"({"op": "save", "mesh": "arm", "file": ""})", {"step 3 (save)", "\"file\" is empty"}},
  };
  for (const auto& [step, words] : faults) {
    test::expect_error([&] { run_scene_text(head + step + "]}", dir); }, ErrorCategory::invalid_argument, words);
    test::expect_error([&] { check_scene_text(head + step + "]}"); }, ErrorCategory::invalid_argument, words);
    EXPECT_FALSE(std::filesystem::exists(dir / "written.off")) << step;
  }
  test::expect_error([&] { run_scene_text("{", dir); }, ErrorCategory::invalid_argument, {"not valid JSON"});
  test::expect_error([&] { run_scene_text("{}", dir); }, ErrorCategory::invalid_argument, {"\"steps\""});
  // A well-formed scene passes the check without any file being read (a face list on
  // /dev/zero, after white space parse_selection trims, would never end); the names a step makes
  // (a load's stem, a cut's two parts, a move's mesh) are known to the steps after it.
  EXPECT_NO_THROW(check_scene_text(R"({"steps": [{"op": "load", "file": "nowhere/leg.off"},
    {"op": "cut", "mesh": "leg", "stroke": [[0, 0, 0], [1, 0, 0]], "as": ["upper", "lower"]},
    {"op": "move", "mesh": "upper", "transform": "translate:1,0,0"},
    {"op": "compose", "a": "upper", "b": "lower", "keep_a": ["box:0,0,0,1,1,1", "\n faces:/dev/zero"], "keep_b": "sphere:0,0,0,1", "as": "x"},
    {"op": "save", "mesh": "x", "file": "x.off"}]})"));
}

}  // namespace
}  // namespace graft
