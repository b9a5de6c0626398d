// SPDX-License-Identifier: GPL-3.0-or-later
// Stroke cutting on a generated shape with a crease and on the cow's leg, against the
// shortest loop around that leg found by brute force (plane slices).
#include "test_support.h"

#include <graft/core/mesh_report.h>
#include <graft/cutting/stroke_cut.h>
#include <graft/io/read_mesh.h>

#include <CGAL/Polygon_mesh_slicer.h>
#include <CGAL/boost/graph/Euler_operations.h>

#include <cmath>
#include <vector>

using namespace graft;

namespace {

constexpr double pi = 3.14159265358979323846;

// Two unit spheres centred at z = -0.6 and z = +0.6, united: a surface of revolution with a
// concave crease, the circle of radius 0.8 at z = 0. `n` rings per sphere, `m` segments.
test::Soup peanut(int n, int m) {
  test::Soup s;
  const double theta0 = std::acos(-0.6);  // the upper sphere's polar angle at the crease
  s.points.push_back({0, 0, 1.6});        // top pole
  for (int i = 1; i <= n; ++i)            // the upper sphere down to the crease ring
    for (int j = 0; j < m; ++j) {
      const double t = theta0 * i / n, phi = 2 * pi * j / m;
      s.points.push_back({std::sin(t) * std::cos(phi), std::sin(t) * std::sin(phi), i == n ? 0.0 : 0.6 + std::cos(t)});
    }
  for (int i = n - 1; i >= 1; --i)  // the lower sphere, mirrored
    for (int j = 0; j < m; ++j) {
      const double t = theta0 * i / n, phi = 2 * pi * j / m;
      s.points.push_back({std::sin(t) * std::cos(phi), std::sin(t) * std::sin(phi), -0.6 - std::cos(t)});
    }
  s.points.push_back({0, 0, -1.6});
  const std::size_t rings = 2 * n - 1, bottom = s.points.size() - 1;
  auto at = [&](std::size_t ring, int j) { return 1 + ring * m + static_cast<std::size_t>((j + m) % m); };
  for (int j = 0; j < m; ++j) s.faces.push_back({0, at(0, j), at(0, j + 1)});
  for (std::size_t r = 0; r + 1 < rings; ++r)
    for (int j = 0; j < m; ++j) {
      s.faces.push_back({at(r, j), at(r + 1, j), at(r + 1, j + 1)});
      s.faces.push_back({at(r, j), at(r + 1, j + 1), at(r, j + 1)});
    }
  for (int j = 0; j < m; ++j) s.faces.push_back({bottom, at(rings - 1, j + 1), at(rings - 1, j)});
  return s;
}

SurfaceMesh cow() {
  SurfaceMesh m;
  read_mesh(test::sample("cow.off").string(), m);
  return m;
}

// The cow's front-left leg: its axis point at height y, near (0.1, y, 0.075).
const std::array<double, 3> leg{0.1, -0.2, 0.075};

// The closed cross-section of `m` by a plane through `at` that winds around `at` (so it goes
// round the limb there), or nothing.
std::vector<Point_3> section_around(const SurfaceMesh& m, const Kernel::Plane_3& plane,
                                    const std::array<double, 3>& at) {
  CGAL::Polygon_mesh_slicer<SurfaceMesh, Kernel> slicer(m);
  std::vector<std::vector<Point_3>> lines;
  slicer(plane, std::back_inserter(lines));
  const Point_3 o(at[0], at[1], at[2]);
  const Kernel::Vector_3 u = plane.base1() / std::sqrt(plane.base1().squared_length()),
                         w = plane.base2() / std::sqrt(plane.base2().squared_length());
  for (const auto& l : lines) {
    if (l.size() < 4 || CGAL::squared_distance(l.front(), l.back()) > 1e-12) continue;  // closed only
    double turn = 0;  // winding angle of the loop about `at`, in the plane
    for (std::size_t i = 1; i < l.size(); ++i) {
      const double a = std::atan2((l[i - 1] - o) * w, (l[i - 1] - o) * u),
                   b = std::atan2((l[i] - o) * w, (l[i] - o) * u);
      double d = b - a;
      while (d > pi) d -= 2 * pi;
      while (d < -pi) d += 2 * pi;
      turn += d;
    }
    if (std::abs(turn) > pi) return l;
  }
  return {};
}

double length(const std::vector<Point_3>& l) {
  double s = 0;
  for (std::size_t i = 1; i < l.size(); ++i) s += std::sqrt(CGAL::squared_distance(l[i - 1], l[i]));
  return s;
}

// A stroke over the front third of the leg: the section at `y`, points within 60 degrees of +x.
std::vector<std::array<double, 3>> leg_stroke(const SurfaceMesh& m, double y) {
  const auto loop = section_around(m, Kernel::Plane_3(0, 1, 0, -y), {leg[0], y, leg[2]});
  std::vector<std::pair<double, std::array<double, 3>>> arc;
  double cx = 0, cz = 0;
  for (const auto& p : loop) cx += p.x() / loop.size(), cz += p.z() / loop.size();
  for (const auto& p : loop) {
    const double phi = std::atan2(p.z() - cz, p.x() - cx);
    if (std::abs(phi) < pi / 3) arc.push_back({phi, {p.x(), p.y(), p.z()}});
  }
  std::sort(arc.begin(), arc.end());
  std::vector<std::array<double, 3>> stroke;
  for (const auto& a : arc) stroke.push_back(a.second);
  return stroke;
}

void expect_clean_parts(const StrokeCutResult& r, std::size_t input_faces) {
  ASSERT_EQ(r.status, StrokeCutStatus::cut) << to_string(r.status) << ": " << r.message << " (stroke "
                                            << r.stroke_faces.size() << " faces, loop " << r.loop_faces.size() << ")";
  EXPECT_EQ(r.parts[0].number_of_faces() + r.parts[1].number_of_faces(), input_faces);
  for (int s = 0; s < 2; ++s) {
    const MeshReport rep = inspect_mesh(r.parts[s]);
    EXPECT_TRUE(rep.manifold()) << "part " << s;
    EXPECT_EQ(rep.components, 1u) << "part " << s;
    EXPECT_EQ(r.boundary_loops[s], 1u) << "part " << s;  // the input is closed: one new loop
    EXPECT_EQ(rep.border_loops, 1u) << "part " << s;
  }
}

}  // namespace

