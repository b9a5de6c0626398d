// SPDX-License-Identifier: GPL-3.0-or-later
// Stroke cutting on a generated shape with a crease and on the cow's leg, against the
// shortest loop around that leg found by brute force (plane slices).
#include "test_support.h"

#include <graft/core/mesh_report.h>
#include <graft/cutting/stroke_cut.h>
#include <graft/io/read_mesh.h>

#include <CGAL/Polygon_mesh_slicer.h>
#include <CGAL/subdivision_method_3.h>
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

// Brute force: the shortest closed section of `m` around the cow's front-left leg, over heights
// and tilts.
double shortest_leg_loop(const SurfaceMesh& m) {
  double shortest = 1e300;
  for (double y = -0.27; y <= -0.12; y += 0.01)
    for (double a = -0.4; a <= 0.41; a += 0.2)
      for (double b = -0.4; b <= 0.41; b += 0.2) {
        const Kernel::Vector_3 n(std::sin(a), std::cos(a) * std::cos(b), std::sin(b));
        const auto l = section_around(m, Kernel::Plane_3(Point_3(leg[0], y, leg[2]), n), {leg[0], y, leg[2]});
        if (!l.empty()) shortest = std::min(shortest, length(l));
      }
  return shortest;
}

// Five points across the cow's ear.
std::vector<std::array<double, 3>> ear_stroke() {
  return {{0.33672908914852251, 0.24437442108732751, 0.063965619520426537},
          {0.33517713197294391, 0.25463702155927292, 0.065370252494568556},
          {0.32935390808142101, 0.26121411873477685, 0.069093882024471004},
          {0.32032426117610663, 0.26064811160710394, 0.074346363754210609},
          {0.31308692603781435, 0.25497017132250394, 0.078303187187964765}};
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
  const double shortest = shortest_leg_loop(m);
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
// along its creases can be longer than the shortest cut in the band (a detour round the ear's
// folds), and then the shortest is made: about the section's length.
TEST(StrokeCut, ACreaseIsNotFollowedRoundADetour) {
  const SurfaceMesh m = cow();
  const std::vector<std::array<double, 3>> stroke = ear_stroke();
  double section = 0;
  const StrokeCutResult r = cut_beside_section(m, stroke, section);
  EXPECT_LT(r.cut_length, 1.15 * section) << "section " << section;
  // The band's cut on its own: CutStages.ACreaseIsFollowedOnlyWithinItsDetour.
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

// A straight stroke of three points across the front of the cow's leg, on the cow as it is and
// after one, two and three Loop subdivisions (5,804 to 371,456 faces): a clean cut every time,
// round the leg near its shortest loop, about as long at every tessellation. (A straight
// stroke's plane is the one through its line and the surface's normal; a run of faces that
// wound round vertices once hemmed its own ends in after three subdivisions.)
TEST(StrokeCut, AStraightStrokeCutsTheLegAlikeAtEveryTessellation) {
  const std::vector<std::array<double, 3>> stroke{{0.126, -0.2, 0.061}, {0.126, -0.2, 0.075}, {0.126, -0.2, 0.089}};
  SurfaceMesh m = cow();
  const double shortest = shortest_leg_loop(m);
  std::vector<double> lengths;
  for (int level = 0; level <= 3; ++level) {
    if (level > 0) CGAL::Subdivision_method_3::Loop_subdivision(m, CGAL::parameters::number_of_iterations(1));
    const StrokeCutResult r = StrokeCutter(m).cut(stroke);
    SCOPED_TRACE("after " + std::to_string(level) + " subdivisions");
    expect_clean_parts(r, m.number_of_faces());
    const int small = r.parts[0].number_of_faces() < r.parts[1].number_of_faces() ? 0 : 1;
    for (auto v : r.parts[small].vertices()) EXPECT_LT(r.parts[small].point(v).y(), -0.1);
    EXPECT_LE(r.cut_length, 1.3 * shortest) << "shortest loop " << shortest;
    lengths.push_back(r.cut_length);
  }
  const auto [lo, hi] = std::minmax_element(lengths.begin(), lengths.end());
  EXPECT_LT(*hi, 1.15 * *lo);
}

// ---- The stages, one by one (cutting/internal/), on the creased shape of two spheres. ----

#include <graft/core/internal/graph_cut.h>
#include <graft/cutting/internal/band_cut.h>
#include <graft/cutting/internal/cut_smoothing.h>
#include <graft/cutting/internal/fuzzy_band.h>
#include <graft/cutting/internal/loop_completion.h>
#include <graft/cutting/internal/split_parts.h>
#include <graft/cutting/internal/stroke_banks.h>
#include <graft/cutting/internal/stroke_faces.h>

#include <thread>

namespace {
namespace cs = graft::internal::cutting;

// The face whose centroid is nearest p (brute force).
std::uint32_t nearest_face(const cs::CutGraph& g, const std::array<double, 3>& p) {
  std::uint32_t best = 0;
  double bd = 1e300;
  for (std::uint32_t f = 0; f < g.size(); ++f) {
    const double d = graft::internal::norm3(graft::internal::sub3(g.centroid[f], p));
    if (d < bd) bd = d, best = f;
  }
  return best;
}

// Points along the circle of latitude z of the upper sphere, from angle 0 to `turn` x 2 pi.
std::vector<std::array<double, 3>> arc_at(double z, double turn, int n) {
  std::vector<std::array<double, 3>> pts;
  const double r = std::sqrt(1 - (z - 0.6) * (z - 0.6));
  for (int i = 0; i <= n; ++i) {
    const double phi = 2 * pi * turn * i / n;
    pts.push_back({r * std::cos(phi), r * std::sin(phi), z});
  }
  return pts;
}

// The stroke's faces on the peanut for an arc at height z (through stage 1).
std::vector<std::uint32_t> stroke_on(const cs::CutGraph& g, double z, double turn) {
  std::vector<std::uint32_t> samples;
  for (const auto& p : arc_at(z, turn, 200)) samples.push_back(nearest_face(g, p));
  cs::RunScratch scratch;
  return cs::longest_face_run(g, samples, scratch);
}

double z_of(const cs::CutGraph& g, std::uint32_t f) { return g.centroid[f][2]; }

// The peanut with a stroke a third of the way round at z = 0.15 and its banks (stages 1, 2a).
struct PeanutStroke {
  SurfaceMesh m = test::to_mesh(peanut(24, 64));
  cs::CutGraph g = cs::make_cut_graph(m);
  std::vector<std::uint32_t> S = stroke_on(g, 0.15, 1.0 / 3);
  cs::StrokeBanks banks;
  PeanutStroke() { cs::grow_banks(g, S, banks); }
};

// The paper's loop for S (stage 2b) and the band `width` rings round it (stage 3); `why` is
// make_band's answer ("" when the band separates the stroke's sides).
struct LoopBand {
  std::vector<std::uint32_t> loop;
  cs::FuzzyBand band;
  std::string why;
};
LoopBand paper_loop_band(const cs::CutGraph& g, const std::vector<std::uint32_t>& S, const cs::StrokeBanks& banks,
                         int width) {
  LoopBand r;
  cs::LoopScratch ls;
  r.loop = cs::complete_loop(g, S, cs::loop_terms(g, S, 10.0, 1.0), banks, nullptr, ls);
  if (!r.loop.empty()) r.why = cs::make_band(g, r.loop, width, banks, r.band, S.size());
  return r;
}

}  // namespace

TEST(CutStages, TheStrokesFacesAreTheLongestRunAcrossAGap) {
  const SurfaceMesh m = test::to_mesh(peanut(24, 64));
  const cs::CutGraph g = cs::make_cut_graph(m);
  std::vector<std::uint32_t> samples;
  const auto pts = arc_at(0.15, 0.5, 200);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (i == 60) samples.push_back(cs::none);          // off the surface: the run breaks here
    if (i % 7 == 3 && i > 80) continue;                // sparse samples: jumps to bridge
    samples.push_back(nearest_face(g, pts[i]));
    if (i == 120) samples.push_back(samples[samples.size() - 2]);  // jitter back one face
  }
  cs::RunScratch scratch;
  const auto run = cs::longest_face_run(g, samples, scratch);
  ASSERT_GT(run.size(), 10u);
  for (std::size_t i = 1; i < run.size(); ++i) EXPECT_TRUE(g.adjacent(run[i - 1], run[i])) << i;
  std::vector<std::uint32_t> sorted = run;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end()) << "a face twice";
  // The longer piece (after the gap: samples 60-200) is the one kept: it ends at the arc's end.
  EXPECT_EQ(run.back(), nearest_face(g, pts.back()));
  EXPECT_EQ(run.front(), nearest_face(g, pts[60]));
}

