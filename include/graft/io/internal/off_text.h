// SPDX-License-Identifier: GPL-3.0-or-later
// A reader of text OFF files (internal to read_mesh): one pass over the bytes, numbers by
// std::from_chars, no allocation per line. CGAL's reader took 40 ms of the 110 that reading
// the armadillo cost, read face corners written "2.5" as 2, sized a polygon by its announced
// corner count before reading any, and converted a negative corner to an unsigned number
// (undefined behaviour, found by fuzz_read_off).
#pragma once

#include <graft/core/color.h>
#include <graft/core/error.h>
#include <graft/core/types.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace graft::internal {

/// What parse_off_text read: one entry per point and per polygon; `colors` has one per
/// polygon when every face line carries a colour, and is empty otherwise.
struct OffText {
  std::vector<Point_3> points;
  std::vector<std::vector<std::size_t>> polygons;
  std::vector<Rgb> colors;
};

/// Reads a text OFF file: a keyword ([ST][C][N]OFF), the counts (points, faces and edges; the
/// edges may be left out) on its line or the next, then a point a line (three coordinates;
/// what follows them, a normal or a colour, is skipped) and a face a line (its corner count,
/// the corners, and optionally a colour: three or four integers 0-255 or reals 0-1). '#'
/// starts a comment anywhere; blank lines are skipped; lines may end in "\r\n".
///
/// 4OFF points are homogeneous (x y z w, divided by w); nOFF reads dimension 3 only. Returns
/// false, reading nothing, for "OFF BINARY", left to CGAL's reader. Throws Error naming `name`
/// and the line: io for what is not OFF (no keyword, a count or a corner that is not a whole
/// number from 0, a coordinate that is not a number, a face with fewer corners than it
/// announces, counts a file of `text.size()` bytes cannot hold, a file that ends early);
/// invalid_mesh for a coordinate written nan or inf. O(size of the text).
inline bool parse_off_text(std::string_view text, const std::string& name, OffText& out) {
  const char* p = text.data();
  const char* const end = p + text.size();
  const char* line = p;  // the start of the current line, for messages

  auto line_number = [&](const char* at) {
    return std::to_string(1 + std::count(text.data(), at, '\n'));
  };
  auto fail = [&](ErrorCategory category, const char* at, const std::string& what, const char* hint) {
    throw Error(category,
                (category == ErrorCategory::io ? name + ": cannot parse it as OFF: line " : name + ": line ") +
                    line_number(at) + ": " + what,
                hint);
  };
  auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; };
  // To the next line that holds data; false at the end of the text.
  auto next_line = [&]() {
    while (p < end) {
      while (p < end && (space(*p) || *p == '\n')) ++p;
      if (p < end && *p == '#') {
        while (p < end && *p != '\n') ++p;
        continue;
      }
      if (p < end) {
        line = p;
        return true;
      }
    }
    return false;
  };
  // The next token of the current line (empty at its end or at a comment).
  auto token = [&]() {
    while (p < end && space(*p)) ++p;
    const char* from = p;
    if (p < end && *p == '#') return std::string_view(from, 0);
    while (p < end && !space(*p) && *p != '\n' && *p != '#') ++p;
    return std::string_view(from, static_cast<std::size_t>(p - from));
  };
  auto skip_line = [&]() {
    while (p < end && *p != '\n') ++p;
  };
  auto whole = [](std::string_view t, unsigned long long& v) {
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    return !t.empty() && r.ec == std::errc() && r.ptr == t.data() + t.size();
  };
  auto real = [](std::string_view t, double& v) {
    if (!t.empty() && t[0] == '+') t.remove_prefix(1);
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    return !t.empty() && r.ec == std::errc() && r.ptr == t.data() + t.size();
  };
  const char* const syntax = "the file is truncated or corrupt";
  auto ends_early = [&](unsigned long long announced, const char* what, unsigned long long read) {
    throw Error(ErrorCategory::io,
                name + ": cannot parse it as OFF: the header announces " + std::to_string(announced) + " " + what +
                    ", the file ends after " + std::to_string(read) + " (truncated?)",
                syntax);
  };
  auto not_finite = [&](std::string_view w, const std::string& written) {
    throw Error(ErrorCategory::invalid_mesh,
                name + ": line " + line_number(w.data()) + " has a coordinate '" + written + "' (NaN or infinite)",
                "repair the file: every coordinate must be a finite number");
  };

  // The keyword.
  if (!next_line()) throw Error(ErrorCategory::io, name + ": the file holds nothing but comments", syntax);
  std::string_view word = token();
  const bool keyword = word.size() >= 3 && word.substr(word.size() - 3) == "OFF";
  if (!keyword)
    throw Error(ErrorCategory::io, name + ": cannot parse it as OFF (it does not start with an OFF keyword)",
                "check the file, e.g. by opening it in MeshLab");
  std::string_view prefix = word.substr(0, word.size() - 3);
  if (prefix.substr(0, 2) == "ST") prefix.remove_prefix(2);
  if (!prefix.empty() && prefix[0] == 'C') prefix.remove_prefix(1);
  if (!prefix.empty() && prefix[0] == 'N') prefix.remove_prefix(1);
  const bool homogeneous = !prefix.empty() && prefix[0] == '4';  // x y z w
  if (homogeneous) prefix.remove_prefix(1);
  const bool dimension = !prefix.empty() && prefix[0] == 'n';  // the dimension follows the keyword
  if (dimension) prefix.remove_prefix(1);
  if (!prefix.empty())
    throw Error(ErrorCategory::io, name + ": cannot parse it as OFF (unknown keyword '" + std::string(word.substr(0, 20)) + "')",
                "check the file, e.g. by opening it in MeshLab");
  std::string_view t = token();
  if (t == "BINARY") return false;
  if (dimension) {
    if (t.empty() && (skip_line(), next_line())) t = token();
    if (t != "3")
      throw Error(ErrorCategory::io,
                  name + ": an nOFF file of dimension '" + std::string(t.substr(0, 20)) + "': only 3 is read",
                  "write the points in three dimensions");
    t = token();
  }

  // The counts: on the keyword's line, or on the next line with data.
  std::string_view counts[3];
  std::size_t n_counts = 0;
  if (t.empty()) {
    skip_line();
    if (!next_line()) fail(ErrorCategory::io, end, "the file ends before the counts of points and faces", syntax);
    t = token();
  }
  while (!t.empty() && n_counts < 3) counts[n_counts++] = t, t = token();
  if (n_counts < 2 || !t.empty()) {
    fail(ErrorCategory::io, line, "expected the counts of points, faces (and edges)", syntax);
  }
  unsigned long long nv = 0, nf = 0;
  for (std::size_t i = 0; i < n_counts; ++i)
    if (!counts[i].empty() && counts[i][0] == '-')
      throw Error(ErrorCategory::io,
                  name + ": its header announces " + std::string(counts[0]) + " vertices and " +
                      std::string(counts[1]) + " faces: a count cannot be negative",
                  "the file is corrupt");
  unsigned long long ne = 0;
  if (!whole(counts[0], nv) || !whole(counts[1], nf) || (n_counts == 3 && !whole(counts[2], ne)))
    fail(ErrorCategory::io, line, "the counts of points and faces must be whole numbers", syntax);
  // At least "x y z\n" (6 bytes) per point and "3 a b c\n" (8 bytes) per face.
  const std::uintmax_t size = text.size();
  if (nv > size / 6 || nf > size / 8 || 6 * nv + 8 * nf > size)
    throw Error(ErrorCategory::io,
                name + ": its header announces " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                    " faces, more than a file of " + std::to_string(size) + " bytes can hold",
                "the file is truncated or corrupt");
  skip_line();

  out.points.clear();
  out.polygons.clear();
  out.colors.clear();
  out.points.reserve(static_cast<std::size_t>(nv));
  for (unsigned long long v = 0; v < nv; ++v) {
    if (!next_line()) ends_early(nv, "points", v);
    double c[4] = {0, 0, 0, 1};
    for (int k = 0; k < (homogeneous ? 4 : 3); ++k) {
      double& x = c[k];
      const std::string_view w = token();
      if (w.empty())
        fail(ErrorCategory::io, line, homogeneous ? "a point needs four coordinates" : "a point needs three coordinates",
             syntax);
      if (!real(w, x)) {
        std::string lower(w.substr(0, 12));
        for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
        const std::string_view l(lower);
        if (l.find("nan") != std::string_view::npos || l.find("inf") != std::string_view::npos) not_finite(w, lower);
        fail(ErrorCategory::io, w.data(), "'" + std::string(w.substr(0, 30)) + "' is not a number (a coordinate)",
             syntax);
      }
      if (!std::isfinite(x)) not_finite(w, std::string(w.substr(0, 12)));  // (from_chars reads "inf" and "nan")
    }
    if (homogeneous) {
      if (c[3] == 0) fail(ErrorCategory::invalid_mesh, line, "a point at infinity (w = 0)", "every point must be finite");
      c[0] /= c[3], c[1] /= c[3], c[2] /= c[3];
    }
    out.points.emplace_back(c[0], c[1], c[2]);
    skip_line();  // a normal, a colour, texture coordinates
  }

  out.polygons.resize(static_cast<std::size_t>(nf));
  std::vector<Rgb> colors;
  bool every_face_coloured = true;
  for (unsigned long long f = 0; f < nf; ++f) {
    if (!next_line()) ends_early(nf, "faces", f);
    std::string_view w = token();
    unsigned long long n = 0;
    if (!whole(w, n))
      fail(ErrorCategory::io, w.data(),
           "a face starts with its number of corners, not '" + std::string(w.substr(0, 30)) + "'", syntax);
    std::vector<std::size_t>& poly = out.polygons[static_cast<std::size_t>(f)];
    // A corner takes two bytes at least: a count beyond what the line can hold is refused
    // before anything is allocated for it.
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
    if (n > static_cast<unsigned long long>((eol ? eol : end) - p) / 2 + 1)
      fail(ErrorCategory::io, w.data(),
           "a face announces " + std::to_string(n) + " corners, more than its line holds", syntax);
    poly.resize(static_cast<std::size_t>(n));
    for (std::size_t& corner : poly) {
      w = token();
      unsigned long long i = 0;
      if (w.empty())
        fail(ErrorCategory::io, line, "a face announces " + std::to_string(n) + " corners and lists fewer", syntax);
      if (!whole(w, i) || i > std::numeric_limits<std::size_t>::max() / 2)
        fail(ErrorCategory::io, w.data(),
             "a face's corner '" + std::string(w.substr(0, 30)) + "' is not a point's number (a whole number from 0)",
             "the file is corrupt");
      corner = static_cast<std::size_t>(i);
    }
    // A colour: three or four numbers, integers 0-255 or (any written as a real) 0-1.
    std::string_view extra[5];
    std::size_t n_extra = 0;
    while (n_extra < 5 && !(extra[n_extra] = token()).empty()) ++n_extra;
    skip_line();
    if (!every_face_coloured) continue;
    bool ok = n_extra == 3 || n_extra == 4;
    double c[3] = {0, 0, 0};
    bool reals = false;
    for (std::size_t k = 0; ok && k < n_extra; ++k) {
      double x = 0;
      ok = real(extra[k], x) && std::isfinite(x);
      reals = reals || extra[k].find_first_of(".eE") != std::string_view::npos;
      if (k < 3) c[k] = x;
    }
    if (!ok) {
      every_face_coloured = false;
      continue;
    }
    auto channel = [&](double x) {
      return static_cast<std::uint8_t>(std::clamp(std::lround(reals ? 255 * x : x), 0L, 255L));
    };
    colors.push_back(Rgb{channel(c[0]), channel(c[1]), channel(c[2])});
  }
  if (every_face_coloured && nf > 0) out.colors = std::move(colors);
  return true;
}

}  // namespace graft::internal
