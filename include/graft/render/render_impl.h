// SPDX-License-Identifier: GPL-3.0-or-later
// graft: definitions of the software renderer declared in <graft/render/render.h>.
//
// Include this header in exactly one translation unit of a program (graft's compiled library
// does); everything else includes render.h only. The public functions are ordinary (not inline)
// definitions, so that TUs that see only their declarations link against them; the helpers in
// graft::render::detail and stb_image_write (compiled static) are local to the including TU.
//
// How it works: every used vertex is projected once onto the camera's (right, up) plane and
// snapped to 24.8 fixed-point sample coordinates; triangles are rasterized with exact integer
// edge functions (top-left fill rule) into a z-buffer at size * supersample resolution, drawn
// in horizontal bands to bound the memory, and each band is box-filtered down into the image.
#pragma once

#include <graft/render/render.h>

#include <graft/core/error.h>
#include <graft/io/atomic_file.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#ifndef INCLUDE_STB_IMAGE_WRITE_H
#if defined(_MSC_VER) && !defined(__clang__)
#pragma warning(push, 0)
#elif defined(__GNUC__) || defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpragmas"
#pragma GCC diagnostic ignored "-Wunknown-warning-option"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wunused-variable"
#pragma GCC diagnostic ignored "-Wunused-but-set-variable"
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wfloat-conversion"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wcast-qual"
#pragma GCC diagnostic ignored "-Wcast-align"
#pragma GCC diagnostic ignored "-Wuseless-cast"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wmissing-declarations"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#pragma GCC diagnostic ignored "-Wzero-as-null-pointer-constant"
#pragma GCC diagnostic ignored "-Wtype-limits"
#pragma GCC diagnostic ignored "-Wnull-dereference"
#pragma GCC diagnostic ignored "-Wduplicated-branches"
#pragma GCC diagnostic ignored "-Wcomma"
#pragma GCC diagnostic ignored "-Wextra-semi-stmt"
#pragma GCC diagnostic ignored "-Wcomment"
#pragma GCC diagnostic ignored "-Wpedantic"
#endif
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>
#undef STB_IMAGE_WRITE_IMPLEMENTATION
#undef STB_IMAGE_WRITE_STATIC
#if defined(_MSC_VER) && !defined(__clang__)
#pragma warning(pop)
#elif defined(__GNUC__) || defined(__clang__)
#pragma GCC diagnostic pop
#endif
#endif  // INCLUDE_STB_IMAGE_WRITE_H