TEST(CutStages, ARunThatWindsRoundAVertexIsMadeTaut) {
  const SurfaceMesh m = test::to_mesh(peanut(24, 64));
  const cs::CutGraph g = cs::make_cut_graph(m);
  // A run along a ring of faces that winds all the way round one vertex of it on the way.
  const auto S = stroke_on(g, 0.15, 0.25);
  ASSERT_GE(S.size(), 12u);
  const std::size_t at = S.size() / 2;
  const SurfaceMesh::Face_index f(S[at]);
  const auto v = m.target(m.halfedge(f));
  std::vector<std::uint32_t> fan;  // the faces round v, starting at S[at]
  auto h = m.halfedge(f);
  do {
    fan.push_back(static_cast<std::uint32_t>(m.face(h).idx()));
    h = m.opposite(m.next(h));
  } while (h != m.halfedge(f));
  ASSERT_EQ(m.target(h), v);
  std::vector<std::uint32_t> wound(S.begin(), S.begin() + static_cast<std::ptrdiff_t>(at));
  for (auto x : fan) wound.push_back(x);
  wound.insert(wound.end(), S.begin() + static_cast<std::ptrdiff_t>(at) + 1, S.end());
  const auto t = cs::taut(g, wound);
  // A path of faces still, from the same first to the same last face, with no face beside a
  // face two or more after it (within the eight looked at), and shorter than the winding one.
  EXPECT_EQ(t.front(), wound.front());
  EXPECT_EQ(t.back(), wound.back());
  EXPECT_LT(t.size(), wound.size());
  for (std::size_t i = 1; i < t.size(); ++i) EXPECT_TRUE(g.adjacent(t[i - 1], t[i])) << i;
  for (std::size_t i = 0; i < t.size(); ++i)
    for (std::size_t j = i + 2; j < std::min(t.size(), i + 10); ++j) EXPECT_FALSE(g.adjacent(t[i], t[j])) << i << " " << j;
}

