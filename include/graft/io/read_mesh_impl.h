// SPDX-License-Identifier: GPL-3.0-or-later
// Definitions for read_mesh.h.
#pragma once

#include <graft/io/read_mesh.h>
#include <graft/io/internal/off_text.h>
#include <graft/core/internal/index_maps.h>
#include <graft/core/internal/parse_numbers.h>
#include <graft/core/types.h>

#include <CGAL/IO/Color.h>
#include <CGAL/IO/OBJ.h>
#include <CGAL/IO/OFF.h>
#include <CGAL/IO/PLY.h>
#include <CGAL/IO/STL.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_2_algorithms.h>
#include <CGAL/Polygon_mesh_processing/compute_normal.h>
#include <CGAL/Polygon_mesh_processing/triangulate_faces.h>
#include <CGAL/Projection_traits_3.h>
#include <CGAL/boost/graph/helpers.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <limits>
#include <numeric>
#include <sstream>
#include <string_view>
#include <cstring>
#include <string>
#include <type_traits>
#include <unordered_map>
#include <utility>

namespace graft {
namespace internal {

/// Lower-case extension without the dot ("off"), or "" when there is none.
inline std::string lower_extension(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  if (!e.empty() && e[0] == '.') e.erase(0, 1);
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

inline std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

/// A polygon as CGAL's OFF reader fills it: the reader sizes it by the count at the start of
/// its face line, before reading an index, so a corrupt count ("2000000000 0 1 2" in a file
/// of 45 bytes) would allocate gigabytes. This one refuses a size the file being read cannot
/// hold (each index takes at least two bytes): `limit` and `file` are set around the read, on
/// the reading thread.
struct BoundedPolygon : std::vector<std::size_t> {
  static inline thread_local std::uintmax_t limit = 0;
  static inline thread_local const std::string* file = nullptr;
  void resize(std::size_t n) {
    if (n > limit)
      throw Error(ErrorCategory::io,
                  (file ? *file : std::string("the file")) + ": a face announces " + std::to_string(n) +
                      " corners, more than the file can hold",
                  "the file is truncated or corrupt");
    std::vector<std::size_t>::resize(n);
  }
};

/// A polygon soup as read from a file, before it becomes a mesh.
struct Soup {
  std::vector<Point_3> points;
  std::vector<std::vector<std::size_t>> polygons;
  std::vector<Rgb> colors;  // one per polygon, or empty
};

/// Checks a PLY file's element counts and list lengths against the file before CGAL's reader
/// allocates for them: CGAL sizes a list by the count in front of it, so a corrupt count
/// ("property list int int", 2^31 in a small file) would allocate gigabytes and read on for
/// seconds. Each element's records must fit in the bytes left (binary: a record's scalars and
/// list counts; ASCII: two bytes a value), and so must each list (negative counts refused). Walks the file once (binary: record by record;
/// ASCII: value by value); leaves `is` at the start. A header it does not understand is left to
/// CGAL. Throws Error(io).
inline void check_ply_counts(std::istream& is, std::uintmax_t size, const std::string& name) {
  struct Property {
    int bytes = 0, count_bytes = 0;  // count_bytes > 0: a list, its count's size; 0 bytes: unknown type
    bool count_signed = false;
  };
  struct Element {
    std::string name;
    unsigned long long count = 0;
    std::vector<Property> properties;
  };
  auto bytes_of = [](const std::string& t) {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
    if (t == "double" || t == "float64") return 8;
    return 0;
  };
  auto leave = [&] {
    is.clear();
    is.seekg(0);
  };
  std::string line, format;
  std::vector<Element> elements;
  if (!std::getline(is, line) || line.rfind("ply", 0) != 0) return leave();
  while (std::getline(is, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "end_header") break;
    if (key == "format") {
      ls >> format;
    } else if (key == "element") {
      Element e;
      std::string count;
      ls >> e.name >> count;
      char* end = nullptr;
      errno = 0;
      e.count = std::strtoull(count.c_str(), &end, 10);
      if (count.empty() || !std::isdigit(static_cast<unsigned char>(count[0])) || !end || *end || errno == ERANGE)
        // (CGAL's reader took "-1" for 2^64 - 1 records and read on for ever)
        throw Error(ErrorCategory::io,
                    name + ": its PLY header gives the element '" + internal::shown(e.name, 30) + "' the count '" +
                        internal::shown(count, 30) + "', not a whole number from 0",
                    "the file is corrupt");
      for (const Element& before : elements)
        if (before.name == e.name)
          throw Error(ErrorCategory::io, name + ": its PLY header has two elements named '" + internal::shown(e.name, 30) + "'",
                      "the file is corrupt");
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty())  // (CGAL's reader would add it to an element that is not there)
        throw Error(ErrorCategory::io, name + ": its PLY header names a property before any element",
                    "the file is corrupt: each 'property' line follows an 'element' line");
      std::string type;
      ls >> type;
      Property p;
      if (type == "list") {
        std::string ct, it;
        ls >> ct >> it;
        // A count is an integer type (a float count is CGAL's to read, not walked here).
        const bool integer = ct != "float" && ct != "double" && ct != "float32" && ct != "float64";
        p.count_bytes = integer ? bytes_of(ct) : 0, p.bytes = bytes_of(it);
        p.count_signed = ct == "char" || ct == "short" || ct == "int" || ct == "int8" || ct == "int16" || ct == "int32";
        if (!p.count_bytes) p.bytes = 0;  // not walkable
      } else {
        p.bytes = bytes_of(type);
        // CGAL's reader takes a point's coordinates as float or double only (and read through
        // a null pointer for another type: found by fuzz_read_ply).
        std::string property;
        ls >> property;
        const bool real = type == "float" || type == "double" || type == "float32" || type == "float64";
        if (elements.back().name == "vertex" && (property == "x" || property == "y" || property == "z") && !real)
          throw Error(ErrorCategory::io,
                      name + ": its PLY vertex coordinate '" + property + "' is of type '" + internal::shown(type, 20) +
                          "'; graft reads coordinates written as float or double",
                      "convert the file, e.g. with MeshLab");
      }
      elements.back().properties.push_back(p);
    }
  }
  if (!is)  // (CGAL's reader sized its elements by the counts all the same: 400 MB for a 3 kB file)
    throw Error(ErrorCategory::io, name + ": its PLY header has no end_header line",
                "the file is truncated or not PLY");
  const bool ascii = format == "ascii", little = format == "binary_little_endian";
  if (!ascii && !little && format != "binary_big_endian") return leave();
  const std::uintmax_t start = static_cast<std::uintmax_t>(is.tellg());
  if (start > size) return leave();
  auto refuse = [&](const std::string& what) {
    throw Error(ErrorCategory::io, name + ": " + what + ", more than a file of " + std::to_string(size) + " bytes can hold",
                "the file is truncated or corrupt");
  };
  // The counts alone. A record takes at least its scalars' bytes and its lists' counts (binary)
  // or two bytes a value, the file's last value one (ASCII); and no file holds more records of
  // an element than it has bytes, whatever its properties (CGAL loops over every record, even
  // an empty one).
  const std::uintmax_t body = size - start;
  std::uintmax_t least = 0;
  bool walkable = true;
  for (const auto& e : elements) {
    std::uintmax_t per = 0;
    for (const auto& p : e.properties) {
      per += ascii ? 2u : static_cast<unsigned>(p.count_bytes ? p.count_bytes : p.bytes);
      walkable = walkable && p.bytes > 0;
    }
    if (e.count > body || (per && e.count > (body + 1) / per))
      refuse("its header announces " + std::to_string(e.count) + " " + e.name + " elements");
    least += e.count * per;
    if (least > body + 1) refuse("its header's elements");
  }
  const bool lists = std::any_of(elements.begin(), elements.end(), [](const Element& e) {
    return std::any_of(e.properties.begin(), e.properties.end(), [](const Property& p) { return p.count_bytes > 0; });
  });
  if (!lists || !walkable) return leave();
  // Each list's count against what is left of the file.
  std::vector<char> data(static_cast<std::size_t>(size - start));
  is.read(data.data(), static_cast<std::streamsize>(data.size()));
  const std::size_t n = static_cast<std::size_t>(is.gcount());
  std::size_t at = 0;
  auto list_refused = [&](unsigned long long c, const Element& e) {
    throw Error(ErrorCategory::io,
                name + ": a " + e.name + " element's list of " + std::to_string(c) +
                    " values runs past the end of the file (" + std::to_string(size) + " bytes)",
                "the file is truncated or corrupt");
  };
  if (ascii) {
    auto skip_value = [&] {
      while (at < n && std::isspace(static_cast<unsigned char>(data[at]))) ++at;
      const std::size_t from = at;
      while (at < n && !std::isspace(static_cast<unsigned char>(data[at]))) ++at;
      return from;
    };
    for (const auto& e : elements)
      for (unsigned long long r = 0; r < e.count && at < n; ++r)
        for (const auto& p : e.properties) {
          const std::size_t from = skip_value();
          if (!p.count_bytes) continue;
          const unsigned long long c = std::strtoull(std::string(data.data() + from, at - from).c_str(), nullptr, 10);
          if (c > (n - at) / 2 + 1) list_refused(c, e);
          for (unsigned long long k = 0; k < c && at < n; ++k) skip_value();
        }
  } else {
    auto read_count = [&](int bytes) {
      unsigned long long c = 0;
      for (int k = 0; k < bytes; ++k) {
        const unsigned long long b = static_cast<unsigned char>(data[at + static_cast<std::size_t>(little ? k : bytes - 1 - k)]);
        c |= b << (8 * k);
      }
      at += static_cast<std::size_t>(bytes);
      return c;
    };
    for (const auto& e : elements)
      for (unsigned long long r = 0; r < e.count; ++r)
        for (const auto& p : e.properties) {
          if (!p.count_bytes) {
            at += static_cast<std::size_t>(p.bytes);
            continue;
          }
          if (at + static_cast<std::size_t>(p.count_bytes) > n) return leave();  // truncated: CGAL says so
          const unsigned long long c = read_count(p.count_bytes);
          if (p.count_signed && (c >> (8 * p.count_bytes - 1)) & 1u)
            throw Error(ErrorCategory::io, name + ": a " + e.name + " element's list has a negative count",
                        "the file is corrupt");
          if (c > (n - at) / static_cast<unsigned>(p.bytes)) list_refused(c, e);
          at += static_cast<std::size_t>(c) * static_cast<std::size_t>(p.bytes);
        }
  }
  leave();
}

/// Reads the soup of the `size` bytes of `is` (seekable, at its start) in `format`, throwing
/// Error(io) for unparsable contents; `name` is how messages call the source.
inline Soup read_soup(std::istream& is, std::uintmax_t size, const std::string& format, const std::string& name) {
  if (size == 0) throw Error(ErrorCategory::io, name + ": the file is empty", "give a mesh file with faces");
  Soup s;
  std::vector<CGAL::IO::Color> colors;
  bool ok = false;
  try {
    if (format == "off") {
      std::string text(static_cast<std::size_t>(size), '\0');
      is.read(text.data(), static_cast<std::streamsize>(text.size()));
      text.resize(static_cast<std::size_t>(is.gcount()));
      OffText off;
      if (parse_off_text(text, name, off)) {
        s.points = std::move(off.points);
        s.polygons = std::move(off.polygons);
        s.colors = std::move(off.colors);
        return s;
      }
      // OFF BINARY: CGAL's reader, each polygon sized no larger than the file can hold
      // (BoundedPolygon), then moved into the soup.
      is.clear();
      is.seekg(0);
      std::vector<BoundedPolygon> polygons;
      BoundedPolygon::limit = size / 2;
      BoundedPolygon::file = &name;
      struct Reset {
        ~Reset() { BoundedPolygon::limit = 0, BoundedPolygon::file = nullptr; }
      } reset;
      ok = CGAL::IO::read_OFF(is, s.points, polygons,
                              CGAL::parameters::face_color_output_iterator(std::back_inserter(colors)).verbose(false));
      s.polygons.reserve(polygons.size());
      for (auto& p : polygons) s.polygons.push_back(std::move(static_cast<std::vector<std::size_t>&>(p)));
    } else if (format == "obj") {
      ok = CGAL::IO::read_OBJ(is, s.points, s.polygons, CGAL::parameters::verbose(false));
      // In the file's own numbering (from 1; CGAL takes 0 and negatives as counted from the
      // points read so far), for check_soup's message would count from 0.
      for (std::size_t f = 0; ok && f < s.polygons.size(); ++f)
        for (std::size_t v : s.polygons[f])
          if (v >= s.points.size())
            throw Error(ErrorCategory::invalid_mesh,
                        name + ": face " + std::to_string(f + 1) + " refers to a point the file does not have (it has " +
                            std::to_string(s.points.size()) + " points, numbered from 1; 0 is not a point in OBJ)",
                        "the file is corrupt");
    } else if (format == "ply") {
      std::vector<CGAL::IO::Color> vertex_colors;
      check_ply_counts(is, size, name);
      ok = CGAL::IO::read_PLY(is, s.points, s.polygons, colors, vertex_colors, false);
    } else if (format == "stl") {
      // A binary STL is an 80-byte header, a 32-bit triangle count and 50 bytes per triangle.
      // Check that before parsing, so that garbage is not taken for triangles.
      char head[84] = {};
      is.read(head, 84);
      const bool ascii =
          std::string(head, head + std::min<std::size_t>(5, static_cast<std::size_t>(is.gcount()))) == "solid";
      if (!ascii) {
        std::uint32_t n = 0;
        if (is.gcount() == 84)
          n = static_cast<std::uint32_t>(static_cast<unsigned char>(head[80])) |
              static_cast<std::uint32_t>(static_cast<unsigned char>(head[81])) << 8 |
              static_cast<std::uint32_t>(static_cast<unsigned char>(head[82])) << 16 |
              static_cast<std::uint32_t>(static_cast<unsigned char>(head[83])) << 24;
        if (is.gcount() != 84 || size != 84 + 50ull * n)
          throw Error(ErrorCategory::io,
                      name +
                          ": not a valid STL file (neither ASCII 'solid ...' nor a binary STL whose size matches its "
                          "triangle count)",
                      "the file may be truncated or not an STL file");
      }
      is.clear();
      is.seekg(0);
      std::vector<std::array<std::size_t, 3>> tris;
      ok = CGAL::IO::read_STL(is, s.points, tris, CGAL::parameters::verbose(false));
      s.polygons.reserve(tris.size());
      for (const auto& t : tris) s.polygons.push_back({t[0], t[1], t[2]});
    } else {
      throw Error(ErrorCategory::io, name + ": unknown mesh format '." + format + "'",
                  "use a file ending in .off, .obj, .ply or .stl");
    }
  } catch (const std::length_error&) {
    // A count CGAL takes for a size no container can have.
    throw Error(ErrorCategory::io, name + ": it announces more elements than memory can hold",
                "the file is corrupt or truncated");
  } catch (const std::bad_alloc&) {
    // CGAL's readers reserve what the header announces: a corrupt count ends here.
    throw Error(ErrorCategory::io, name + ": its header announces more elements than memory can hold",
                "the file is corrupt or truncated");
  }
  if (!ok) {
    // Text formats: CGAL's readers stop at a coordinate written "nan" or "inf" without saying
    // so. Only here, on the way out, the file is looked through for such a word.
    is.clear();
    is.seekg(0);
    std::string line;
    for (std::size_t n = 1; std::getline(is, line); ++n) {
      std::string word;
      for (std::size_t i = 0; i <= line.size(); ++i) {
        const char c = i < line.size() ? line[i] : ' ';
        if (std::isalpha(static_cast<unsigned char>(c))) {
          word += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
          continue;
        }
        if (word == "nan" || word == "inf" || word == "infinity")
          throw Error(ErrorCategory::invalid_mesh,
                      name + ": line " + std::to_string(n) + " has a coordinate '" + word +
                          "' (NaN or infinite)",
                      "repair the file: every coordinate must be a finite number");
        word.clear();
      }
    }
    throw Error(ErrorCategory::io,
                name + ": cannot parse it as " + upper(format) + " (truncated, or not " + upper(format) + ")",
                "check the file, e.g. by opening it in MeshLab");
  }
  if (colors.size() == s.polygons.size() && !colors.empty()) {
    s.colors.reserve(colors.size());
    for (const auto& c : colors) s.colors.push_back(Rgb{c.red(), c.green(), c.blue()});
  }
  return s;
}

/// Checks finiteness, magnitude (kLargestCoordinate), indices and non-emptiness; throws Error(invalid_mesh).
inline void check_soup(const Soup& s, const std::string& name) {
  // One pass: the points that are not finite, and the first beyond kLargestCoordinate (where
  // lengths, areas and squared distances overflow to infinity: no measure would be true).
  std::size_t bad = 0, first_bad = 0, first_far = s.points.size();
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const auto& p = s.points[i];
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) {
      if (bad++ == 0) first_bad = i;
    } else if (first_far == s.points.size() &&
               std::max({std::abs(p.x()), std::abs(p.y()), std::abs(p.z())}) > kLargestCoordinate) {
      first_far = i;
    }
  }
  if (bad)
    throw Error(ErrorCategory::invalid_mesh,
                name + ": " + std::to_string(bad) + " points have NaN or infinite coordinates (the first is point " +
                    std::to_string(first_bad) + ")",
                "repair the file: every coordinate must be a finite number");
  if (first_far < s.points.size()) {
    const auto& p = s.points[first_far];
    char magnitude[32];
    std::snprintf(magnitude, sizeof magnitude, "%.3g", std::max({std::abs(p.x()), std::abs(p.y()), std::abs(p.z())}));
    throw Error(ErrorCategory::invalid_mesh,
                name + ": point " + std::to_string(first_far) + " has a coordinate beyond 1e18 in magnitude (" +
                    magnitude + "), where lengths and areas overflow",
                "repair the file: every coordinate must lie within 1e18 of 0");
  }
  if (s.polygons.empty())
    throw Error(ErrorCategory::invalid_mesh, name + ": the file has no faces",
                "graft works on surface meshes; a point cloud must be meshed first");
  for (std::size_t f = 0; f < s.polygons.size(); ++f)
    for (std::size_t v : s.polygons[f])
      if (v >= s.points.size())
        throw Error(ErrorCategory::invalid_mesh,
                    name + ": face " + std::to_string(f) + " uses point " + std::to_string(v) + " but there are only " +
                        std::to_string(s.points.size()) + " points",
                    "the file is corrupt");
}