namespace graft::render {

namespace detail {

using Vec3 = std::array<double, 3>;

inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

inline Vec3 normalised(const Vec3& a) {
  const double n = std::sqrt(dot(a, a));
  return {a[0] / n, a[1] / n, a[2] / n};
}

/// An orthonormal, right-handed camera frame: right x up = toward (the camera's side).
struct Camera {
  Vec3 right, up, toward;
};

inline Camera camera_for(View view) {
  switch (view) {
    case View::front:
      return {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    case View::side:
      return {{0, 0, -1}, {0, 1, 0}, {1, 0, 0}};
    case View::top:
      return {{1, 0, 0}, {0, 0, -1}, {0, 1, 0}};
    case View::iso:
      break;
  }
  const Vec3 toward = normalised({1, 1, 1});
  const Vec3 up = normalised({-1, 2, -1});
  return {cross(up, toward), up, toward};
}

constexpr int fixed_bits = 8;  // sub-sample precision of vertex positions
constexpr std::int64_t fixed_one = std::int64_t{1} << fixed_bits;
constexpr std::int64_t fixed_half = fixed_one / 2;
constexpr std::uint32_t skip_face = 0x80000000u;  // flag in a packed face colour
constexpr std::size_t band_samples = std::size_t{1} << 24;
constexpr double ambient = 0.25, diffuse = 0.75, back_factor = 0.75, edge_factor = 0.3;

inline std::uint32_t pack(unsigned r, unsigned g, unsigned b) { return r | (g << 8) | (b << 16); }

inline std::uint32_t scaled(std::uint32_t packed, double f) {
  auto ch = [&](int shift) {
    const double v = std::floor(static_cast<double>((packed >> shift) & 0xffu) * f + 0.5);
    return static_cast<std::uint32_t>(std::clamp(v, 0.0, 255.0));
  };
  return pack(ch(0), ch(8), ch(16));
}

inline std::int64_t floor_div(std::int64_t a, std::int64_t b) {  // b > 0
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}

inline std::int64_t ceil_div(std::int64_t a, std::int64_t b) { return -floor_div(-a, b); }

/// Screen-space vertices of one mesh: 24.8 fixed-point sample coordinates (y down) and a
/// normalised depth (larger = nearer the camera).
struct ScreenMesh {
  std::vector<std::int32_t> x, y;
  std::vector<float> z;
  std::vector<std::uint32_t> face;  // packed shaded colour, or skip_face
};

/// The top-left rule for an edge (dx, dy) of a triangle with positive area in y-down screen
/// coordinates: a top edge is horizontal with the inside below it, a left edge goes up.
inline bool top_left(std::int64_t dx, std::int64_t dy) { return dy < 0 || (dy == 0 && dx > 0); }

/// Draws one triangle into the band of sample rows [band_y0, band_y1) of a buffer `w` samples
/// wide. `edge_half` > 0 draws samples within that many samples of an edge in `edge_color`.
inline void raster_triangle(std::int64_t x0, std::int64_t y0, float z0, std::int64_t x1, std::int64_t y1, float z1,
                            std::int64_t x2, std::int64_t y2, float z2, std::uint32_t color, std::uint32_t edge_color,
                            double edge_half, int w, int band_y0, int band_y1, std::uint32_t* colors, float* depths) {
  const std::int64_t min_y = std::min({y0, y1, y2}), max_y = std::max({y0, y1, y2});
  const std::int64_t iy0 = std::max<std::int64_t>(ceil_div(min_y - fixed_half, fixed_one), band_y0);
  const std::int64_t iy1 = std::min<std::int64_t>(floor_div(max_y - fixed_half, fixed_one), band_y1 - 1);
  if (iy0 > iy1) return;
  const std::int64_t min_x = std::min({x0, x1, x2}), max_x = std::max({x0, x1, x2});
  const std::int64_t ix0 = std::max<std::int64_t>(ceil_div(min_x - fixed_half, fixed_one), 0);
  const std::int64_t ix1 = std::min<std::int64_t>(floor_div(max_x - fixed_half, fixed_one), w - 1);
  if (ix0 > ix1) return;

  std::int64_t area = (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0);
  if (area == 0) return;
  if (area < 0) {
    std::swap(x1, x2);
    std::swap(y1, y2);
    std::swap(z1, z2);
    area = -area;
  }

  // Edge k goes from corner a to corner b; its function is >= 0 inside and is the (doubled,
  // fixed-point) barycentric weight of the opposite corner: e12 -> corner 0, e20 -> 1, e01 -> 2.
  const std::int64_t px = ix0 * fixed_one + fixed_half, py = iy0 * fixed_one + fixed_half;
  const std::int64_t ax[3] = {x1, x2, x0}, ay[3] = {y1, y2, y0};
  const std::int64_t bx[3] = {x2, x0, x1}, by[3] = {y2, y0, y1};
  std::int64_t row[3], step_x[3], step_y[3], thresh[3];
  double e_start[3], e_dx[3], e_dy[3];
  for (int k = 0; k < 3; ++k) {
    const std::int64_t dx = bx[k] - ax[k], dy = by[k] - ay[k];
    const std::int64_t e = dx * (py - ay[k]) - dy * (px - ax[k]);
    e_start[k] = static_cast<double>(e);
    step_x[k] = -dy * fixed_one;
    step_y[k] = dx * fixed_one;
    e_dx[k] = static_cast<double>(step_x[k]);
    e_dy[k] = static_cast<double>(step_y[k]);
    row[k] = e - (top_left(dx, dy) ? 0 : 1);
    thresh[k] = edge_half > 0 ? static_cast<std::int64_t>(edge_half * static_cast<double>(fixed_one) *
                                                          std::sqrt(static_cast<double>(dx * dx + dy * dy)))
                              : std::numeric_limits<std::int64_t>::min();
  }
  const double inv_area = 1.0 / static_cast<double>(area);
  const double dz0 = static_cast<double>(z0), dz1 = static_cast<double>(z1), dz2 = static_cast<double>(z2);
  double z_row = (e_start[0] * dz0 + e_start[1] * dz1 + e_start[2] * dz2) * inv_area;
  const double z_dx = (e_dx[0] * dz0 + e_dx[1] * dz1 + e_dx[2] * dz2) * inv_area;
  const double z_dy = (e_dy[0] * dz0 + e_dy[1] * dz1 + e_dy[2] * dz2) * inv_area;
  const bool edges = edge_half > 0;

  for (std::int64_t iy = iy0; iy <= iy1; ++iy) {
    std::int64_t a = row[0], b = row[1], c = row[2];
    double z = z_row;
    const std::size_t base = static_cast<std::size_t>(iy - band_y0) * static_cast<std::size_t>(w);
    std::uint32_t* crow = colors + base;
    float* drow = depths + base;
    for (std::int64_t ix = ix0; ix <= ix1; ++ix) {
      if ((a | b | c) >= 0) {
        const float zf = static_cast<float>(z);
        if (zf > drow[ix]) {
          drow[ix] = zf;
          crow[ix] = (edges && (a < thresh[0] || b < thresh[1] || c < thresh[2])) ? edge_color : color;
        }
      }
      a += step_x[0];
      b += step_x[1];
      c += step_x[2];
      z += z_dx;
    }
    row[0] += step_y[0];
    row[1] += step_y[1];
    row[2] += step_y[2];
    z_row += z_dy;
  }
}

inline std::string mesh_name(std::size_t m) { return "render: mesh " + std::to_string(m); }

}  // namespace detail

const char* to_string(View view) noexcept {
  switch (view) {
    case View::front:
      return "front";
    case View::side:
      return "side";
    case View::top:
      return "top";
    case View::iso:
      return "iso";
  }
  return "unknown";
}

View parse_view(const std::string& name) {
  for (View v : {View::front, View::side, View::top, View::iso})
    if (name == to_string(v)) return v;
  throw Error(ErrorCategory::invalid_argument, "unknown view '" + name + "'", "valid views are: front, side, top, iso");
}

namespace detail {
// The checks of render()'s input, the points triangles use (they alone frame the camera), and
// the frame.
inline ViewFrame frame(const std::vector<RenderMesh>& meshes, const RenderOptions& options,
                       std::vector<std::vector<char>>& used) {
  if (options.size < 16 || options.size > 8192)
    throw Error(ErrorCategory::invalid_argument,
                "render: image size " + std::to_string(options.size) + " is out of range",
                "the size must be in [16, 8192] pixels");
  std::size_t triangle_count = 0;
  used.assign(meshes.size(), {});
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const RenderMesh& mesh = meshes[m];
    triangle_count += mesh.triangles.size();
    if (!mesh.face_colors.empty() && mesh.face_colors.size() != mesh.triangles.size())
      throw Error(ErrorCategory::invalid_argument,
                  detail::mesh_name(m) + " has " + std::to_string(mesh.face_colors.size()) + " face colours for " +
                      std::to_string(mesh.triangles.size()) + " triangles",
                  "give one colour per triangle, or none");
    for (std::size_t i = 0; i < mesh.points.size(); ++i) {
      const Vec3& p = mesh.points[i];
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
        throw Error(ErrorCategory::invalid_argument,
                    detail::mesh_name(m) + ": point " + std::to_string(i) +
                        " has a coordinate that is not a finite number (NaN or infinity)",
                    "repair or remove the non-finite points");
    }
    used[m].assign(mesh.points.size(), 0);
    const std::size_t n = mesh.points.size();
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
      for (std::uint32_t v : mesh.triangles[t]) {
        if (v >= n)
          throw Error(ErrorCategory::invalid_argument,
                      detail::mesh_name(m) + ": triangle " + std::to_string(t) + " uses vertex index " +
                          std::to_string(v) + " but the mesh has " + std::to_string(n) + " points",
                      "vertex indices must be smaller than the number of points");
        used[m][v] = 1;
      }
  }
  if (triangle_count == 0)
    throw Error(ErrorCategory::invalid_argument, "render: nothing to draw (no triangles)",
                "give at least one mesh with at least one triangle");

