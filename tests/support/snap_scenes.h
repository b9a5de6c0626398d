// SPDX-License-Identifier: GPL-3.0-or-later
// Scenes for the snapping tests and benchmarks: parts cut from sample meshes by planes, and
// the puppet pair of SnapPaste's Table 1 (a hand with a camel's head and neck on its wrist).
#pragma once

#include <graft/core/transform.h>
#include <graft/core/types.h>
#include <graft/io/read_mesh.h>

#include <CGAL/Polygon_mesh_processing/bbox.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/subdivision_method_3.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace graft::scenes {

// The faces of `m` whose centroid satisfies keep(c), as a new mesh.
template <class Keep>
SurfaceMesh faces_where(const SurfaceMesh& m, Keep keep) {
  std::vector<Point_3> pts;
  std::vector<std::array<std::size_t, 3>> tris;
  std::vector<std::size_t> number(m.number_of_vertices(), SIZE_MAX);
  for (auto f : m.faces()) {
    std::array<SurfaceMesh::Vertex_index, 3> v;
    int k = 0;
    for (auto x : CGAL::vertices_around_face(m.halfedge(f), m)) v[k++] = x;
    const Point_3 c = CGAL::centroid(m.point(v[0]), m.point(v[1]), m.point(v[2]));
    if (!keep(c)) continue;
    std::array<std::size_t, 3> t;
    for (int i = 0; i < 3; ++i) {
      if (number[v[i].idx()] == SIZE_MAX) number[v[i].idx()] = pts.size(), pts.push_back(m.point(v[i]));
      t[i] = number[v[i].idx()];
    }
    tris.push_back(t);
  }
  SurfaceMesh out;
  CGAL::Polygon_mesh_processing::polygon_soup_to_polygon_mesh(pts, tris, out);
  return out;
}

inline void move(SurfaceMesh& m, const Transform& t) {
  for (auto v : m.vertices()) {
    const auto p = t.apply({m.point(v).x(), m.point(v).y(), m.point(v).z()});
    m.point(v) = Point_3(p[0], p[1], p[2]);
  }
}

// A sample mesh after `loops` Loop subdivisions.
inline SurfaceMesh refined(const std::string& dir, const std::string& name, int loops) {
  SurfaceMesh m;
  read_mesh(dir + "/" + name, m);
  if (loops > 0) CGAL::Subdivision_method_3::Loop_subdivision(m, CGAL::parameters::number_of_iterations(loops));
  return m;
}

// A part's open end: the centroid of its border vertices, their mean distance from it, and the
// direction from the part's centroid to it.
struct OpenEnd {
  Eigen::Vector3d centre, out;
  double radius = 0;
};
inline OpenEnd open_end(const SurfaceMesh& m) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero(), all = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> border;
  for (auto v : m.vertices()) {
    const Eigen::Vector3d p(m.point(v).x(), m.point(v).y(), m.point(v).z());
    all += p;
    if (m.is_border(v)) border.push_back(p), c += p;
  }
  OpenEnd e;
  e.centre = c / static_cast<double>(border.size());
  for (const auto& p : border) e.radius += (p - e.centre).norm();
  e.radius /= static_cast<double>(border.size());
  // The loop's plane normal (least spread of its vertices), turned away from the part.
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : border) cov += (p - e.centre) * (p - e.centre).transpose();
  const Eigen::Vector3d n = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
  const Eigen::Vector3d away = e.centre - all / static_cast<double>(m.number_of_vertices());
  e.out = n.dot(away) >= 0 ? n : Eigen::Vector3d(-n);
  return e;
}

// The puppet: hand.off without its wrist, and camel.off's head and neck, scaled to the wrist,
// turned to face it and pushed into it by 0.3 of the wrist's radius (the loose overlap a user's
// drag gives), after `hand_loops` and `camel_loops` Loop subdivisions.
struct Puppet {
  SurfaceMesh hand, head;
};
inline Puppet puppet(const std::string& dir, int hand_loops, int camel_loops) {
  Puppet p;
  const SurfaceMesh hand = refined(dir, "hand.off", hand_loops), camel = refined(dir, "camel.off", camel_loops);
  p.hand = faces_where(hand, [](const Point_3& c) { return c.z() > -0.2; });
  p.head = faces_where(camel, [](const Point_3& c) { return c.y() > 0.1 && c.z() > 0.2; });  // across the neck
  const OpenEnd h = open_end(p.hand), c = open_end(p.head);
  const double s = h.radius / c.radius;
  const Eigen::Matrix3d R = Eigen::Quaterniond::FromTwoVectors(c.out, -h.out).toRotationMatrix();
  const Eigen::Vector3d target = h.centre - 0.3 * h.radius * h.out;  // the neck's end, inside the wrist
  const Eigen::Vector3d t = target - s * R * c.centre;
  Transform::Matrix mat;
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) mat[4 * r + k] = s * R(r, k);
    mat[4 * r + 3] = t[r];
  }
  move(p.head, Transform::from_matrix(mat));
  return p;
}