/// The repairs of ReadOptions::repair, keeping the colours aligned with the polygons.
inline void repair_soup(Soup& s, ReadReport& report) {
  // 1. Merge exactly coincident points where the file leaves its surface open (stable: the
  //    first occurrence wins). A point whose every edge the file's own polygons use twice, once
  //    each way, is where the file's surface is already joined up: a twin of it belongs to a
  //    separate sheet touching there, and merging the two would pinch a clean surface (which
  //    orienting then opens up again, with new border edges). Such points are kept apart.
  std::vector<std::size_t> order(s.points.size());
  std::iota(order.begin(), order.end(), 0);
  auto less = [&](std::size_t a, std::size_t b) {
    const auto &p = s.points[a], &q = s.points[b];
    if (p.x() != q.x()) return p.x() < q.x();
    if (p.y() != q.y()) return p.y() < q.y();
    if (p.z() != q.z()) return p.z() < q.z();
    return a < b;
  };
  std::sort(order.begin(), order.end(), less);
  // Only points with a twin need their edges looked at (most files have none).
  std::vector<char> twin(s.points.size(), 0);
  bool any_twin = false;
  for (std::size_t k = 1; k < order.size(); ++k)
    if (s.points[order[k - 1]] == s.points[order[k]]) twin[order[k - 1]] = twin[order[k]] = 1, any_twin = true;
  std::vector<char> on_border(s.points.size(), 0);  // open, or not cleanly joined, by the file's indices
  if (any_twin) {
    // The edges at twins, each as (low << 32 | high << 1 | drawn low to high), sorted.
    std::vector<std::uint64_t> edges;
    const bool packable = s.points.size() < (std::size_t{1} << 31);
    for (const auto& poly : s.polygons)
      for (std::size_t i = 0; i < poly.size(); ++i) {
        const std::size_t a = poly[i], b = poly[(i + 1) % poly.size()];
        if (a == b || !(twin[a] || twin[b])) continue;
        if (!packable) {
          on_border[a] = on_border[b] = 1;  // (a file of two billion points: every twin merged)
          continue;
        }
        const std::uint64_t lo = std::min(a, b), hi = std::max(a, b);
        edges.push_back(lo << 32 | hi << 1 | (a < b ? 1u : 0u));
      }
    std::sort(edges.begin(), edges.end());
    for (std::size_t i = 0; i < edges.size();) {
      std::size_t j = i;
      while (j < edges.size() && edges[j] >> 1 == edges[i] >> 1) ++j;
      const bool joined = j - i == 2 && (edges[i] & 1) != (edges[i + 1] & 1);
      if (!joined) on_border[edges[i] >> 32] = on_border[(edges[i] >> 1) & 0x7fffffffu] = 1;
      i = j;
    }
  }
  std::vector<std::size_t> rep(s.points.size());
  constexpr std::size_t none = static_cast<std::size_t>(-1);
  for (std::size_t k = 0, first = none; k < order.size(); ++k) {  // first: of the equal points, on a border
    const std::size_t i = order[k];
    rep[i] = i;
    if (k > 0 && !(s.points[order[k - 1]] == s.points[i])) first = none;
    if (!on_border[i]) continue;
    if (first == none) {
      first = i;
    } else {
      rep[i] = first;
      ++report.merged_points;
    }
  }
  // 2. Drop polygons with repeated corners or fewer than three, and repeated polygons (the
  //    same corners in any order; the first one is kept). In place: no allocation per polygon.
  std::vector<std::vector<std::size_t>>& polys = s.polygons;
  std::vector<std::size_t> source;  // index in the file of each kept polygon
  source.reserve(polys.size());
  std::vector<std::size_t> key;  // a polygon's corners, sorted
  auto sorted_corners = [&key](const std::vector<std::size_t>& poly) -> const std::vector<std::size_t>& {
    key.assign(poly.begin(), poly.end());
    std::sort(key.begin(), key.end());
    return key;
  };
  std::size_t kept = 0;
  for (std::size_t f = 0; f < polys.size(); ++f) {
    std::vector<std::size_t>& poly = polys[f];
    std::size_t n = 0;
    for (std::size_t v : poly) {
      const std::size_t r = rep[v];
      if (n == 0 || poly[n - 1] != r) poly[n++] = r;
    }
    while (n > 1 && poly[0] == poly[n - 1]) --n;
    poly.resize(n);
    bool distinct = n >= 3;
    if (distinct && n <= 8) {
      for (std::size_t i = 0; distinct && i < n; ++i)
        for (std::size_t j = i + 1; j < n; ++j)
          if (poly[i] == poly[j]) {
            distinct = false;
            break;
          }
    } else if (distinct) {
      const auto& k = sorted_corners(poly);
      distinct = std::adjacent_find(k.begin(), k.end()) == k.end();
    }
    if (!distinct) {
      ++report.removed_polygons;
      continue;
    }
    if (kept != f) polys[kept] = std::move(poly);
    source.push_back(f);
    ++kept;
  }
  polys.resize(kept);
  {
    // Repeats: polygons ordered by a hash of their sorted corners (then by position); only
    // those of one hash are compared corner by corner.
    std::vector<std::pair<std::uint64_t, std::size_t>> order_p(polys.size());
    for (std::size_t i = 0; i < polys.size(); ++i) {
      std::uint64_t h = 1469598103934665603ull;
      for (std::size_t v : sorted_corners(polys[i])) h = (h ^ v) * 1099511628211ull;
      order_p[i] = {h, i};
    }
    std::sort(order_p.begin(), order_p.end());
    std::vector<char> repeated(polys.size(), 0);
    std::vector<std::size_t> other;
    for (std::size_t k = 0; k < order_p.size();) {
      std::size_t j = k + 1;
      while (j < order_p.size() && order_p[j].first == order_p[k].first) ++j;
      for (std::size_t x = k + 1; x < j; ++x) {  // a run of one hash, in the polygons' order
        other = sorted_corners(polys[order_p[x].second]);
        for (std::size_t y = k; y < x; ++y)
          if (!repeated[order_p[y].second] && sorted_corners(polys[order_p[y].second]) == other) {
            repeated[order_p[x].second] = 1;
            break;
          }
      }
      k = j;
    }
    std::size_t w = 0;
    for (std::size_t i = 0; i < polys.size(); ++i) {
      if (repeated[i]) {
        ++report.removed_polygons;
        continue;
      }
      if (w != i) {  // (a self-move would empty the polygon)
        polys[w] = std::move(polys[i]);
        source[w] = source[i];
      }
      ++w;
    }
    polys.resize(w);
    source.resize(w);
  }
  std::vector<Rgb> colors;
  if (!s.colors.empty())
    for (std::size_t f : source) colors.push_back(s.colors[f]);
  // 3. Drop unused points, renumbering the rest in their original order.
  std::vector<std::size_t> new_index(s.points.size(), static_cast<std::size_t>(-1));
  for (const auto& poly : polys)
    for (std::size_t v : poly) new_index[v] = 0;
  std::vector<Point_3> points;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    if (new_index[i] == 0) {
      new_index[i] = points.size();
      points.push_back(s.points[i]);
    } else if (rep[i] == i) {
      ++report.removed_points;
    }
  }
  for (auto& poly : polys)
    for (std::size_t& v : poly) v = new_index[v];
  s.points = std::move(points);
  s.colors = std::move(colors);
}