  // Frame: the projected bounding rectangle of the used points, and their depth range.
  const detail::Camera cam = detail::camera_for(options.view);
  const double inf = std::numeric_limits<double>::infinity();
  double lo[3] = {inf, inf, inf}, hi[3] = {-inf, -inf, -inf};
  for (std::size_t m = 0; m < meshes.size(); ++m)
    for (std::size_t i = 0; i < meshes[m].points.size(); ++i) {
      if (!used[m][i]) continue;
      const Vec3& p = meshes[m].points[i];
      const double s[3] = {detail::dot(p, cam.right), detail::dot(p, cam.up), detail::dot(p, cam.toward)};
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], s[k]);
        hi[k] = std::max(hi[k], s[k]);
      }
    }
  const double extent = std::max(hi[0] - lo[0], hi[1] - lo[1]);
  const double depth_extent = hi[2] - lo[2];
  if (!std::isfinite(extent) || !std::isfinite(depth_extent))
    throw Error(ErrorCategory::invalid_argument,
                "render: the coordinates are too large to frame (their differences overflow)", "scale the model down");
  ViewFrame f;
  f.right = cam.right, f.up = cam.up, f.toward = cam.toward;
  for (int k = 0; k < 3; ++k) f.centre[static_cast<std::size_t>(k)] = 0.5 * (lo[k] + hi[k]);
  f.pixels_per_unit = extent > 0 ? options.size * (1.0 - 2.0 * frame_margin) / extent : 1.0;
  f.depth = depth_extent;
  f.extent = extent;
  f.size = options.size;
  return f;
}
}  // namespace detail