TEST(CutStages, TheBanksMeetRoundTheFarSide) {
  const PeanutStroke p;
  const auto& [m, g, S, banks] = p;
  ASSERT_GE(S.size(), 10u);
  // Beside the stroke, one bank above it and the other below.
  const std::uint32_t above = nearest_face(g, arc_at(0.25, 1.0 / 6, 1)[1]);
  const std::uint32_t below = nearest_face(g, {arc_at(0.05, 1.0 / 6, 1)[1][0] * 0.99, arc_at(0.05, 1.0 / 6, 1)[1][1] * 0.99, 0.05});
  ASSERT_GE(banks.side[above], 0);
  ASSERT_GE(banks.side[below], 0);
  EXPECT_NE(banks.side[above], banks.side[below]);
  for (auto f : S) EXPECT_EQ(banks.side[f], -1);
  // They meet on the far side of the shape, near the stroke's height.
  cs::Corridor c;
  cs::meeting_corridor(g, banks, 2, c);
  const std::uint32_t far = nearest_face(g, arc_at(0.15, 2.0 / 3, 1)[1]);
  EXPECT_TRUE(c.in[far]);
  // Beside the stroke's middle the stroke itself parts the banks: no meeting there.
  for (std::size_t i = S.size() / 3; i < 2 * S.size() / 3; ++i)
    for (auto n : g.neighbour[S[i]]) EXPECT_FALSE(c.in[n]) << "beside stroke face " << i;
  // The work follows the reach: not every face was reached.
  EXPECT_LT(banks.reached.size(), g.size());
}

