// SPDX-License-Identifier: GPL-3.0-or-later
// The harness's own checks of a written mesh: read as a polygon soup (no repair), counted by
// hand (edges, pieces, border loops), CGAL's soup test for manifoldness and PMP's
// self-intersection test, AABB-tree distances.
#include "quality.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <stdexcept>
#include <unordered_map>

namespace graft::quality {
namespace PMP = CGAL::Polygon_mesh_processing;

namespace {

struct UnionFind {
  std::vector<std::size_t> p;
  explicit UnionFind(std::size_t n) : p(n) { std::iota(p.begin(), p.end(), std::size_t(0)); }
  std::size_t find(std::size_t x) {
    while (p[x] != x) x = p[x] = p[p[x]];
    return x;
  }
  void join(std::size_t a, std::size_t b) { p[find(a)] = find(b); }
};

double dist(const Vec3& a, const Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

}  // namespace

Soup read_soup(const fs::path& path) {
  std::vector<Point_3> pts;
  std::vector<std::vector<std::size_t>> polys;
  if (!fs::exists(path) || !CGAL::IO::read_polygon_soup(path.string(), pts, polys))
    throw std::runtime_error("cannot read " + path.string());
  Soup s;
  s.points.reserve(pts.size());
  for (const auto& p : pts) s.points.push_back({p.x(), p.y(), p.z()});
  s.faces = std::move(polys);
  for (const auto& f : s.faces)
    for (auto v : f)
      if (v >= s.points.size()) throw std::runtime_error("bad index in " + path.string());
  return s;
}

Soup soup_of(const SurfaceMesh& mesh) {
  Soup s;
  std::vector<std::size_t> index(mesh.number_of_vertices() + mesh.number_of_removed_vertices(), 0);
  for (auto v : mesh.vertices()) {
    index[v] = s.points.size();
    const auto& p = mesh.point(v);
    s.points.push_back({p.x(), p.y(), p.z()});
  }
  for (auto f : mesh.faces()) {
    std::vector<std::size_t> poly;
    for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) poly.push_back(index[v]);
    s.faces.push_back(std::move(poly));
  }
  return s;
}

Shape measure(const Soup& soup, bool self_intersections) {
  Shape r;
  r.read = true;
  r.faces = soup.faces.size();
  r.triangles = std::all_of(soup.faces.begin(), soup.faces.end(), [](const auto& f) { return f.size() == 3; });
  if (soup.faces.empty()) return r;

  // Undirected edges and how many faces use each.
  std::unordered_map<std::uint64_t, std::uint32_t> edges;
  edges.reserve(soup.faces.size() * 3);
  auto key = [](std::size_t a, std::size_t b) {
    if (a > b) std::swap(a, b);
    return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint64_t>(b);
  };
  UnionFind pieces(soup.points.size());
  std::vector<char> used(soup.points.size(), 0);
  for (const auto& f : soup.faces)
    for (std::size_t i = 0; i < f.size(); ++i) {
      ++edges[key(f[i], f[(i + 1) % f.size()])];
      pieces.join(f[i], f[(i + 1) % f.size()]);
      used[f[i]] = 1;
    }
  UnionFind loops(soup.points.size());
  std::vector<char> on_border(soup.points.size(), 0);
  for (const auto& [k, n] : edges) {
    if (n > 2) ++r.nonmanifold_edges;
    if (n != 1) continue;
    ++r.border_edges;
    const std::size_t a = k >> 32, b = k & 0xffffffffu;
    loops.join(a, b);
    on_border[a] = on_border[b] = 1;
    r.border_length += dist(soup.points[a], soup.points[b]);
    r.border_segments.emplace_back(std::min(soup.points[a], soup.points[b]), std::max(soup.points[a], soup.points[b]));
  }
  std::vector<char> root(soup.points.size(), 0);
  for (std::size_t v = 0; v < soup.points.size(); ++v) {
    if (!used[v]) continue;
    if (!root[pieces.find(v)]) root[pieces.find(v)] = 1, ++r.pieces;
  }
  std::fill(root.begin(), root.end(), 0);
  for (std::size_t v = 0; v < soup.points.size(); ++v) {
    if (!on_border[v]) continue;
    r.border_points.push_back(soup.points[v]);
    if (!root[loops.find(v)]) root[loops.find(v)] = 1, ++r.border_loops;
  }
  std::vector<Vec3> pts;
  for (std::size_t v = 0; v < soup.points.size(); ++v)
    if (used[v]) pts.push_back(soup.points[v]);
  r.box = box_of(pts);
  r.diagonal = diagonal_of(r.box);
  r.manifold = r.triangles && PMP::is_polygon_soup_a_polygon_mesh(soup.faces);
  r.closed = r.manifold && r.border_edges == 0;

  if (self_intersections && r.triangles) {
    // A mesh of the soup: as it is when it is one, else oriented with pinched points split
    // (the split copies of a point then meet at it, which the test counts: such outputs fail
    // on manifoldness anyway).
    std::vector<Point_3> points;
    points.reserve(soup.points.size());
    for (const auto& p : soup.points) points.emplace_back(p[0], p[1], p[2]);
    std::vector<std::vector<std::size_t>> faces = soup.faces;
    if (!r.manifold) PMP::orient_polygon_soup(points, faces);
    SurfaceMesh m;
    PMP::polygon_soup_to_polygon_mesh(points, faces, m);
    if (m.number_of_faces() == faces.size()) {
      std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> pairs;
      PMP::self_intersections<CGAL::Parallel_if_available_tag>(CGAL::faces(m), m, std::back_inserter(pairs));
      for (const auto& [f, g] : pairs) {
        std::size_t a = static_cast<std::size_t>(f), b = static_cast<std::size_t>(g);
        if (a > b) std::swap(a, b);
        r.crossing_pairs.emplace_back(a, b);
      }
      std::sort(r.crossing_pairs.begin(), r.crossing_pairs.end());
      r.crossings_known = true;
    }
  }
  return r;
}

namespace {

// A face's shape, up to rigid motion: its sorted edge lengths, quantized.
std::array<long long, 3> congruence_key(const Soup& s, std::size_t f, double unit) {
  const auto& p = s.faces[f];
  std::array<long long, 3> k{};
  for (int i = 0; i < 3; ++i) k[i] = std::llround(dist(s.points[p[i]], s.points[p[(i + 1) % 3]]) / unit);
  std::sort(k.begin(), k.end());
  return k;
}

Vec3 centroid(const Soup& s, std::size_t f) {
  Vec3 c{0, 0, 0};
  for (auto v : s.faces[f])
    for (int k = 0; k < 3; ++k) c[k] += s.points[v][k] / static_cast<double>(s.faces[f].size());
  return c;
}

}  // namespace

std::size_t new_crossings(const Soup& out, const Shape& out_shape,
                          const std::vector<std::pair<const Soup*, const Shape*>>& inputs, double diagonal) {
  const double unit = 1e-7 * diagonal;
  struct Known {
    std::array<long long, 3> g;
    double gap;
  };
  std::multimap<std::array<long long, 3>, Known> known;
  for (const auto& [soup, shape] : inputs)
    for (const auto& [a, b] : shape->crossing_pairs) {
      const auto ka = congruence_key(*soup, a, unit), kb = congruence_key(*soup, b, unit);
      const double gap = dist(centroid(*soup, a), centroid(*soup, b));
      known.insert({ka, {kb, gap}});
      known.insert({kb, {ka, gap}});
    }
  std::size_t fresh = 0;
  for (const auto& [a, b] : out_shape.crossing_pairs) {
    const auto ka = congruence_key(out, a, unit), kb = congruence_key(out, b, unit);
    const double gap = dist(centroid(out, a), centroid(out, b));
    bool old = false;
    for (auto [it, end] = known.equal_range(ka); it != end && !old; ++it)
      old = it->second.g == kb && std::abs(it->second.gap - gap) <= 1e-6 * diagonal;
    if (!old) ++fresh;
  }
  return fresh;
}

NewBorder new_border(const Shape& part, const Shape& input) {
  std::set<std::pair<Vec3, Vec3>> old(input.border_segments.begin(), input.border_segments.end());
  std::map<Vec3, std::size_t> index;
  std::vector<std::pair<std::size_t, std::size_t>> edges;
  double length = 0;
  for (const auto& [a, b] : part.border_segments) {
    if (old.count({a, b})) continue;
    const std::size_t ia = index.emplace(a, index.size()).first->second;
    const std::size_t ib = index.emplace(b, index.size()).first->second;
    edges.emplace_back(ia, ib);
    length += dist(a, b);
  }
  UnionFind uf(index.size());
  for (const auto& [a, b] : edges) uf.join(a, b);
  NewBorder r;
  r.length = length;
  for (std::size_t v = 0; v < index.size(); ++v) r.loops += uf.find(v) == v;
  for (const auto& [p, i] : index) r.points.push_back(p);
  return r;
}

std::vector<std::size_t> crossing_faces(const Shape& shape) {
  std::vector<std::size_t> f;
  for (const auto& [a, b] : shape.crossing_pairs) f.push_back(a), f.push_back(b);
  std::sort(f.begin(), f.end());
  f.erase(std::unique(f.begin(), f.end()), f.end());
  return f;
}

// ---------------------------------------------------------------------------------------------
struct Distance::Impl {
  using Triangle = Kernel::Triangle_3;
  using Iterator = std::vector<Triangle>::const_iterator;
  using Primitive = CGAL::AABB_triangle_primitive<Kernel, Iterator>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
  std::vector<Triangle> triangles;
  Tree tree;
};

Distance::Distance(const Soup& soup) : impl_(std::make_unique<Impl>()) {
  auto P = [&](std::size_t v) { return Point_3(soup.points[v][0], soup.points[v][1], soup.points[v][2]); };
  for (const auto& f : soup.faces)
    for (std::size_t i = 1; i + 1 < f.size(); ++i) {
      Impl::Triangle t(P(f[0]), P(f[i]), P(f[i + 1]));
      if (!t.is_degenerate()) impl_->triangles.push_back(t);
    }
  if (!impl_->triangles.empty()) {
    impl_->tree.insert(impl_->triangles.cbegin(), impl_->triangles.cend());
    impl_->tree.accelerate_distance_queries();
  }
}
Distance::~Distance() = default;
bool Distance::empty() const { return impl_->triangles.empty(); }
double Distance::operator()(const Vec3& p) const {
  if (impl_->triangles.empty()) return std::numeric_limits<double>::infinity();
  return std::sqrt(impl_->tree.squared_distance(Point_3(p[0], p[1], p[2])));
}

std::vector<Vec3> samples(const Soup& soup) {
  std::vector<char> used(soup.points.size(), 0);
  std::vector<Vec3> s;
  for (std::size_t f = 0; f < soup.faces.size(); ++f) {
    for (auto v : soup.faces[f]) used[v] = 1;
    s.push_back(centroid(soup, f));
  }
  for (std::size_t v = 0; v < soup.points.size(); ++v)
    if (used[v]) s.push_back(soup.points[v]);
  return s;
}

bool inside(const Box& b, const Vec3& p) {
  for (int k = 0; k < 3; ++k)
    if (p[k] < b[k] || p[k] > b[k + 3]) return false;
  return true;
}

double one_sided(const std::vector<Vec3>& from, const Distance& to, const Box* box) {
  double worst = 0;
  for (const auto& p : from)
    if (!box || inside(*box, p)) worst = std::max(worst, to(p));
  return worst;
}

}  // namespace graft::quality