/// An edge of a polygon, as its sorted end points, the polygon and the corner it starts at.
struct Soup_edge {
  std::size_t a, b;  // a < b
  std::size_t f, k;  // polygon f, from its corner k to corner k+1
  bool forward;      // the polygon runs from a to b
};

/// Every polygon edge, sorted by (a, b, f, k), so that the uses of one undirected edge are
/// adjacent. Bucketed by `a` (a counting sort), each bucket then sorted by (b, f, k): O(n log d)
/// for n edges and at most d at a point. Requires valid indices.
inline std::vector<Soup_edge> sorted_edges(const Soup& s) {
  std::vector<std::size_t> start(s.points.size() + 1, 0);
  for (const auto& p : s.polygons)
    for (std::size_t k = 0; k < p.size(); ++k) ++start[std::min(p[k], p[(k + 1) % p.size()]) + 1];
  for (std::size_t i = 1; i < start.size(); ++i) start[i] += start[i - 1];
  std::vector<Soup_edge> edges(start.back());
  std::vector<std::size_t> next(start.begin(), start.end() - 1);
  for (std::size_t f = 0; f < s.polygons.size(); ++f) {
    const auto& p = s.polygons[f];
    for (std::size_t k = 0; k < p.size(); ++k) {
      const std::size_t u = p[k], v = p[(k + 1) % p.size()];
      edges[next[std::min(u, v)]++] = {std::min(u, v), std::max(u, v), f, k, u < v};
    }
  }
  for (std::size_t a = 0; a + 1 < start.size(); ++a)
    if (start[a + 1] - start[a] > 1)
      std::sort(edges.begin() + static_cast<std::ptrdiff_t>(start[a]), edges.begin() + static_cast<std::ptrdiff_t>(start[a + 1]),
                [](const Soup_edge& x, const Soup_edge& y) {
                  return x.b != y.b ? x.b < y.b : (x.f != y.f ? x.f < y.f : x.k < y.k);
                });
  return edges;
}