TEST(CutStages, TheLoopGoesRoundAndItsBandSeparatesTheSides) {
  const PeanutStroke p;
  const auto& [m, g, S, banks] = p;
  const auto terms = cs::loop_terms(g, S, 10.0, 1.0);
  cs::LoopScratch scratch;
  // The paper's loop: a closed path of faces, in order, that does not pass beside the
  // stroke's middle.
  const auto paper = cs::complete_loop(g, S, terms, banks, nullptr, scratch);
  ASSERT_FALSE(paper.empty());
  for (std::size_t i = 0; i < paper.size(); ++i)
    EXPECT_TRUE(g.adjacent(paper[i], paper[(i + 1) % paper.size()])) << i;
  for (std::size_t i = S.size(); i < paper.size(); ++i)
    for (std::size_t j = 2; j + 2 < S.size(); ++j) EXPECT_FALSE(g.adjacent(paper[i], S[j]));
  // Along the section by the stroke's plane: round the shape at the stroke's height.
  cs::Corridor corridor;
  cs::plane_corridor(g, m, arc_at(0.15, 1.0 / 3, 20), S, banks, corridor);
  ASSERT_TRUE(corridor.exists);
  const auto loop = cs::complete_loop(g, S, terms, banks, &corridor, scratch);
  ASSERT_FALSE(loop.empty());
  // It stays at the stroke's height and winds once round the axis (its faces' centroids zig
  // and zag along the strip of triangles: longer than the circle).
  double turn = 0;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const auto& a = g.centroid[loop[i]];
    const auto& b = g.centroid[loop[(i + 1) % loop.size()]];
    EXPECT_LT(std::abs(a[2] - 0.15), 0.12) << i;
    double d = std::atan2(b[1], b[0]) - std::atan2(a[1], a[0]);
    while (d > pi) d -= 2 * pi;
    while (d < -pi) d += 2 * pi;
    turn += d;
  }
  EXPECT_NEAR(std::abs(turn), 2 * pi, 1e-6);
  const double circle = 2 * pi * std::sqrt(1 - 0.45 * 0.45);
  EXPECT_LT(cs::loop_length(g, loop), 1.6 * circle);
  EXPECT_LE(cs::loop_length(g, loop), cs::loop_length(g, paper) + 1e-9);
  for (std::size_t i = 0; i < loop.size(); ++i) EXPECT_TRUE(g.adjacent(loop[i], loop[(i + 1) % loop.size()])) << i;
  cs::FuzzyBand band;
  EXPECT_EQ(cs::make_band(g, loop, 4, banks, band, S.size()), "");
  EXPECT_EQ(band.pieces, 2u);
  EXPECT_EQ(band.width, 4);
  const std::uint32_t top = nearest_face(g, {0, 0, 1.6}), bottom = nearest_face(g, {0, 0, -1.6});
  EXPECT_NE(band.side_of(top), band.side_of(bottom));
  // Only the smaller side (the cap above the loop) is listed face by face.
  std::size_t listed = 0;
  for (std::uint32_t f = 0; f < g.size(); ++f)
    if (!band.in_band(f) && band.piece[f] != cs::none && band.root(band.piece[f]) != band.rest) ++listed;
  EXPECT_GT(listed, 0u);
  EXPECT_LT(listed, g.size() / 2);
  EXPECT_NE(band.rest, cs::none);
}

TEST(CutStages, ALoopRoundAHandleDoesNotSeparate) {
  const SurfaceMesh m = test::to_mesh(test::torus_soup(1.0, 0.3, {0, 0, 0}, 48, 24));
  const cs::CutGraph g = cs::make_cut_graph(m);
  // A stroke over half of the tube's cross-section at angle 0 (the xz plane): the loop
  // completes the meridian, a loop that leaves the torus in one piece.
  std::vector<std::uint32_t> samples;
  for (int i = 0; i <= 100; ++i) {
    const double v = pi * i / 100;
    samples.push_back(nearest_face(g, {1.0 + 0.3 * std::cos(v), 0.0, 0.3 * std::sin(v)}));
  }
  cs::RunScratch rs;
  const auto S = cs::longest_face_run(g, samples, rs);
  cs::StrokeBanks banks;
  cs::grow_banks(g, S, banks);
  const LoopBand lb = paper_loop_band(g, S, banks, 4);
  ASSERT_FALSE(lb.loop.empty());
  EXPECT_NE(lb.why.find("does not cut the surface in two"), std::string::npos) << lb.why;
  EXPECT_EQ(lb.band.pieces, 1u);
}

