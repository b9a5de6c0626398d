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

}  // namespace graft::scenes