/// Union-find with path halving.
struct Disjoint_sets {
  std::vector<std::size_t> parent;
  explicit Disjoint_sets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::size_t find(std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(std::size_t x, std::size_t y) { parent[find(x)] = find(y); }
};

/// True when the soup is already a consistently oriented manifold polygon mesh: each edge is
/// used once, or twice in opposite directions, and the polygons around each point form one
/// fan. O(n log n); much cheaper than CGAL's general check, which this mirrors.
inline bool is_oriented_manifold(const Soup& s, const std::vector<Soup_edge>& edges) {
  std::vector<std::size_t> offset(s.polygons.size() + 1, 0);
  for (std::size_t f = 0; f < s.polygons.size(); ++f) offset[f + 1] = offset[f] + s.polygons[f].size();
  Disjoint_sets corners(offset.back());  // corner (f, k) is offset[f] + k
  auto corner = [&](std::size_t f, std::size_t k) { return offset[f] + k % s.polygons[f].size(); };
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && edges[j].a == edges[i].a && edges[j].b == edges[i].b) ++j;
    if (j - i > 2) return false;  // non-manifold edge
    if (j - i == 2) {
      const Soup_edge &x = edges[i], &y = edges[i + 1];
      if (x.forward == y.forward) return false;               // inconsistent orientation
      corners.unite(corner(x.f, x.k), corner(y.f, y.k + 1));  // at x's start
      corners.unite(corner(x.f, x.k + 1), corner(y.f, y.k));  // at x's end
    }
    i = j;
  }
  std::vector<std::size_t> fan(s.points.size(), static_cast<std::size_t>(-1));
  for (std::size_t f = 0; f < s.polygons.size(); ++f)
    for (std::size_t k = 0; k < s.polygons[f].size(); ++k) {
      const std::size_t v = s.polygons[f][k], r = corners.find(corner(f, k));
      if (fan[v] == static_cast<std::size_t>(-1))
        fan[v] = r;
      else if (fan[v] != r)
        return false;  // two fans at one point
    }
  return true;
}