ViewFrame view_frame(const std::vector<RenderMesh>& meshes, const RenderOptions& options) {
  std::vector<std::vector<char>> used;
  return detail::frame(meshes, options, used);
}

void pixel_ray(const ViewFrame& f, double x, double y, std::array<double, 3>& origin,
               std::array<double, 3>& direction) {
  const double half = 0.5 * f.size;
  const double a = f.centre[0] + (x + 0.5 - half) / f.pixels_per_unit;
  const double b = f.centre[1] - (y + 0.5 - half) / f.pixels_per_unit;
  const double c = f.centre[2] + f.depth + 1.0 / f.pixels_per_unit;  // in front of everything framed
  for (std::size_t k = 0; k < 3; ++k) {
    origin[k] = a * f.right[k] + b * f.up[k] + c * f.toward[k];
    direction[k] = -f.toward[k];
  }
}

Image render(const std::vector<RenderMesh>& meshes, const RenderOptions& options) {
  using detail::Vec3;
  if (options.supersample < 1 || options.supersample > 4)
    throw Error(ErrorCategory::invalid_argument,
                "render: supersample " + std::to_string(options.supersample) + " is out of range",
                "supersample must be in [1, 4]");

  std::vector<std::vector<char>> used;
  const ViewFrame frame = detail::frame(meshes, options, used);
  const detail::Camera cam{frame.right, frame.up, frame.toward};
  const double depth_extent = frame.depth;
  const int ss = options.supersample;
  const int w = options.size * ss;  // samples per side
  const double ws = static_cast<double>(w);
  const double scale = frame.extent > 0 ? ws * (1.0 - 2.0 * frame_margin) / frame.extent : 1.0;
  const double depth_scale = depth_extent > 0 ? 1.0 / depth_extent : 1.0;
  const std::array<double, 3>& centre = frame.centre;
  const double fixed_max = ws * static_cast<double>(detail::fixed_one);

  // Light: a key light near the camera, a little above and to the left of it.
  Vec3 light;
  for (int k = 0; k < 3; ++k)
    light[static_cast<std::size_t>(k)] = cam.toward[static_cast<std::size_t>(k)] +
                                         0.5 * cam.up[static_cast<std::size_t>(k)] -
                                         0.35 * cam.right[static_cast<std::size_t>(k)];
  light = detail::normalised(light);

  // Project the used points, and shade the faces.
  std::vector<detail::ScreenMesh> screen(meshes.size());
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const RenderMesh& mesh = meshes[m];
    detail::ScreenMesh& sm = screen[m];
    const std::size_t n = mesh.points.size();
    sm.x.assign(n, 0);
    sm.y.assign(n, 0);
    sm.z.assign(n, 0.0f);
    for (std::size_t i = 0; i < n; ++i) {
      if (!used[m][i]) continue;
      const Vec3& p = mesh.points[i];
      const double sx = 0.5 * ws + (detail::dot(p, cam.right) - centre[0]) * scale;
      const double sy = 0.5 * ws - (detail::dot(p, cam.up) - centre[1]) * scale;
      const double fx = std::clamp(std::floor(sx * static_cast<double>(detail::fixed_one) + 0.5), 0.0, fixed_max);
      const double fy = std::clamp(std::floor(sy * static_cast<double>(detail::fixed_one) + 0.5), 0.0, fixed_max);
      sm.x[i] = static_cast<std::int32_t>(fx);
      sm.y[i] = static_cast<std::int32_t>(fy);
      sm.z[i] = static_cast<float>((detail::dot(p, cam.toward) - centre[2]) * depth_scale);
    }
    sm.face.resize(mesh.triangles.size());
    const std::uint32_t base = detail::pack(mesh.color.r, mesh.color.g, mesh.color.b);
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      const auto& tri = mesh.triangles[t];
      const Vec3& p0 = mesh.points[tri[0]];
      const Vec3& p1 = mesh.points[tri[1]];
      const Vec3& p2 = mesh.points[tri[2]];
      Vec3 d1{p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
      Vec3 d2{p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
      // Scale the edge vectors first so that the cross product cannot overflow.
      const double m1 = std::max({std::abs(d1[0]), std::abs(d1[1]), std::abs(d1[2])});
      const double m2 = std::max({std::abs(d2[0]), std::abs(d2[1]), std::abs(d2[2])});
      Vec3 normal{0, 0, 0};
      if (m1 > 0 && m2 > 0 && std::isfinite(m1) && std::isfinite(m2)) {
        for (auto& c : d1) c /= m1;
        for (auto& c : d2) c /= m2;
        normal = detail::cross(d1, d2);
      }
      const double len = std::sqrt(detail::dot(normal, normal));
      if (!(len > 0) || !std::isfinite(len)) {
        sm.face[t] = detail::skip_face;
        continue;
      }
      for (auto& c : normal) c /= len;
      double intensity = detail::ambient + detail::diffuse * std::abs(detail::dot(normal, light));
      if (detail::dot(normal, cam.toward) < 0) intensity *= detail::back_factor;
      const std::uint32_t c = mesh.face_colors.empty()
                                  ? base
                                  : detail::pack(mesh.face_colors[t].r, mesh.face_colors[t].g, mesh.face_colors[t].b);
      sm.face[t] = detail::scaled(c, intensity);
    }
  }

  // Rasterize band by band, and box-filter each band into the image.
  Image image;
  image.width = image.height = options.size;
  image.rgb.assign(static_cast<std::size_t>(options.size) * static_cast<std::size_t>(options.size) * 3, 0);
  const std::size_t wz = static_cast<std::size_t>(w);
  int band_rows = static_cast<int>(std::min<std::size_t>(detail::band_samples / wz, wz));
  band_rows = std::max(ss, band_rows / ss * ss);
  std::vector<std::uint32_t> colors(static_cast<std::size_t>(band_rows) * wz);
  std::vector<float> depths(colors.size());
  const std::uint32_t background = detail::pack(options.background.r, options.background.g, options.background.b);
  const double edge_half = options.edges ? 0.5 * ss : 0.0;
  const unsigned n_samples = static_cast<unsigned>(ss * ss);

  for (int band_y0 = 0; band_y0 < w; band_y0 += band_rows) {
    const int band_y1 = std::min(w, band_y0 + band_rows);
    const std::size_t count = static_cast<std::size_t>(band_y1 - band_y0) * wz;
    std::fill(colors.begin(), colors.begin() + static_cast<std::ptrdiff_t>(count), background);
    std::fill(depths.begin(), depths.begin() + static_cast<std::ptrdiff_t>(count),
              -std::numeric_limits<float>::infinity());
    for (std::size_t m = 0; m < meshes.size(); ++m) {
      const detail::ScreenMesh& sm = screen[m];
      const auto& tris = meshes[m].triangles;
      for (std::size_t t = 0; t < tris.size(); ++t) {
        const std::uint32_t color = sm.face[t];
        if (color & detail::skip_face) continue;
        const std::uint32_t a = tris[t][0], b = tris[t][1], c = tris[t][2];
        detail::raster_triangle(sm.x[a], sm.y[a], sm.z[a], sm.x[b], sm.y[b], sm.z[b], sm.x[c], sm.y[c], sm.z[c], color,
                                options.edges ? detail::scaled(color, detail::edge_factor) : color, edge_half, w,
                                band_y0, band_y1, colors.data(), depths.data());
      }
    }
    for (int oy = band_y0 / ss; oy < band_y1 / ss; ++oy) {
      std::uint8_t* out = image.rgb.data() + static_cast<std::size_t>(oy) * static_cast<std::size_t>(options.size) * 3;
      const std::uint32_t* in = colors.data() + static_cast<std::size_t>(oy * ss - band_y0) * wz;
      for (int ox = 0; ox < options.size; ++ox) {
        unsigned sum[3] = {0, 0, 0};
        for (int dy = 0; dy < ss; ++dy) {
          const std::uint32_t* s = in + static_cast<std::size_t>(dy) * wz + static_cast<std::size_t>(ox * ss);
          for (int dx = 0; dx < ss; ++dx) {
            sum[0] += s[dx] & 0xffu;
            sum[1] += (s[dx] >> 8) & 0xffu;
            sum[2] += (s[dx] >> 16) & 0xffu;
          }
        }
        for (int k = 0; k < 3; ++k) out[ox * 3 + k] = static_cast<std::uint8_t>((sum[k] + n_samples / 2) / n_samples);
      }
    }
  }
  return image;
}

