// SPDX-License-Identifier: GPL-3.0-or-later
// Helpers shared by the tests: sample meshes, scratch folders, small generated meshes.
#pragma once

#include <graft/core/error.h>
#include <graft/core/types.h>

#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace graft::test {

/// Path of a mesh of CGAL's data set, extracted into the build tree ("camel.off").
std::filesystem::path sample(const std::string& name);

/// A fresh empty folder for the running test (removed and recreated on each call).
std::filesystem::path scratch_dir();

/// Writes `text` to `path` (binary, as is).
void write_text(const std::filesystem::path& path, const std::string& text);
std::string read_text(const std::filesystem::path& path);

/// A polygon soup, for building test meshes and files.
struct Soup {
  std::vector<std::array<double, 3>> points;
  std::vector<std::vector<std::size_t>> faces;
};

/// An axis-aligned unit cube [0,1]^3 as 12 outward triangles (or 6 quads).
Soup cube_soup(bool quads = false);
/// A UV sphere with `rings` x `segments` cells, closed, outward.
Soup sphere_soup(double radius, std::array<double, 3> centre, int rings = 16, int segments = 32);
/// A torus about the z axis through `centre` (major radius R, minor r), nu x nv cells, closed,
/// outward.
Soup torus_soup(double R, double r, std::array<double, 3> centre, int nu = 48, int nv = 24);
/// The soup as an OFF text.
std::string to_off(const Soup& s);
/// Builds a SurfaceMesh from a soup (must be a valid oriented polygon mesh).
SurfaceMesh to_mesh(const Soup& s);

/// The largest distance from about 20000 points sampled on `x` to the surface `y` (CGAL's
/// approximate one-sided Hausdorff distance).
double one_sided_distance(const SurfaceMesh& x, const SurfaceMesh& y);
/// The larger of the two one-sided distances.
double hausdorff_distance(const SurfaceMesh& x, const SurfaceMesh& y);

/// Runs `f` and checks that it throws graft::Error of `category` whose message contains
/// every string of `parts`.
template <class F, class Parts = std::initializer_list<std::string>>
void expect_error(F&& f, ErrorCategory category, const Parts& parts) {
  try {
    f();
    ADD_FAILURE() << "no graft::Error thrown";
  } catch (const Error& e) {
    EXPECT_EQ(to_string(e.category()), std::string(to_string(category))) << e.what();
    for (const auto& p : parts)
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << "'" << p << "' not in: " << e.what();
  }
}

}  // namespace graft::test