TEST(CutStages, TheBandsCutFollowsTheCreaseAndSmoothingKeepsItClean) {
  const PeanutStroke p;
  const auto& [m, g, S, banks] = p;
  const LoopBand lb = paper_loop_band(g, S, banks, 6);
  ASSERT_EQ(lb.why, "");
  const cs::FuzzyBand& band = lb.band;
  graft::internal::StampedArray<std::uint32_t> node;
  const cs::BandCut creased = cs::cut_band(g, band, 1.0, 0.05, node);
  EXPECT_TRUE(creased.crease_kept);
  EXPECT_NEAR(creased.length, 2 * pi * 0.8, 0.05);
  // Without the crease weight the cut is the band's shortest, which here is the crease too
  // (the narrowest ring of a waist), no longer than the crease cut.
  const cs::BandCut shortest = cs::cut_band(g, band, 0.0, 0.05, node);
  EXPECT_LE(shortest.length, creased.length + 1e-9);
  // Smoothing: a band face pushed across the cut comes back, and the cut is as before.
  cs::Sides sides;
  cs::label_band(g, band, creased.side, sides);
  const double before = cs::cut_length(g, sides);
  EXPECT_NEAR(before, creased.length, 1e-9);
  std::uint32_t moved = cs::none;
  for (auto f : band.faces) {
    int other = 0;
    for (auto o : g.neighbour[f]) other += sides(o) != sides(f);
    if (other == 1) {
      moved = f;
      break;
    }
  }
  ASSERT_NE(moved, cs::none);
  sides.label.set(moved, static_cast<signed char>(1 - sides.label[moved]));
  EXPECT_GT(cs::cut_length(g, sides), before);
  cs::smooth_cut(g, m, 3, sides);
  EXPECT_NEAR(cs::cut_length(g, sides), before, 1e-9);
  for (auto f : band.faces) EXPECT_EQ(sides(f), z_of(g, f) > 0 ? sides(nearest_face(g, {0, 0, 1.6})) : sides(nearest_face(g, {0, 0, -1.6})));
}

TEST(CutStages, TheSplitGivesTwoManifoldPartsWithOneNewBorderEach) {
  const SurfaceMesh m = test::to_mesh(peanut(24, 64));
  const cs::CutGraph g = cs::make_cut_graph(m);
  std::vector<int> side(g.size());
  for (std::uint32_t f = 0; f < g.size(); ++f) side[f] = z_of(g, f) > 0.7 ? 1 : 0;
  SurfaceMesh parts[2];
  std::size_t loops[2] = {9, 9};
  cs::split_parts(m, side, parts, loops);
  EXPECT_EQ(parts[0].number_of_faces() + parts[1].number_of_faces(), m.number_of_faces());
  EXPECT_LT(parts[1].number_of_faces(), parts[0].number_of_faces());
  for (int s = 0; s < 2; ++s) {
    const MeshReport rep = inspect_mesh(parts[s]);
    EXPECT_TRUE(rep.manifold());
    EXPECT_EQ(rep.components, 1u);
    EXPECT_EQ(loops[s], 1u);
    EXPECT_EQ(rep.border_loops, 1u);
  }
}

// The same ear, the paper's loop round it: its band's cut along the creases is more than a
// fifth longer than the band's shortest cut. With crease_detour 5% the shortest is made, with
// room for any detour the crease cut is kept.
TEST(CutStages, ACreaseIsFollowedOnlyWithinItsDetour) {
  const SurfaceMesh m = cow();
  const std::vector<std::array<double, 3>> stroke = ear_stroke();
  const StrokeCutResult r = StrokeCutter(m).cut(stroke);
  ASSERT_EQ(r.status, StrokeCutStatus::cut);
  const cs::CutGraph g = cs::make_cut_graph(m);
  const std::vector<std::uint32_t> S(r.stroke_faces.begin(), r.stroke_faces.end());
  cs::StrokeBanks banks;
  cs::grow_banks(g, S, banks);
  const LoopBand lb = paper_loop_band(g, S, banks, 4);
  ASSERT_EQ(lb.why, "");
  graft::internal::StampedArray<std::uint32_t> node;
  const cs::BandCut kept = cs::cut_band(g, lb.band, 1.0, 10.0, node);
  const cs::BandCut refused = cs::cut_band(g, lb.band, 1.0, 0.05, node);
  EXPECT_TRUE(kept.crease_kept);
  EXPECT_FALSE(refused.crease_kept);
  EXPECT_GT(kept.length, 1.2 * refused.length);
  EXPECT_DOUBLE_EQ(refused.length, refused.shortest);
  EXPECT_DOUBLE_EQ(kept.shortest, refused.shortest);
}

