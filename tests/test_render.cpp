// SPDX-License-Identifier: GPL-3.0-or-later
// Tests of the software renderer: measured properties of rendered images, and its contract.
#include <graft/render/render.h>

#include <graft/core/error.h>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include <unistd.h>

// An independent PNG decoder, to read back what write_png wrote (graft encodes with
// stb_image_write; stb_image's inflate and filters are separate code).
#define STBI_ONLY_PNG
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#include <stb/stb_image.h>
#pragma GCC diagnostic pop

namespace {

using graft::Error;
using graft::ErrorCategory;
using namespace graft::render;
namespace fs = std::filesystem;

// An axis-aligned cube [o, o + s]^3 with outward (counter-clockwise) triangles. Faces come in
// the order -X, +X, -Y, +Y, -Z, +Z, two triangles each: face k is triangles 2k and 2k + 1.
RenderMesh cube(std::array<double, 3> o = {0, 0, 0}, double s = 1.0) {
  RenderMesh m;
  for (int i = 0; i < 8; ++i)
    m.points.push_back({o[0] + s * (i & 1), o[1] + s * ((i >> 1) & 1), o[2] + s * ((i >> 2) & 1)});
  const std::uint32_t quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                     {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& q : quads) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  return m;
}

constexpr int face_minus_z = 4, face_plus_z = 5;

RenderMesh colored_cube(std::array<double, 3> o, Rgb c) {
  RenderMesh m = cube(o);
  m.color = c;
  return m;
}

// A UV sphere of radius r around c with `n` segments around and n/2 stacks.
RenderMesh sphere(std::array<double, 3> c, double r, int n) {
  RenderMesh m;
  const int stacks = n / 2;
  const double pi = std::acos(-1.0);
  for (int i = 0; i <= stacks; ++i)
    for (int j = 0; j < n; ++j) {
      const double th = pi * i / stacks, ph = 2 * pi * j / n;
      m.points.push_back(
          {c[0] + r * std::sin(th) * std::cos(ph), c[1] + r * std::cos(th), c[2] - r * std::sin(th) * std::sin(ph)});
    }
  for (int i = 0; i < stacks; ++i)
    for (int j = 0; j < n; ++j) {
      const auto a = static_cast<std::uint32_t>(i * n + j);
      const auto b = static_cast<std::uint32_t>(i * n + (j + 1) % n);
      const auto d = static_cast<std::uint32_t>((i + 1) * n + j);
      const auto e = static_cast<std::uint32_t>((i + 1) * n + (j + 1) % n);
      m.triangles.push_back({a, d, e});
      m.triangles.push_back({a, e, b});
    }
  return m;
}

struct Px {
  int r, g, b;
};

Px at(const Image& im, int x, int y) {
  const std::size_t i =
      (static_cast<std::size_t>(y) * static_cast<std::size_t>(im.width) + static_cast<std::size_t>(x)) * 3;
  return {im.rgb[i], im.rgb[i + 1], im.rgb[i + 2]};
}

bool is_bg(const Px& p, Rgb bg = {255, 255, 255}) { return p.r == bg.r && p.g == bg.g && p.b == bg.b; }

bool reddish(const Px& p) { return p.r > 100 && p.r > p.g + 60 && p.r > p.b + 60; }
bool greenish(const Px& p) { return p.g > 100 && p.g > p.r + 60 && p.g > p.b + 60; }
bool bluish(const Px& p) { return p.b > 100 && p.b > p.r + 60 && p.b > p.g + 60; }

// Pixels matching `pred`: their count and mean column/row.
struct Stats {
  long count = 0;
  double mean_x = 0, mean_y = 0;
  int min_x = std::numeric_limits<int>::max(), max_x = -1;
  int min_y = std::numeric_limits<int>::max(), max_y = -1;
};

Stats measure(const Image& im, const std::function<bool(const Px&)>& pred) {
  Stats s;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      if (pred(at(im, x, y))) {
        ++s.count;
        s.mean_x += x;
        s.mean_y += y;
        s.min_x = std::min(s.min_x, x);
        s.max_x = std::max(s.max_x, x);
        s.min_y = std::min(s.min_y, y);
        s.max_y = std::max(s.max_y, y);
      }
  if (s.count > 0) {
    s.mean_x /= static_cast<double>(s.count);
    s.mean_y /= static_cast<double>(s.count);
  }
  return s;
}

RenderOptions opts(View v, int size = 200, int ss = 2) {
  RenderOptions o;
  o.view = v;
  o.size = size;
  o.supersample = ss;
  return o;
}

void expect_error(const std::function<void()>& f, ErrorCategory cat, const std::string& text) {
  try {
    f();
    ADD_FAILURE() << "no graft::Error thrown (expected one mentioning '" << text << "')";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), cat) << e.what();
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

fs::path temp_dir() {
  static int counter = 0;
  fs::path d =
      fs::temp_directory_path() / ("graft_test_render_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  fs::create_directories(d);
  return d;
}

std::string read_all(const fs::path& p) {
  std::ifstream is(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(is), std::istreambuf_iterator<char>());
}

TEST(Render, ParseView) {
  EXPECT_EQ(parse_view("front"), View::front);
  EXPECT_EQ(parse_view("side"), View::side);
  EXPECT_EQ(parse_view("top"), View::top);
  EXPECT_EQ(parse_view("iso"), View::iso);
  for (View v : {View::front, View::side, View::top, View::iso}) EXPECT_EQ(parse_view(to_string(v)), v);
  expect_error([] { parse_view("Front"); }, ErrorCategory::invalid_argument, "front, side, top, iso");
  expect_error([] { parse_view(""); }, ErrorCategory::invalid_argument, "front, side, top, iso");
}

TEST(Render, FrontCubeIsCentredSquareOfExpectedArea) {
  const int n = 200;
  const Image im = render({cube()}, opts(View::front, n, 2));
  ASSERT_EQ(im.width, n);
  ASSERT_EQ(im.height, n);
  ASSERT_EQ(im.rgb.size(), static_cast<std::size_t>(n * n * 3));

  const Stats s = measure(im, [](const Px& p) { return !is_bg(p); });
  const double side = (1.0 - 2.0 * frame_margin) * n;  // the cube's front covers this many pixels
  EXPECT_NEAR(static_cast<double>(s.count) / (n * n), side * side / (n * n), 0.01);
  EXPECT_NEAR(s.mean_x, (n - 1) / 2.0, 0.5);
  EXPECT_NEAR(s.mean_y, (n - 1) / 2.0, 0.5);
  EXPECT_NEAR(s.max_x - s.min_x + 1, side, 1.0);
  EXPECT_NEAR(s.max_y - s.min_y + 1, side, 1.0);

  // A filled square: no cracks along the diagonal shared by the front triangles, one flat
  // colour, darker than the background (shaded).
  const Px c = at(im, n / 2, n / 2);
  EXPECT_LT(c.r, 255);
  for (int y = s.min_y + 2; y <= s.max_y - 2; ++y)
    for (int x = s.min_x + 2; x <= s.max_x - 2; ++x) {
      const Px p = at(im, x, y);
      ASSERT_TRUE(p.r == c.r && p.g == c.g && p.b == c.b) << "pixel " << x << "," << y;
    }
}

// A pixel's ray (pixel_ray) goes back through what the picture shows there: the cube's corners
// land on the pixels where render() draws the cube's silhouette corners, and the ray through a
// corner's pixel passes through the corner, in every view, starting in front of the cube.
TEST(Render, APixelsRayGoesThroughWhatItShows) {
  const int n = 200;
  const RenderMesh c = cube();
  for (View v : {View::front, View::side, View::top, View::iso}) {
    const ViewFrame f = view_frame({c}, opts(v, n, 2));
    for (const auto& p : c.points) {
      // The corner's pixel, as render() places it (centre of pixel (x, y) at x + 0.5).
      double s[3];
      for (int k = 0; k < 3; ++k) {
        const auto& axis = k == 0 ? f.right : k == 1 ? f.up : f.toward;
        s[k] = p[0] * axis[0] + p[1] * axis[1] + p[2] * axis[2];
      }
      const double x = (s[0] - f.centre[0]) * f.pixels_per_unit + 0.5 * n - 0.5;
      const double y = 0.5 * n - 0.5 - (s[1] - f.centre[1]) * f.pixels_per_unit;
      EXPECT_GE(x, -0.5);
      EXPECT_LE(x, n - 0.5);
      std::array<double, 3> o, d;
      pixel_ray(f, x, y, o, d);
      const std::array<double, 3> q{p[0] - o[0], p[1] - o[1], p[2] - o[2]};
      const double along = q[0] * d[0] + q[1] * d[1] + q[2] * d[2];
      EXPECT_GT(along, 0) << to_string(v);  // the corner is ahead of the ray's origin
      const double off = std::sqrt(std::max(0.0, q[0] * q[0] + q[1] * q[1] + q[2] * q[2] - along * along));
      EXPECT_LT(off, 1e-9) << to_string(v);
    }
    // The frame is render()'s: the square the cube's front fills in the front view.
    if (v == View::front) EXPECT_NEAR(f.pixels_per_unit, (1 - 2 * frame_margin) * n / 1.0, 1e-9);
  }
  // Against the picture: the rays through the first and last pixels the front view's square
  // covers pass within a pixel of the cube's corners (0, 1) and (1, 0).
  const Image im = render({c}, opts(View::front, n, 2));
  const Stats s = measure(im, [](const Px& p) { return !is_bg(p); });
  const ViewFrame f = view_frame({c}, opts(View::front, n, 2));
  std::array<double, 3> o, d;
  pixel_ray(f, s.min_x, s.min_y, o, d);
  EXPECT_NEAR(o[0], 0.0, 1.0 / f.pixels_per_unit);
  EXPECT_NEAR(o[1], 1.0, 1.0 / f.pixels_per_unit);
  pixel_ray(f, s.max_x, s.max_y, o, d);
  EXPECT_NEAR(o[0], 1.0, 1.0 / f.pixels_per_unit);
  EXPECT_NEAR(o[1], 0.0, 1.0 / f.pixels_per_unit);
  EXPECT_NEAR(d[2], -1.0, 1e-12);
}

TEST(Render, FaceColorsAppear) {
  RenderMesh m = cube();
  m.face_colors.assign(m.triangles.size(), Rgb{180, 180, 180});
  for (int k : {2 * face_plus_z, 2 * face_plus_z + 1}) m.face_colors[static_cast<std::size_t>(k)] = {255, 0, 0};
  for (int k : {2 * face_minus_z, 2 * face_minus_z + 1}) m.face_colors[static_cast<std::size_t>(k)] = {0, 0, 255};

  const Image front = render({m}, opts(View::front));
  EXPECT_TRUE(reddish(at(front, 100, 100)));
  EXPECT_GT(measure(front, reddish).count, 150 * 150);
  EXPECT_EQ(measure(front, bluish).count, 0);  // the -Z face is hidden behind

  const Image iso = render({m}, opts(View::iso));
  const long red = measure(iso, reddish).count;
  EXPECT_GT(red, 200 * 200 / 20);
  EXPECT_EQ(measure(iso, bluish).count, 0);
  EXPECT_GT(measure(iso, [](const Px& p) { return !is_bg(p) && !reddish(p); }).count, red);

  // Without the rest of the cube the blue -Z face shows, seen from behind.
  RenderMesh back;
  back.points = m.points;
  back.triangles = {m.triangles[2 * face_minus_z], m.triangles[2 * face_minus_z + 1]};
  back.color = {0, 0, 255};
  const Image b = render({back}, opts(View::front));
  EXPECT_TRUE(bluish(at(b, 100, 100)));
}

TEST(Render, BackFacesAreDarker) {
  RenderMesh m = cube();
  RenderMesh flipped = m;
  for (auto& t : flipped.triangles) std::swap(t[1], t[2]);
  const Px front = at(render({m}, opts(View::front)), 100, 100);
  const Px back = at(render({flipped}, opts(View::front)), 100, 100);
  EXPECT_GT(front.r, back.r + 10);
  EXPECT_GT(back.r, 60);  // still lit
}

// render() is single-threaded; what makes it deterministic beyond running twice is its rule for
// exact depth ties: the face drawn first wins. Two coincident cubes show the earlier one's
// colour on every covered pixel, whichever comes first.
TEST(Render, Deterministic) {
  const std::vector<RenderMesh> scene = {sphere({0, 0, 0}, 1.0, 64), cube({1.5, -0.5, 0})};
  RenderOptions o = opts(View::iso, 150, 3);
  const Image a = render(scene, o);
  const Image b = render(scene, o);
  EXPECT_EQ(a.rgb, b.rgb);
  o.edges = true;
  EXPECT_EQ(render(scene, o).rgb, render(scene, o).rgb);
  const RenderMesh red = colored_cube({0, 0, 0}, {255, 0, 0}), green = colored_cube({0, 0, 0}, {0, 255, 0});
  for (View v : {View::front, View::iso}) {
    const Image rg = render({red, green}, opts(v, 100, 1)), gr = render({green, red}, opts(v, 100, 1));
    const Stats covered = measure(rg, [](const Px& p) { return !is_bg(p); });
    EXPECT_GT(covered.count, 2000);
    // (one sample per pixel: no blending, so a red face's pixels are (r, 0, 0), shaded)
    EXPECT_EQ(measure(rg, [](const Px& p) { return p.r > 0 && p.g == 0 && p.b == 0; }).count, covered.count) << to_string(v);
    EXPECT_EQ(measure(gr, [](const Px& p) { return p.g > 0 && p.r == 0 && p.b == 0; }).count, covered.count) << to_string(v);
  }
}

TEST(Render, TwoMeshesSideBySide) {
  const std::vector<RenderMesh> scene = {colored_cube({0, 0, 0}, {255, 0, 0}), colored_cube({3, 0, 0}, {0, 255, 0})};
  for (View v : {View::front, View::top}) {
    const Image im = render(scene, opts(v));
    const Stats r = measure(im, reddish), g = measure(im, greenish);
    ASSERT_GT(r.count, 1000) << to_string(v);
    ASSERT_GT(g.count, 1000) << to_string(v);
    EXPECT_LT(r.max_x, 100) << to_string(v);
    EXPECT_GE(g.min_x, 100) << to_string(v);
    EXPECT_NEAR(static_cast<double>(r.count), static_cast<double>(g.count), 0.05 * static_cast<double>(r.count));
  }
}

TEST(Render, ViewOrientation) {
  const Rgb red{255, 0, 0}, green{0, 255, 0};
  auto centres = [&](const std::vector<RenderMesh>& scene, View v) {
    const Image im = render(scene, opts(v));
    const Stats r = measure(im, reddish), g = measure(im, greenish);
    EXPECT_GT(r.count, 100) << to_string(v);
    EXPECT_GT(g.count, 100) << to_string(v);
    return std::array<double, 4>{r.mean_x, r.mean_y, g.mean_x, g.mean_y};
  };
  // Red above green (+Y): up on screen in front, side and iso.
  const std::vector<RenderMesh> above = {colored_cube({0, 3, 0}, red), colored_cube({0, 0, 0}, green)};
  for (View v : {View::front, View::side, View::iso}) {
    const auto c = centres(above, v);
    EXPECT_LT(c[1] + 30, c[3]) << to_string(v);
    EXPECT_NEAR(c[0], c[2], 1.0) << to_string(v);
  }
  // Red behind green (-Z): right in side, up in top, up and right in iso.
  const std::vector<RenderMesh> behind = {colored_cube({0, 0, -3}, red), colored_cube({0, 0, 0}, green)};
  auto c = centres(behind, View::side);
  EXPECT_GT(c[0], c[2] + 30);
  EXPECT_NEAR(c[1], c[3], 1.0);
  c = centres(behind, View::top);
  EXPECT_LT(c[1] + 30, c[3]);
  EXPECT_NEAR(c[0], c[2], 1.0);
  c = centres(behind, View::iso);
  EXPECT_GT(c[0], c[2] + 20);
  EXPECT_LT(c[1] + 10, c[3]);
  // Red at +X: right in front, top and iso.
  const std::vector<RenderMesh> right = {colored_cube({3, 0, 0}, red), colored_cube({0, 0, 0}, green)};
  for (View v : {View::front, View::top, View::iso}) {
    c = centres(right, v);
    EXPECT_GT(c[0], c[2] + 30) << to_string(v);
  }
}

TEST(Render, IsoCubeShowsThreeShades) {
  const Image im = render({cube()}, opts(View::iso, 200, 1));
  // Top (+Y) face above the centre, +Z face lower left, +X face lower right.
  const Px top = at(im, 100, 60), left = at(im, 70, 120), right = at(im, 130, 120);
  EXPECT_FALSE(is_bg(top));
  EXPECT_FALSE(is_bg(left));
  EXPECT_FALSE(is_bg(right));
  EXPECT_NE(top.r, left.r);
  EXPECT_NE(left.r, right.r);
  EXPECT_NE(top.r, right.r);
  EXPECT_GT(top.r, right.r);  // lit from above
}

TEST(Render, BackgroundAndSupersampleRange) {
  RenderOptions o = opts(View::iso, 16, 4);  // the corners of an iso cube are background
  o.background = {10, 20, 30};
  const Image im = render({cube()}, o);
  EXPECT_EQ(im.width, 16);
  EXPECT_TRUE(is_bg(at(im, 0, 0), o.background));
  EXPECT_FALSE(is_bg(at(im, 8, 8), o.background));
  o.size = 64;
  o.supersample = 1;
  EXPECT_NO_THROW(render({cube()}, o));
}

TEST(Render, EdgesDrawDarkLines) {
  RenderOptions o = opts(View::front);
  const Image plain = render({cube()}, o);
  o.edges = true;
  const Image lined = render({cube()}, o);
  auto dark = [](const Px& p) { return p.r < 120; };
  EXPECT_EQ(measure(plain, dark).count, 0);
  const Stats d = measure(lined, dark);
  EXPECT_GT(d.count, 150);  // the diagonal and the outline of the front face
  // The diagonal of the front face passes through the centre.
  EXPECT_LT(at(lined, 100, 100).r, at(plain, 100, 100).r);
  EXPECT_EQ(at(lined, 60, 100).r, at(plain, 60, 100).r);
}

TEST(Render, DegenerateTrianglesAreSkipped) {
  RenderMesh m = cube();
  m.points.push_back({0.5, 0.5, 5.0});
  m.points.push_back({0.5, 0.5, 6.0});
  const auto a = static_cast<std::uint32_t>(m.points.size() - 2);
  m.triangles.push_back({0, 0, 0});
  m.triangles.push_back({a, a + 1, a});  // collinear, sticks out towards the camera
  const Image with = render({m}, opts(View::front));
  const Image without = render({cube()}, opts(View::front));
  EXPECT_EQ(with.rgb, without.rgb);

  RenderMesh only;
  only.points = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}};
  only.triangles = {{0, 1, 2}};
  const Image empty = render({only}, opts(View::front));
  EXPECT_EQ(measure(empty, [](const Px& p) { return !is_bg(p); }).count, 0);
}