TEST(StrokeCut, FollowsTheCreaseBetweenTwoSpheres) {
  const SurfaceMesh m = test::to_mesh(peanut(24, 64));
  const StrokeCutter cutter(m);
  std::vector<std::array<double, 3>> stroke;  // a rough arc 0.15 above the crease, a third around
  for (int i = 0; i <= 10; ++i) {
    const double phi = 2 * pi / 3 * i / 10, z = 0.15, r = std::sqrt(1 - (z - 0.6) * (z - 0.6));
    stroke.push_back({r * std::cos(phi), r * std::sin(phi), z + 0.01 * std::sin(7.0 * i)});
  }
  StrokeCutOptions opt;
  opt.width = 6;  // the band must reach the crease from where the loop passes
  const StrokeCutResult r = cutter.cut(stroke, opt);
  expect_clean_parts(r, m.number_of_faces());
  // The new border runs along the crease ring (z = 0), all the way round.
  for (int s = 0; s < 2; ++s) {
    const SurfaceMesh& p = r.parts[s];
    for (auto h : p.halfedges())
      if (p.is_border(h)) EXPECT_NEAR(p.point(p.target(h)).z(), 0.0, 1e-9);
  }
  EXPECT_NEAR(r.cut_length, 2 * pi * 0.8, 0.05);
}