// `m` with every face whose corners are all farther than `radius` from `centre` split into
// four at its edges' midpoints, `rounds` times; a face beside split edges is cut into a fan
// from the first midpoint on its border, so the mesh stays closed where it was. Faces with
// no corner that far keep their vertices and edges (the surface near `centre` is the same,
// the rest is denser).
inline SurfaceMesh refined_beyond(const SurfaceMesh& m, const Eigen::Vector3d& centre, double radius, int rounds) {
  std::vector<Point_3> pts(m.points().begin(), m.points().end());
  std::vector<std::array<std::size_t, 3>> tris;
  for (auto f : m.faces()) {
    std::array<std::size_t, 3> t;
    int k = 0;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) t[k++] = v.idx();
    tris.push_back(t);
  }
  auto far = [&](std::size_t v) {
    return (Eigen::Vector3d(pts[v].x(), pts[v].y(), pts[v].z()) - centre).norm() > radius;
  };
  for (int round = 0; round < rounds; ++round) {
    std::vector<char> split(tris.size(), 0);
    std::map<std::pair<std::size_t, std::size_t>, std::size_t> mid;
    auto key = [](std::size_t a, std::size_t b) { return std::make_pair(std::min(a, b), std::max(a, b)); };
    for (std::size_t t = 0; t < tris.size(); ++t) split[t] = far(tris[t][0]) && far(tris[t][1]) && far(tris[t][2]);
    for (bool changed = true; changed;) {  // a face with three split edges is split too
      changed = false;
      for (std::size_t t = 0; t < tris.size(); ++t)
        if (split[t])
          for (int k = 0; k < 3; ++k) mid.emplace(key(tris[t][k], tris[t][(k + 1) % 3]), 0);
      for (std::size_t t = 0; t < tris.size(); ++t) {
        if (split[t]) continue;
        int n = 0;
        for (int k = 0; k < 3; ++k) n += mid.count(key(tris[t][k], tris[t][(k + 1) % 3])) > 0;
        if (n == 3) split[t] = 1, changed = true;
      }
    }
    for (auto& [e, id] : mid) id = pts.size(), pts.push_back(CGAL::midpoint(pts[e.first], pts[e.second]));
    std::vector<std::array<std::size_t, 3>> next;
    for (std::size_t t = 0; t < tris.size(); ++t) {
      const auto& v = tris[t];
      std::vector<std::size_t> poly;  // corners and midpoints, in the face's order
      int first_mid = -1;
      for (int k = 0; k < 3; ++k) {
        poly.push_back(v[k]);
        const auto it = mid.find(key(v[k], v[(k + 1) % 3]));
        if (it == mid.end()) continue;
        if (first_mid < 0) first_mid = static_cast<int>(poly.size());
        poly.push_back(it->second);
      }
      if (split[t]) {
        const std::size_t ab = poly[1], bc = poly[3], ca = poly[5];
        next.push_back({v[0], ab, ca});
        next.push_back({ab, v[1], bc});
        next.push_back({ca, bc, v[2]});
        next.push_back({ab, bc, ca});
      } else if (first_mid < 0) {
        next.push_back(v);
      } else {
        const std::size_t n = poly.size(), s = static_cast<std::size_t>(first_mid);
        for (std::size_t i = 1; i + 1 < n; ++i) next.push_back({poly[s], poly[(s + i) % n], poly[(s + i + 1) % n]});
      }
    }
    tris.swap(next);
  }
  SurfaceMesh out;
  CGAL::Polygon_mesh_processing::polygon_soup_to_polygon_mesh(pts, tris, out);
  return out;
}

// puppet(dir, hand_loops, camel_loops) with each part's faces farther than `radius` loop radii
// from its open end refined `rounds` times: the snapping regions are the same. The parts'
// vertices keep their numbers (the new ones come after them).
inline Puppet puppet_refined_beyond(const std::string& dir, int hand_loops, int camel_loops, double radius,
                                    int rounds) {
  Puppet p = puppet(dir, hand_loops, camel_loops);
  for (SurfaceMesh* m : {&p.hand, &p.head}) {
    const OpenEnd e = open_end(*m);
    *m = refined_beyond(*m, e.centre, radius * e.radius, rounds);
  }
  return p;
}

}  // namespace graft::scenes
