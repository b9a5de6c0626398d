// SPDX-License-Identifier: GPL-3.0-or-later
// Affine transforms of 3D space: translate, rotate, scale, mirror, a general 3x4 matrix,
// composed left to right, and their command-line syntax.
#pragma once

#include <graft/core/error.h>
#include <graft/core/internal/parse_numbers.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>

namespace graft {

/// An affine map x -> A x + t of R^3, stored as a row-major 3x4 matrix [A | t].
///
/// Value type; every factory checks its arguments and throws Error(invalid_argument) on
/// non-finite numbers, a zero axis or normal, a zero scale or a singular matrix, so a
/// Transform is always invertible. Composition reads left to right: `a.then(b)` applies a
/// first, then b, as the command-line syntax "a;b" does.
class Transform {
 public:
  using Matrix = std::array<double, 12>;  ///< row-major 3x4: m[4*r + c]

  /// The identity.
  Transform() : m_{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0} {}

  /// x -> x + (x, y, z).
  static Transform translation(double x, double y, double z) {
    return from_matrix({1, 0, 0, x, 0, 1, 0, y, 0, 0, 1, z});
  }

  /// Rotation by `degrees` (right-handed) about the axis through `centre` with direction
  /// (ax, ay, az), which need not be unit length but must not be zero.
  static Transform rotation(double ax, double ay, double az, double degrees, std::array<double, 3> centre = {0, 0, 0}) {
    const double len = std::sqrt(ax * ax + ay * ay + az * az);
    if (!(len > 0) || !std::isfinite(len) || !std::isfinite(degrees))
      throw Error(ErrorCategory::invalid_argument, "rotation: the axis must be a non-zero finite vector");
    ax /= len, ay /= len, az /= len;
    const double rad = degrees * 3.14159265358979323846 / 180.0;
    const double c = std::cos(rad), s = std::sin(rad), k = 1 - c;
    const double r[9] = {c + ax * ax * k,      ax * ay * k - az * s, ax * az * k + ay * s,
                         ay * ax * k + az * s, c + ay * ay * k,      ay * az * k - ax * s,
                         az * ax * k - ay * s, az * ay * k + ax * s, c + az * az * k};
    return about(r, centre);
  }

  /// Uniform scale by `s` (non-zero; negative is a point reflection) about `centre`.
  static Transform scaling(double s, std::array<double, 3> centre = {0, 0, 0}) {
    if (!(s != 0) || !std::isfinite(s))
      throw Error(ErrorCategory::invalid_argument, "scale: the factor must be finite and non-zero");
    const double r[9] = {s, 0, 0, 0, s, 0, 0, 0, s};
    return about(r, centre);
  }

  /// Reflection in the plane through `point` with normal (nx, ny, nz) (not zero).
  static Transform mirror(double nx, double ny, double nz, std::array<double, 3> point = {0, 0, 0}) {
    const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
    if (!(len > 0) || !std::isfinite(len))
      throw Error(ErrorCategory::invalid_argument, "mirror: the normal must be a non-zero finite vector");
    nx /= len, ny /= len, nz /= len;
    const double r[9] = {1 - 2 * nx * nx, -2 * nx * ny, -2 * nx * nz, -2 * ny * nx,   1 - 2 * ny * ny,
                         -2 * ny * nz,    -2 * nz * nx, -2 * nz * ny, 1 - 2 * nz * nz};
    return about(r, point);
  }

  /// A general affine map from its row-major 3x4 matrix. The 3x3 part must be invertible
  /// (|det| > 1e-12 times the cube of its largest entry).
  static Transform from_matrix(const Matrix& m) {
    double big = 0;
    for (double v : m) {
      if (!std::isfinite(v))
        throw Error(ErrorCategory::invalid_argument, "matrix: every entry must be a finite number");
    }
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) big = std::max(big, std::abs(m[4 * r + c]));
    Transform t;
    t.m_ = m;
    if (!(std::abs(t.determinant()) > 1e-12 * big * big * big))
      throw Error(ErrorCategory::invalid_argument, "matrix: the 3x3 part is singular",
                  "a transform must be invertible (no zero scale, no projection)");
    return t;
  }

