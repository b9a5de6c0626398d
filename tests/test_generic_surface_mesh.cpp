// SPDX-License-Identifier: GPL-3.0-or-later
// The generic driver on graft::SurfaceMesh, through the compiled instantiations; and the
// driver's scenes, made here once for both mesh types.
#include "generic_tests.h"

#include "support/database_scenes.h"
#include "support/snap_scenes.h"

namespace generic_test {

using namespace graft;

const SnapScene& snap_scene() {
  static const SnapScene s = [] {
    SnapScene c;
    read_mesh(test::sample("cow.off"), c.cow);
    const auto b = CGAL::Polygon_mesh_processing::bbox(c.cow);
    c.diag = scenes::diagonal(scenes::box_of(c.cow));
    const double x0 = 0.5 * (b.xmin() + b.xmax()), d = 0.06 * (b.xmax() - b.xmin());
    c.lower = scenes::faces_where(c.cow, [&](const Point_3& p) { return p.x() < x0 + d; });
    c.upper_in_place = scenes::faces_where(c.cow, [&](const Point_3& p) { return p.x() > x0 - d; });
    c.upper = c.upper_in_place;
    scenes::move(c.upper, Transform::rotation(0.3, 1, 0.2, 3, {x0 + 0.25, 0.5 * (b.ymin() + b.ymax()), 0}));
    return c;
  }();
  return s;
}

const RepairScene& repair_scene() {
  static const RepairScene s = [] {
    RepairScene c;
    read_mesh(test::sample("cow.off"), c.cow);
    c.diag = scenes::diagonal(scenes::box_of(c.cow));
    c.box = scenes::box_near(c.cow, {-0.1, 0.4, 0.0}, 0.08 * c.diag);  // on its back
    c.dented = scenes::dented_in_box(c.cow, c.box);
    auto d = scenes::sample_database(GRAFT_SAMPLE_DATA_DIR, c.cow, "cow", 1);
    c.db = ModelDatabase(std::move(d.models), std::move(d.names));
    return c;
  }();
  return s;
}

const SurfaceMesh& capsule() {
  static const SurfaceMesh m = scenes::capsule(1.0, 3.0);
  return m;
}

const FillScene& fill_scene() {
  static const FillScene s = [] {
    FillScene c;
    c.hole = {-0.8, 0.2, -0.7, 0.8, 1.3, 0.7};
    c.box = {-1.4, -0.2, -1.3, 1.4, 1.3, 1.3};
    // with_hole takes the faces whose centroid lies in the box shrunk by the factor: 1, the hole's box
    c.holed = scenes::with_hole(capsule(), c.hole, 1.0);
    // The bull scaled into the capsule's box, and the capsule moved by about 0.002 (a re-meshed,
    // perturbed copy fills it with 200 new crossing pairs today: see the README's limits).
    auto d = scenes::sample_database(GRAFT_SAMPLE_DATA_DIR, capsule(), "capsule", 1);
    d.models.back() = capsule();
    scenes::move(d.models.back(), Transform::translation(0.002, 0.001, -0.001));
    c.db = ModelDatabase(std::move(d.models), std::move(d.names));
    return c;
  }();
  return s;
}

}  // namespace generic_test

INSTANTIATE_TYPED_TEST_SUITE_P(SurfaceMesh, Generic, ::testing::Types<graft::SurfaceMesh>);