void write_png(const Image& image, const std::filesystem::path& path,
               const std::vector<std::filesystem::path>& inputs) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height) * 3)
    throw Error(ErrorCategory::invalid_argument,
                "write_png: the image is " + std::to_string(image.width) + " x " + std::to_string(image.height) +
                    " pixels with " + std::to_string(image.rgb.size()) + " bytes of RGB data",
                "the image must be non-empty with width * height * 3 bytes");
  if ((static_cast<long long>(image.width) * 3 + 1) * image.height > INT_MAX)
    throw Error(ErrorCategory::resource_limit,
                "write_png: the image (" + std::to_string(image.width) + " x " + std::to_string(image.height) +
                    ") is too large for the PNG encoder",
                "render a smaller image");
  io::check_not_an_input(path, inputs);

  std::vector<unsigned char> png;
  png.reserve(image.rgb.size() / 4 + 1024);
  auto sink = [](void* context, void* data, int size) {
    auto* out = static_cast<std::vector<unsigned char>*>(context);
    const auto* bytes = static_cast<const unsigned char*>(data);
    out->insert(out->end(), bytes, bytes + size);
  };
  if (!stbi_write_png_to_func(sink, &png, image.width, image.height, 3, image.rgb.data(), image.width * 3))
    throw Error(ErrorCategory::resource_limit,
                "write_png: '" + path.string() + "': PNG encoding failed (out of memory)", "render a smaller image");
  io::write_file_atomically(
      path,
      [&](std::ostream& os) {
        os.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
      },
      inputs, true);
}

void render_png(const std::vector<RenderMesh>& meshes, const RenderOptions& options, const std::filesystem::path& path,
                const std::vector<std::filesystem::path>& inputs) {
  io::check_not_an_input(path, inputs);  // fail before the (possibly long) render
  write_png(render(meshes, options), path, inputs);
}

}  // namespace graft::render
