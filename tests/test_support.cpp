// SPDX-License-Identifier: GPL-3.0-or-later
#include "test_support.h"

#include <CGAL/Polygon_mesh_processing/distance.h>
#include <CGAL/Polygon_mesh_processing/measure.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace graft::test {

std::filesystem::path sample(const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(GRAFT_SAMPLE_DATA_DIR) / name;
  if (!std::filesystem::exists(p)) ADD_FAILURE() << "sample mesh missing: " << p;
  return p;
}

std::filesystem::path scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "anonymous";
  for (char& c : name)
    if (c == '/') c = '_';
  const std::filesystem::path p = std::filesystem::path(GRAFT_TEST_TMP_DIR) / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream os(path, std::ios::binary);
  os << text;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream is(path, std::ios::binary);
  std::ostringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

Soup cube_soup(bool quads) {
  Soup s;
  s.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const std::vector<std::vector<std::size_t>> q = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                                   {2, 3, 7, 6}, {1, 2, 6, 5}, {0, 4, 7, 3}};
  for (const auto& f : q) {
    if (quads) {
      s.faces.push_back(f);
    } else {
      s.faces.push_back({f[0], f[1], f[2]});
      s.faces.push_back({f[0], f[2], f[3]});
    }
  }
  return s;
}

Soup torus_soup(double R, double r, std::array<double, 3> c, int nu, int nv) {
  const double pi = 3.14159265358979323846;
  Soup s;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * pi * i / nu, v = 2 * pi * j / nv;
      s.points.push_back({c[0] + (R + r * std::cos(v)) * std::cos(u), c[1] + (R + r * std::cos(v)) * std::sin(u),
                          c[2] + r * std::sin(v)});
    }
  auto id = [&](int i, int j) { return static_cast<std::size_t>((i % nu) * nv + (j % nv)); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      s.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      s.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return s;
}

Soup sphere_soup(double r, std::array<double, 3> c, int rings, int segments) {
  Soup s;
  const double pi = 3.14159265358979323846;
  s.points.push_back({c[0], c[1] + r, c[2]});
  for (int i = 1; i < rings; ++i) {
    const double th = pi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double ph = 2 * pi * j / segments;
      s.points.push_back(
          {c[0] + r * std::sin(th) * std::cos(ph), c[1] + r * std::cos(th), c[2] - r * std::sin(th) * std::sin(ph)});
    }
  }
  s.points.push_back({c[0], c[1] - r, c[2]});
  const std::size_t south = s.points.size() - 1;
  auto id = [&](int i, int j) { return std::size_t(1 + (i - 1) * segments + (j % segments)); };
  for (int j = 0; j < segments; ++j) s.faces.push_back({0, id(1, j), id(1, j + 1)});
  for (int i = 1; i + 1 < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      s.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      s.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  for (int j = 0; j < segments; ++j) s.faces.push_back({south, id(rings - 1, j + 1), id(rings - 1, j)});
  return s;
}

std::string to_off(const Soup& s) {
  std::ostringstream os;
  os.precision(17);
  os << "OFF\n" << s.points.size() << ' ' << s.faces.size() << " 0\n";
  for (const auto& p : s.points) os << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
  for (const auto& f : s.faces) {
    os << f.size();
    for (auto v : f) os << ' ' << v;
    os << '\n';
  }
  return os.str();
}

SurfaceMesh to_mesh(const Soup& s) {
  SurfaceMesh m;
  std::vector<SurfaceMesh::Vertex_index> vs;
  for (const auto& p : s.points) vs.push_back(m.add_vertex(Point_3(p[0], p[1], p[2])));
  for (const auto& f : s.faces) {
    std::vector<SurfaceMesh::Vertex_index> poly;
    for (auto v : f) poly.push_back(vs[v]);
    if (m.add_face(poly) == SurfaceMesh::null_face()) ADD_FAILURE() << "to_mesh: a face could not be added";
  }
  return m;
}

double one_sided_distance(const SurfaceMesh& x, const SurfaceMesh& y) {
  namespace PMP = CGAL::Polygon_mesh_processing;
  return PMP::approximate_Hausdorff_distance<CGAL::Sequential_tag>(
      x, y, CGAL::parameters::number_of_points_per_area_unit(20000 / PMP::area(x)));
}

double hausdorff_distance(const SurfaceMesh& x, const SurfaceMesh& y) {
  return std::max(one_sided_distance(x, y), one_sided_distance(y, x));
}

}  // namespace graft::test