TEST(StrokeCut, OpenMeshWithRemovedFaces) {
  // The creased shape with its top cap removed (removed elements left in place): an open mesh.
  SurfaceMesh m = test::to_mesh(peanut(24, 64));
  std::vector<SurfaceMesh::Face_index> cap;
  for (auto f : m.faces()) {
    bool top = true;
    for (auto v : m.vertices_around_face(m.halfedge(f))) top = top && m.point(v).z() > 1.4;
    if (top) cap.push_back(f);
  }
  ASSERT_FALSE(cap.empty());
  for (auto f : cap) CGAL::Euler::remove_face(m.halfedge(f), m);
  ASSERT_TRUE(m.has_garbage());
  const StrokeCutter cutter(m);
  std::vector<std::array<double, 3>> stroke;
  for (int i = 0; i <= 10; ++i) {
    const double phi = 2 * pi / 3 * i / 10, z = 0.15, r = std::sqrt(1 - (z - 0.6) * (z - 0.6));
    stroke.push_back({r * std::cos(phi), r * std::sin(phi), z});
  }
  StrokeCutOptions opt;
  opt.width = 6;
  const StrokeCutResult r = cutter.cut(stroke, opt);
  ASSERT_EQ(r.status, StrokeCutStatus::cut) << r.message;
  EXPECT_EQ(r.parts[0].number_of_faces() + r.parts[1].number_of_faces(), m.number_of_faces());
  std::size_t loops = 0;
  for (int s = 0; s < 2; ++s) {
    EXPECT_TRUE(inspect_mesh(r.parts[s]).manifold());
    loops += r.boundary_loops[s];
  }
  EXPECT_EQ(loops, 3u);  // the cut (on both parts) and the old hole
  // `side` follows faces(m): above the crease one side, below it the other.
  ASSERT_EQ(r.side.size(), m.number_of_faces());
  std::size_t i = 0;
  int above = -1, below = -1;
  for (auto f : m.faces()) {
    double z = 0;
    for (auto v : m.vertices_around_face(m.halfedge(f))) z += m.point(v).z() / 3;
    if (z > 0.05) {
      if (above < 0) above = r.side[i];
      EXPECT_EQ(r.side[i], above);
    } else if (z < -0.05) {
      if (below < 0) below = r.side[i];
      EXPECT_EQ(r.side[i], below);
    }
    ++i;
  }
  EXPECT_NE(above, below);
}

TEST(StrokeCut, CutsTheCowsLegNearItsShortestLoop) {
  const SurfaceMesh m = cow();
  const StrokeCutter cutter(m);
  const auto stroke = leg_stroke(m, leg[1]);
  ASSERT_GE(stroke.size(), 3u);
  const StrokeCutResult r = cutter.cut(stroke);
  expect_clean_parts(r, m.number_of_faces());
  // The leg is the smaller part, and it lies below the body.
  const int small = r.parts[0].number_of_faces() < r.parts[1].number_of_faces() ? 0 : 1;
  for (auto v : r.parts[small].vertices()) EXPECT_LT(r.parts[small].point(v).y(), -0.1);
  // Brute force: the shortest closed section around the leg, over heights and tilts.
  double shortest = 1e300;
  for (double y = -0.27; y <= -0.12; y += 0.01)
    for (double a = -0.4; a <= 0.41; a += 0.2)
      for (double b = -0.4; b <= 0.41; b += 0.2) {
        const Kernel::Vector_3 n(std::sin(a), std::cos(a) * std::cos(b), std::sin(b));
        const auto l = section_around(m, Kernel::Plane_3(Point_3(leg[0], y, leg[2]), n), {leg[0], y, leg[2]});
        if (!l.empty()) shortest = std::min(shortest, length(l));
      }
  ASSERT_LT(shortest, 1.0);
  EXPECT_LE(r.cut_length, 1.3 * shortest) << "shortest loop " << shortest;
  // The same stroke again: the same cut.
  const StrokeCutResult again = cutter.cut(stroke);
  EXPECT_EQ(again.side, r.side);
}

// The closed section of `m` by the plane through a stroke's first, middle and last points: the
// closed line passing nearest the middle point (empty when there is none).
static std::vector<Point_3> section_through(const SurfaceMesh& m, const std::vector<std::array<double, 3>>& stroke) {
  auto P = [&](std::size_t i) { return Point_3(stroke[i][0], stroke[i][1], stroke[i][2]); };
  const Point_3 p = P(0), q = P(stroke.size() / 2), s = P(stroke.size() - 1);
  CGAL::Polygon_mesh_slicer<SurfaceMesh, Kernel> slicer(m);
  std::vector<std::vector<Point_3>> lines;
  slicer(Kernel::Plane_3(p, q, s), std::back_inserter(lines));
  std::vector<Point_3> section;
  double nearest = 1e300;
  for (const auto& l : lines) {
    if (l.size() < 4 || CGAL::squared_distance(l.front(), l.back()) > 1e-12) continue;  // closed only
    for (const auto& x : l)
      if (CGAL::squared_distance(x, q) < nearest) nearest = CGAL::squared_distance(x, q), section = l;
  }
  return section;
}