/// Reverses every closed component of a consistently oriented manifold soup whose signed
/// volume is negative, so that closed surfaces face outward. Open components are left as they
/// are (there is no inside to face away from). Toggles `flipped[f]` for each reversed polygon.
inline void orient_closed_components_outward(Soup& s, const std::vector<Soup_edge>& edges, std::vector<char>& flipped) {
  const std::size_t n = s.polygons.size();
  Disjoint_sets components(n);
  std::vector<char> open(n, 0);
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && edges[j].a == edges[i].a && edges[j].b == edges[i].b) {
      components.unite(edges[j].f, edges[i].f);
      ++j;
    }
    if (j - i < 2) open[edges[i].f] = 1;
    i = j;
  }
  std::vector<double> volume(n, 0.0);
  std::vector<char> component_open(n, 0);
  for (std::size_t f = 0; f < n; ++f) {
    const std::size_t r = components.find(f);
    if (open[f]) component_open[r] = 1;
    const auto& p = s.polygons[f];
    const auto& a = s.points[p[0]];
    for (std::size_t k = 1; k + 1 < p.size(); ++k) {
      const auto& b = s.points[p[k]];
      const auto& c = s.points[p[k + 1]];
      volume[r] += (a.x() * (b.y() * c.z() - b.z() * c.y()) - a.y() * (b.x() * c.z() - b.z() * c.x()) +
                    a.z() * (b.x() * c.y() - b.y() * c.x())) /
                   6.0;
    }
  }
  for (std::size_t f = 0; f < n; ++f) {
    const std::size_t r = components.find(f);
    if (!component_open[r] && volume[r] < 0) {
      std::reverse(s.polygons[f].begin(), s.polygons[f].end());
      flipped[f] ^= 1;
    }
  }
}