TEST(Render, Errors) {
  const auto inv = ErrorCategory::invalid_argument;
  for (int size : {15, 0, -1, 8193}) {
    RenderOptions o = opts(View::iso, size);
    expect_error([&] { render({cube()}, o); }, inv, "[16, 8192]");
  }
  for (int ss : {0, 5, -2}) {
    RenderOptions o = opts(View::iso, 100, ss);
    expect_error([&] { render({cube()}, o); }, inv, "[1, 4]");
  }
  expect_error([] { render({}, opts(View::iso)); }, inv, "nothing to draw");
  RenderMesh no_tri;
  no_tri.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  expect_error([&] { render({no_tri, RenderMesh{}}, opts(View::iso)); }, inv, "nothing to draw");

  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                     -std::numeric_limits<double>::infinity()}) {
    RenderMesh m = cube();
    m.points[3][1] = bad;
    expect_error([&] { render({cube({5, 0, 0}), m}, opts(View::iso)); }, inv, "mesh 1: point 3");
    RenderMesh unused = cube();
    unused.points.push_back({bad, 0, 0});  // even when no triangle uses it
    expect_error([&] { render({unused}, opts(View::iso)); }, inv, "not a finite number");
  }

  RenderMesh out = cube();
  out.triangles[7][2] = 8;
  expect_error([&] { render({out}, opts(View::iso)); }, inv, "triangle 7 uses vertex index 8");

  RenderMesh colors = cube();
  colors.face_colors = {{1, 2, 3}};
  expect_error([&] { render({colors}, opts(View::iso)); }, inv, "1 face colours for 12 triangles");
  colors.face_colors.assign(12, Rgb{1, 2, 3});
  EXPECT_NO_THROW(render({colors}, opts(View::iso, 32)));

  Image bad_image;
  expect_error([&] { write_png(bad_image, temp_dir() / "x.png"); }, inv, "write_png");
  bad_image.width = bad_image.height = 4;
  bad_image.rgb.assign(47, 0);
  expect_error([&] { write_png(bad_image, temp_dir() / "x.png"); }, inv, "write_png");
}