// Cuts `m` along `stroke` with the default options, checks the parts are clean, and gives the
// result and the length of the section through the stroke (section_through).
static StrokeCutResult cut_beside_section(const SurfaceMesh& m, const std::vector<std::array<double, 3>>& stroke,
                                          double& section_length) {
  const StrokeCutResult r = StrokeCutter(m).cut(stroke);
  expect_clean_parts(r, m.number_of_faces());
  const std::vector<Point_3> section = section_through(m, stroke);
  EXPECT_FALSE(section.empty());
  section_length = section.empty() ? 0 : length(section);
  return r;
}

// Three points drawn across the camel's front leg, on one side: the paper's loop completion
// goes round more than the leg (twice the section's length); the section by the stroke's plane
// is shorter, and the cut follows it.
TEST(StrokeCut, TheStrokesPlaneGivesTheShorterLoop) {
  SurfaceMesh m;
  read_mesh(test::sample("camel.off").string(), m);
  const std::vector<std::array<double, 3>> stroke{{0.028131390135868975, -0.28304436144262995, 0.032759552571455783},
                                                  {0.040570873463395919, -0.27774068105352284, 0.021268188949406949},
                                                  {0.036483040958099344, -0.27606766954266637, 0.005014085362627518}};
  const StrokeCutter cutter(m);
  const StrokeCutResult r = cutter.cut(stroke);
  expect_clean_parts(r, m.number_of_faces());
  EXPECT_EQ(r.loop_way, 2);
  const std::vector<Point_3> section = section_through(m, stroke);
  ASSERT_FALSE(section.empty());
  EXPECT_LT(r.cut_length, 1.25 * length(section)) << "section " << length(section);
  EXPECT_GT(r.cut_length, 0.8 * length(section)) << "section " << length(section);
}

// Five points over a third of the armadillo's right wrist. Both of the stroke's banks grow
// round the wrist's far side and far up the arm; only near the stroke do they say which side
// a face is on. The cut goes round the wrist (it once went round the waist, 5.7 times as long).
TEST(StrokeCut, TheSidesAreToldNearTheStroke) {
  SurfaceMesh m;
  read_mesh(test::sample("armadillo.off").string(), m);
  const std::vector<std::array<double, 3>> stroke{{43.170291077142267, 64.082502391482436, -3.0553123058472638},
                                                  {45.715307053198359, 61.60426006232305, -1.0353500303216758},
                                                  {47.344556179528453, 57.66403183178614, -0.60679752234720297},
                                                  {47.638256646340572, 53.626394475282687, -1.7517446606492464},
                                                  {46.69285282604374, 50.188708788754646, -4.1029927552153858}};
  double section = 0;
  const StrokeCutResult r = cut_beside_section(m, stroke, section);
  EXPECT_LT(r.cut_length, 1.2 * section) << "section " << section;
  // The hand is the small part: under a tenth of the model.
  EXPECT_LT(std::min(r.parts[0].number_of_faces(), r.parts[1].number_of_faces()), m.number_of_faces() / 10);
}

// Five points across the cow's ear. The band is several rings wide on this coarse mesh; the cut
// along its creases would be a third longer than the shortest cut in the band (a detour round
// the ear's folds), so the shortest is made: about the section's length.
TEST(StrokeCut, ACreaseIsNotFollowedRoundADetour) {
  const SurfaceMesh m = cow();
  const std::vector<std::array<double, 3>> stroke{{0.33672908914852251, 0.24437442108732751, 0.063965619520426537},
                                                  {0.33517713197294391, 0.25463702155927292, 0.065370252494568556},
                                                  {0.32935390808142101, 0.26121411873477685, 0.069093882024471004},
                                                  {0.32032426117610663, 0.26064811160710394, 0.074346363754210609},
                                                  {0.31308692603781435, 0.25497017132250394, 0.078303187187964765}};
  double section = 0;
  const StrokeCutResult r = cut_beside_section(m, stroke, section);
  EXPECT_LT(r.cut_length, 1.15 * section) << "section " << section;
  // With no room for a detour, the crease cut is taken as it is: longer here.
  StrokeCutOptions creases;
  creases.crease_detour = 10;
  const StrokeCutResult c = StrokeCutter(m).cut(stroke, creases);
  ASSERT_EQ(c.status, StrokeCutStatus::cut);
  EXPECT_GT(c.cut_length, 1.2 * r.cut_length);
}