/// Records what CGAL's orient_polygon_soup reverses.
struct Orientation_tracker : CGAL::Polygon_mesh_processing::Default_orientation_visitor {
  std::vector<char>* flipped;
  void polygon_orientation_reversed(std::size_t f) { (*flipped)[f] ^= 1; }
};

/// Copies colours from a polygon to the triangles it is split into.
template <class Mesh, class ColorMap>
struct Color_tracking_visitor {
  ColorMap colors;
  std::size_t* split;
  Rgb current{};
  void before_subface_creations(typename Mesh::Face_index f) {
    current = get(colors, f);
    ++*split;
  }
  void after_subface_created(typename Mesh::Face_index f) { put(colors, f, current); }
  void after_subface_creations() {}
};

/// CGAL's triangulate_faces splits a polygon of five or more corners by a constrained Delaunay
/// triangulation of its outline projected on the plane of its normal; an outline that crosses
/// or touches itself there made it crash (found by fuzz_read_obj: a twisted pentagon). Such a
/// polygon, or one without a normal, is refused here first: Error(invalid_mesh). The
/// outline's simplicity is decided by CGAL's own sweep (is_simple_2, exact predicates) in the
/// same projection. O(n log n) per polygon of n corners.
template <class Mesh>
void check_polygons_can_be_split(const Mesh& mesh, const std::string& name) {
  namespace PMP = CGAL::Polygon_mesh_processing;
  using Traits = CGAL::Projection_traits_3<Kernel>;
  std::vector<Point_3> outline;
  for (auto f : faces(mesh)) {
    const std::size_t n = CGAL::halfedges_around_face(halfedge(f, mesh), mesh).size();
    if (n < 5) continue;  // triangles stay, quads are cut along a diagonal: no projection
    const Kernel::Vector_3 normal = PMP::compute_face_normal(f, mesh);
    const bool flat = normal == Kernel::Vector_3(0, 0, 0);
    outline.clear();
    for (auto v : CGAL::vertices_around_face(halfedge(f, mesh), mesh)) outline.push_back(mesh.point(v));
    if (flat || !CGAL::is_simple_2(outline.begin(), outline.end(), Traits(normal)))
      throw Error(ErrorCategory::invalid_mesh,
                  name + ": a polygon of " + std::to_string(n) + " corners cannot be split into triangles: " +
                      (flat ? "its corners' normal is zero (no area, or folded onto itself)"
                            : "its outline crosses itself"),
                  "repair or triangulate the file in a mesh editor");
  }
}

}  // namespace internal