TEST(Render, WritePng) {
  const fs::path dir = temp_dir();
  const Image im = render({cube()}, opts(View::iso, 64));
  const fs::path p = dir / "cube.png";
  write_png(im, p);
  const std::string bytes = read_all(p);
  ASSERT_GE(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  // Decoded by another decoder: an 8-bit RGB image of the same size and the same pixels.
  auto decode = [](const std::string& file, int& w, int& h, int& channels) {
    unsigned char* px = stbi_load_from_memory(reinterpret_cast<const unsigned char*>(file.data()),
                                              static_cast<int>(file.size()), &w, &h, &channels, 0);
    std::vector<std::uint8_t> out;
    if (px) out.assign(px, px + static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * channels);
    stbi_image_free(px);
    return out;
  };
  int w = 0, h = 0, channels = 0;
  const std::vector<std::uint8_t> decoded = decode(bytes, w, h, channels);
  ASSERT_FALSE(decoded.empty()) << stbi_failure_reason();
  EXPECT_EQ(w, 64);
  EXPECT_EQ(h, 64);
  EXPECT_EQ(channels, 3);
  EXPECT_EQ(decoded, im.rgb);
  // Not a blank picture: the cube covers a good part of it (an iso cube's hexagon, about half).
  std::size_t covered = 0;
  for (std::size_t i = 0; i + 2 < decoded.size(); i += 3)
    covered += !(decoded[i] == 255 && decoded[i + 1] == 255 && decoded[i + 2] == 255);
  EXPECT_GT(covered, 64u * 64u / 4);
  EXPECT_LT(covered, 64u * 64u * 3 / 4);
  // A picture that is not square in content and has colours: a red cube beside a green one,
  // rendered at another size, decodes to what render() gave, pixel for pixel.
  const std::vector<RenderMesh> two = {colored_cube({0, 0, 0}, {255, 0, 0}), colored_cube({3, 0, 0}, {0, 255, 0})};
  const Image im2 = render(two, opts(View::front, 97, 3));
  write_png(im2, dir / "two.png");
  const std::vector<std::uint8_t> decoded2 = decode(read_all(dir / "two.png"), w, h, channels);
  ASSERT_EQ(w, 97);
  ASSERT_EQ(h, 97);
  ASSERT_EQ(channels, 3);
  EXPECT_EQ(decoded2, im2.rgb);
  EXPECT_GT(measure(im2, reddish).count, 100);
  EXPECT_GT(measure(im2, greenish).count, 100);

  // render_png gives the same file.
  const fs::path q = dir / "cube2.png";
  render_png({cube()}, opts(View::iso, 64), q, {dir / "cube.stl"});
  EXPECT_EQ(read_all(q), bytes);

  // Overwriting an input is refused and leaves the file as it was.
  const fs::path in = dir / "input.png";
  { std::ofstream(in, std::ios::binary) << "keep me"; }
  expect_error([&] { write_png(im, in, {in}); }, ErrorCategory::io, "input");
  expect_error([&] { render_png({cube()}, opts(View::iso, 64), dir / "." / "input.png", {in}); }, ErrorCategory::io,
               "input");
  EXPECT_EQ(read_all(in), "keep me");

  // A missing folder is an io error.
  expect_error([&] { write_png(im, dir / "no" / "such" / "x.png"); }, ErrorCategory::io, "does not exist");

  std::error_code ec;
  fs::remove_all(dir, ec);
}

}  // namespace