TEST(StrokeCut, AScreenStrokeProjectedThroughACamera) {
  const SurfaceMesh m = cow();
  const StrokeCutter cutter(m);
  Camera cam;
  cam.eye = {1.5, leg[1], leg[2]};  // looking at the leg from the front (+x)
  cam.target = {leg[0], leg[1], leg[2]};
  cam.up = {0, 1, 0};
  cam.fov_y_degrees = 20;
  std::vector<std::array<double, 2>> screen;
  for (int i = 0; i <= 20; ++i) screen.push_back({380.0 + i, 400.0 + 0.3 * i});  // short, nearly horizontal
  const auto stroke = project_screen_stroke(cutter, cam, screen);
  ASSERT_GE(stroke.size(), 10u);
  // On the side facing the camera, where the rays through those pixels go: the screen's
  // centre row is the eye's height, and at the leg's distance (1.4) a pixel of the 20-degree
  // field spans 1.4 tan(10 deg) / 400 = 0.0006, so the 20 pixels reach 0.012 from the axis.
  for (const auto& p : stroke) {
    EXPECT_GT(p[0], leg[0]);
    EXPECT_NEAR(p[1], leg[1], 0.01);
    EXPECT_NEAR(p[2], leg[2], 0.02);
  }
  const StrokeCutResult r = cutter.cut(stroke);
  expect_clean_parts(r, m.number_of_faces());
  // The cut is where the stroke is: the smaller part is the leg below it, and the new border
  // passes by every stroke point and stays at the stroke's height on the leg.
  const int small = r.parts[0].number_of_faces() < r.parts[1].number_of_faces() ? 0 : 1;
  const SurfaceMesh& foot = r.parts[small];
  EXPECT_LT(foot.number_of_faces(), m.number_of_faces() / 10);
  for (auto v : foot.vertices()) EXPECT_LT(foot.point(v).y(), -0.1);
  std::vector<Point_3> border;
  for (auto h : foot.halfedges())
    if (foot.is_border(h)) border.push_back(foot.point(foot.target(h)));
  ASSERT_FALSE(border.empty());
  double stroke_y = 0;
  for (const auto& p : stroke) {
    stroke_y += p[1] / stroke.size();
    double nearest = 1e300;
    for (const auto& b : border) nearest = std::min(nearest, CGAL::squared_distance(b, Point_3(p[0], p[1], p[2])));
    EXPECT_LT(std::sqrt(nearest), 0.03) << "stroke point " << p[0] << "," << p[1] << "," << p[2];
  }
  for (const auto& b : border) EXPECT_NEAR(b.y(), stroke_y, 0.05);
  // Round the leg: the border surrounds the leg's axis (it spans it in x and z).
  double x0 = 1e300, x1 = -1e300, z0 = 1e300, z1 = -1e300;
  for (const auto& b : border) x0 = std::min(x0, b.x()), x1 = std::max(x1, b.x()), z0 = std::min(z0, b.z()), z1 = std::max(z1, b.z());
  EXPECT_LT(x0, leg[0]);
  EXPECT_GT(x1, leg[0]);
  EXPECT_LT(z0, leg[2]);
  EXPECT_GT(z1, leg[2]);
}

TEST(StrokeCut, BadStrokesGiveAStatus) {
  const SurfaceMesh m = cow();
  const StrokeCutter cutter(m);
  EXPECT_EQ(cutter.cut({{5, 5, 5}, {6, 5, 5}}).status, StrokeCutStatus::stroke_off_surface);
  EXPECT_EQ(cutter.cut({}).status, StrokeCutStatus::stroke_off_surface);
  const auto on = leg_stroke(m, leg[1]);
  ASSERT_FALSE(on.empty());
  EXPECT_EQ(cutter.cut({on[on.size() / 2]}).status, StrokeCutStatus::stroke_too_short);
  test::expect_error([&] { cutter.cut({{0, 0, std::nan("")}}); }, ErrorCategory::invalid_argument, {"NaN"});
  StrokeCutOptions bad;
  bad.width = 0;
  test::expect_error([&] { cutter.cut(on, bad); }, ErrorCategory::invalid_argument, {"width"});
  test::expect_error([&] { StrokeCutter q(test::to_mesh(test::cube_soup(true))); }, ErrorCategory::invalid_mesh,
                     {"triangle"});
}