namespace internal {

/// The stream's size in bytes (it is left at its start), or 0 when it cannot seek.
inline std::uintmax_t stream_size(std::istream& is) {
  is.clear();
  is.seekg(0, std::ios::end);
  const std::streamoff end = is.tellg();
  is.seekg(0);
  return is && end > 0 ? static_cast<std::uintmax_t>(end) : 0;
}

/// Lower-case format name without a dot: "OFF", ".off" and "off" are "off".
inline std::string format_name(std::string format) {
  if (!format.empty() && format[0] == '.') format.erase(0, 1);
  for (char& c : format) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return format;
}

/// A read-only, seekable stream buffer over bytes someone else owns.
class MemoryBuffer : public std::streambuf {
 public:
  MemoryBuffer(const char* data, std::size_t size) {
    char* p = const_cast<char*>(data);  // never written through: no put area
    setg(p, p, p + size);
  }

 protected:
  pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode which) override {
    if (!(which & std::ios_base::in)) return pos_type(off_type(-1));
    const off_type base = dir == std::ios_base::beg ? 0 : dir == std::ios_base::cur ? gptr() - eback() : egptr() - eback();
    const off_type to = base + off;
    if (to < 0 || to > egptr() - eback()) return pos_type(off_type(-1));
    setg(eback(), eback() + to, egptr());
    return pos_type(to);
  }
  pos_type seekpos(pos_type pos, std::ios_base::openmode which) override {
    return seekoff(off_type(pos), std::ios_base::beg, which);
  }
};