TEST(GraphCut, FindsTheMinimumCutOfASmallGraph) {
  // A chain source - 0 - 1 - 2 - 3 - sink with one weak link (1-2), and a side branch 0 - 3.
  graft::internal::GraphCut cut(4);
  const auto e01 = cut.add_edge(0, 1), e12 = cut.add_edge(1, 2), e23 = cut.add_edge(2, 3), e03 = cut.add_edge(0, 3);
  cut.set_capacity(e01, 5), cut.set_capacity(e12, 1), cut.set_capacity(e23, 5), cut.set_capacity(e03, 0.5);
  cut.set_terminals(0, 10, 0), cut.set_terminals(3, 0, 10);
  cut.set_terminals(1, 0, 0), cut.set_terminals(2, 0, 0);
  EXPECT_DOUBLE_EQ(cut.solve(), 1.5);
  EXPECT_TRUE(cut.source_side(0));
  EXPECT_TRUE(cut.source_side(1));
  EXPECT_FALSE(cut.source_side(2));
  EXPECT_FALSE(cut.source_side(3));
  // Capacities set again and cut again on the same graph.
  cut.set_capacity(e12, 20), cut.set_capacity(e01, 2);
  EXPECT_DOUBLE_EQ(cut.solve(), 2.5);
  EXPECT_TRUE(cut.source_side(0));
  EXPECT_FALSE(cut.source_side(1));
}

TEST(StrokeCut, CutsFromTwoThreadsAtOnceAgreeWithOneAfterTheOther) {
  const SurfaceMesh m = cow();
  const StrokeCutter cutter(m);
  const auto stroke = leg_stroke(m, leg[1]);
  const StrokeCutResult alone = cutter.cut(stroke);
  ASSERT_EQ(alone.status, StrokeCutStatus::cut);
  StrokeCutResult r[2];
  std::thread t0([&] { for (int i = 0; i < 3; ++i) r[0] = cutter.cut(stroke); });
  std::thread t1([&] { for (int i = 0; i < 3; ++i) r[1] = cutter.cut(stroke); });
  t0.join(), t1.join();
  for (const auto& x : r) {
    EXPECT_EQ(x.side, alone.side);
    EXPECT_EQ(x.loop_faces, alone.loop_faces);
    EXPECT_EQ(x.cut_length, alone.cut_length);
  }
  // Without the parts: the same sides; split() then builds the same parts.
  StrokeCutOptions preview;
  preview.make_parts = false;
  StrokeCutResult p = cutter.cut(stroke, preview);
  ASSERT_EQ(p.status, StrokeCutStatus::cut);
  EXPECT_EQ(p.side, alone.side);
  EXPECT_EQ(p.parts[0].number_of_faces() + p.parts[1].number_of_faces(), 0u);
  cutter.split(p);
  for (int s = 0; s < 2; ++s) {
    EXPECT_EQ(p.parts[s].number_of_faces(), alone.parts[s].number_of_faces());
    EXPECT_EQ(p.boundary_loops[s], alone.boundary_loops[s]);
  }
  StrokeCutResult empty;
  test::expect_error([&] { cutter.split(empty); }, ErrorCategory::invalid_argument, {"side"});
  StrokeCutResult painted;
  painted.side = alone.side;
  painted.side[7] = 2;
  test::expect_error([&] { cutter.split(painted); }, ErrorCategory::invalid_argument, {"0 or 1", "it is 2"});
}