  /// The map that applies *this first, then `next`. Throws Error(invalid_argument) when the
  /// product is not a Transform (an entry beyond the largest double, or a 3x3 part that
  /// rounding made singular: from_matrix's rule).
  Transform then(const Transform& next) const {
    const Matrix& a = next.m_;  // result = next * this
    const Matrix& b = m_;
    Matrix r{};
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 4; ++j) {
        double s = (j == 3) ? a[4 * i + 3] : 0.0;
        for (int k = 0; k < 3; ++k) s += a[4 * i + k] * b[4 * k + j];
        r[4 * i + j] = s;
      }
    }
    try {
      return from_matrix(r);
    } catch (const Error&) {
      throw Error(ErrorCategory::invalid_argument,
                  "composing these transforms overflows or collapses space (the product is not invertible in "
                  "double precision)",
                  "use smaller factors and moves");
    }
  }

  /// The image of point p.
  std::array<double, 3> apply(const std::array<double, 3>& p) const {
    std::array<double, 3> q{};
    for (int i = 0; i < 3; ++i) q[i] = m_[4 * i] * p[0] + m_[4 * i + 1] * p[1] + m_[4 * i + 2] * p[2] + m_[4 * i + 3];
    return q;
  }

  /// Determinant of the linear part; negative when the map reverses orientation.
  double determinant() const {
    const Matrix& m = m_;
    return m[0] * (m[5] * m[10] - m[6] * m[9]) - m[1] * (m[4] * m[10] - m[6] * m[8]) +
           m[2] * (m[4] * m[9] - m[5] * m[8]);
  }

  /// True when the map reverses orientation (faces must be flipped to keep normals outward).
  bool reverses_orientation() const { return determinant() < 0; }

  const Matrix& matrix() const noexcept { return m_; }

  /// The 4x4 homogeneous matrix, row-major, as 16 numbers (last row 0 0 0 1).
  std::array<double, 16> matrix4() const {
    std::array<double, 16> r{};
    for (int i = 0; i < 12; ++i) r[i] = m_[i];
    r[15] = 1;
    return r;
  }

 private:
  // x -> R (x - c) + c
  static Transform about(const double r[9], const std::array<double, 3>& c) {
    Matrix m{};
    for (int i = 0; i < 3; ++i) {
      double t = c[i];
      for (int k = 0; k < 3; ++k) {
        m[4 * i + k] = r[3 * i + k];
        t -= r[3 * i + k] * c[k];
      }
      m[4 * i + 3] = t;
    }
    return from_matrix(m);
  }

  Matrix m_;
};

/// Parses the command-line transform syntax: one or more of
///   translate:x,y,z | rotate:ax,ay,az,deg | rotate:ax,ay,az,deg,cx,cy,cz | scale:s |
///   scale:s,cx,cy,cz | mirror:nx,ny,nz | mirror:nx,ny,nz,px,py,pz | matrix:m00,...,m23
/// joined by ';' and applied left to right. Throws Error(invalid_argument) naming the bad
/// part and showing the syntax.
inline Transform parse_transform(std::string_view text) {
  static const char* syntax =
      "use translate:x,y,z  rotate:ax,ay,az,deg[,cx,cy,cz]  scale:s[,cx,cy,cz]  "
      "mirror:nx,ny,nz[,px,py,pz]  matrix:m00,...,m23 (12 numbers), joined by ';'";
  Transform total;
  bool any = false;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t semi = text.find(';', start);
    const std::string_view part =
        internal::trim(text.substr(start, semi == std::string_view::npos ? std::string_view::npos : semi - start));
    start = (semi == std::string_view::npos) ? text.size() + 1 : semi + 1;
    if (part.empty()) continue;
    const std::size_t colon = part.find(':');
    if (colon == std::string_view::npos)
      throw Error(ErrorCategory::invalid_argument, "transform '" + internal::shown(part) + "': missing ':'", syntax);
    const std::string_view kind = part.substr(0, colon), args = part.substr(colon + 1);
    Transform t;
    if (kind == "translate") {
      auto v = internal::parse_numbers(args, part, {3}, "translate:x,y,z");
      t = Transform::translation(v[0], v[1], v[2]);
    } else if (kind == "rotate") {
      auto v = internal::parse_numbers(args, part, {4, 7}, "rotate:ax,ay,az,deg or rotate:ax,ay,az,deg,cx,cy,cz");
      std::array<double, 3> c{0, 0, 0};
      if (v.size() == 7) c = {v[4], v[5], v[6]};
      t = Transform::rotation(v[0], v[1], v[2], v[3], c);
    } else if (kind == "scale") {
      auto v = internal::parse_numbers(args, part, {1, 4}, "scale:s or scale:s,cx,cy,cz");
      std::array<double, 3> c{0, 0, 0};
      if (v.size() == 4) c = {v[1], v[2], v[3]};
      t = Transform::scaling(v[0], c);
    } else if (kind == "mirror") {
      auto v = internal::parse_numbers(args, part, {3, 6}, "mirror:nx,ny,nz or mirror:nx,ny,nz,px,py,pz");
      std::array<double, 3> p{0, 0, 0};
      if (v.size() == 6) p = {v[3], v[4], v[5]};
      t = Transform::mirror(v[0], v[1], v[2], p);
    } else if (kind == "matrix") {
      auto v = internal::parse_numbers(args, part, {12}, "matrix: 12 numbers, row-major 3x4");
      Transform::Matrix m{};
      for (int i = 0; i < 12; ++i) m[i] = v[i];
      t = Transform::from_matrix(m);
    } else {
      throw Error(ErrorCategory::invalid_argument,
                  "transform '" + internal::shown(part) + "': unknown kind '" + internal::shown(kind, 20) + "'", syntax);
    }
    try {
      total = total.then(t);
    } catch (const Error& e) {
      throw Error(ErrorCategory::invalid_argument, "transform '" + internal::shown(text) + "': " + e.what());
    }
    any = true;
  }
  if (!any) throw Error(ErrorCategory::invalid_argument, "empty transform", syntax);
  return total;
}

}  // namespace graft