template <class FaceGraph>
ReadReport read_mesh_stream(std::istream& is, std::uintmax_t size, const std::string& format, const std::string& name,
                            FaceGraph& mesh, const ReadOptions& options) {
  namespace PMP = CGAL::Polygon_mesh_processing;
  clear(mesh);
  ReadReport report;
  report.format = format;
  internal::Soup s = internal::read_soup(is, size, report.format, name);
  report.file_points = s.points.size();
  report.file_polygons = s.polygons.size();
  internal::check_soup(s, name);
  if (options.repair) internal::repair_soup(s, report);
  if (s.polygons.empty())
    throw Error(ErrorCategory::invalid_mesh, name + ": no face is left after removing degenerate ones",
                "the file holds no surface");

  if (options.orient) {
    // CGAL's orienter only where needed: most files are clean polygon meshes already.
    std::vector<char> flipped(s.polygons.size(), 0);
    std::vector<internal::Soup_edge> edges = internal::sorted_edges(s);
    if (!internal::is_oriented_manifold(s, edges)) {
      const std::size_t n_before = s.points.size();
      internal::Orientation_tracker tracker;
      tracker.flipped = &flipped;
      PMP::orient_polygon_soup(s.points, s.polygons, CGAL::parameters::visitor(tracker));
      report.split_points = s.points.size() - n_before;
      edges = internal::sorted_edges(s);
    }
    internal::orient_closed_components_outward(s, edges, flipped);
    report.reversed_polygons = static_cast<std::size_t>(std::count(flipped.begin(), flipped.end(), 1));
  } else if (!internal::is_oriented_manifold(s, internal::sorted_edges(s))) {
    throw Error(ErrorCategory::invalid_mesh, name + ": its polygons do not form a consistently oriented manifold mesh",
                "read it with orientation repair on (the default)");
  }

  SurfaceMesh sm;
  PMP::polygon_soup_to_polygon_mesh(s.points, s.polygons, sm);
  if (sm.number_of_faces() != s.polygons.size())
    throw Error(ErrorCategory::internal, name + ": building the mesh lost faces", "please report this file");
  const bool has_colors = !s.colors.empty();
  auto cmap = sm.add_property_map<SurfaceMesh::Face_index, Rgb>("f:graft_color", Rgb{}).first;
  if (has_colors) {
    std::size_t i = 0;
    for (auto f : faces(sm)) put(cmap, f, s.colors[i++]);
  }
  if (options.triangulate && !CGAL::is_triangle_mesh(sm)) {
    internal::check_polygons_can_be_split(sm, name);
    internal::Color_tracking_visitor<SurfaceMesh, decltype(cmap)> visitor{cmap, &report.triangulated_polygons};
    if (!PMP::triangulate_faces(sm, CGAL::parameters::visitor(visitor)))
      throw Error(ErrorCategory::invalid_mesh, name + ": some polygons could not be split into triangles",
                  "they may be degenerate or far from planar; triangulate the file in a mesh editor");
  }
  if (!CGAL::is_valid_polygon_mesh(sm))
    throw Error(ErrorCategory::internal, name + ": the mesh built from the file is not valid",
                "please report this file");

  if constexpr (std::is_same_v<FaceGraph, SurfaceMesh>) {
    if (has_colors)
      for (auto f : faces(sm)) report.face_colors.push_back(get(cmap, f));
    sm.remove_property_map(cmap);
    mesh = std::move(sm);
  } else {
    // Through a soup again rather than copy_face_graph, which would renumber the vertices:
    // vertex i and face j of `mesh` are vertex i and face j of the Surface_mesh.
    std::vector<Point_3> points;
    std::vector<std::vector<std::size_t>> polygons;
    points.reserve(sm.number_of_vertices());
    for (auto v : vertices(sm)) points.push_back(sm.point(v));
    for (auto f : faces(sm)) {
      std::vector<std::size_t> poly;
      for (auto v : CGAL::vertices_around_face(halfedge(f, sm), sm)) poly.push_back(v.idx());
      polygons.push_back(std::move(poly));
      if (has_colors) report.face_colors.push_back(get(cmap, f));
    }
    PMP::polygon_soup_to_polygon_mesh(points, polygons, mesh);
    if (static_cast<std::size_t>(std::distance(faces(mesh).begin(), faces(mesh).end())) != polygons.size())
      throw Error(ErrorCategory::internal, name + ": copying the mesh lost faces", "please report this file");
  }
  return report;
}

}  // namespace internal

template <class FaceGraph>
ReadReport read_mesh(const std::filesystem::path& path, FaceGraph& mesh, const ReadOptions& options) {
  namespace fs = std::filesystem;
  clear(mesh);
  const std::string name = "'" + path.string() + "'";
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(ErrorCategory::io, name + ": no such file", "check the path");
  if (fs::is_directory(path, ec))
    throw Error(ErrorCategory::io, name + " is a folder, not a mesh file", "give the path of a mesh file");
  const auto size = fs::file_size(path, ec);
  std::ifstream is(path, std::ios::in | std::ios::binary);
  if (!is) throw Error(ErrorCategory::io, name + ": cannot open the file", "check its permissions");
  return internal::read_mesh_stream(is, ec ? 0 : size, internal::lower_extension(path), name, mesh, options);
}

template <class FaceGraph>
ReadReport read_mesh(std::istream& in, const std::string& format, FaceGraph& mesh, const ReadOptions& options,
                     const std::string& name) {
  clear(mesh);
  return internal::read_mesh_stream(in, internal::stream_size(in), internal::format_name(format), name, mesh, options);
}

template <class FaceGraph>
ReadReport read_mesh_from_memory(std::string_view bytes, const std::string& format, FaceGraph& mesh,
                                 const ReadOptions& options, const std::string& name) {
  internal::MemoryBuffer buffer(bytes.data(), bytes.size());
  std::istream is(&buffer);
  return internal::read_mesh_stream(is, bytes.size(), internal::format_name(format), name, mesh, options);
}

}  // namespace graft
