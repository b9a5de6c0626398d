// SPDX-License-Identifier: GPL-3.0-or-later
// Scenes for the applications' tests and benchmarks: a model database of sample meshes with a
// re-meshed, perturbed copy of the model to repair, holes and dents cut into a model, and a
// generated capsule to bend.
#pragma once

#include <graft/core/types.h>
#include <graft/io/read_mesh.h>

#include <CGAL/Polygon_mesh_processing/bbox.h>
#include <CGAL/Polygon_mesh_processing/compute_normal.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/manifoldness.h>

#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace graft::scenes {

inline std::array<double, 6> box_of(const SurfaceMesh& m) {
  const auto b = CGAL::Polygon_mesh_processing::bbox(m);
  return {b.xmin(), b.ymin(), b.zmin(), b.xmax(), b.ymax(), b.zmax()};
}

inline double diagonal(const std::array<double, 6>& b) {
  return std::sqrt((b[3] - b[0]) * (b[3] - b[0]) + (b[4] - b[1]) * (b[4] - b[1]) + (b[5] - b[2]) * (b[5] - b[2]));
}

// `m` moved and scaled so that its bounding box has the centre and diagonal of `like`.
inline SurfaceMesh normalized_like(SurfaceMesh m, const std::array<double, 6>& like) {
  const auto b = box_of(m);
  const double s = diagonal(like) / diagonal(b);
  for (auto v : m.vertices()) {
    const auto p = m.point(v);
    std::array<double, 3> q{};
    for (int k = 0; k < 3; ++k) q[k] = 0.5 * (like[k] + like[k + 3]) + s * (p[k] - 0.5 * (b[k] + b[k + 3]));
    m.point(v) = Point_3(q[0], q[1], q[2]);
  }
  return m;
}

// Another mesh of the same shape: re-meshed isotropically (other vertices), then every vertex
// moved by uniform noise of `noise` (model units) per axis, seeded.
inline SurfaceMesh remeshed_copy(SurfaceMesh m, double edge, double noise, unsigned seed) {
  namespace PMP = CGAL::Polygon_mesh_processing;
  PMP::isotropic_remeshing(faces(m), edge, m, CGAL::parameters::number_of_iterations(3));
  m.collect_garbage();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-noise, noise);
  for (auto v : m.vertices()) {
    const auto p = m.point(v);
    m.point(v) = Point_3(p.x() + u(rng), p.y() + u(rng), p.z() + u(rng));
  }
  return m;
}

inline double mean_edge(const SurfaceMesh& m) {
  double s = 0;
  for (auto e : m.edges())
    s += std::sqrt(CGAL::squared_distance(m.point(m.source(m.halfedge(e))), m.point(m.target(m.halfedge(e)))));
  return s / static_cast<double>(m.number_of_edges());
}

// A box of half side `half` around the vertex of `m` nearest to `point` (a place on the surface).
inline std::array<double, 6> box_near(const SurfaceMesh& m, const std::array<double, 3>& point, double half) {
  double best = 1e300;
  std::array<double, 3> c{};
  for (auto v : m.vertices()) {
    const auto p = m.point(v);
    const double d = CGAL::squared_distance(p, Point_3(point[0], point[1], point[2]));
    if (d < best) best = d, c = {p.x(), p.y(), p.z()};
  }
  return {c[0] - half, c[1] - half, c[2] - half, c[0] + half, c[1] + half, c[2] + half};
}

// `m` without the faces whose centroid lies in the box shrunk by `shrink` about its centre.
inline SurfaceMesh with_hole(SurfaceMesh m, const std::array<double, 6>& box, double shrink) {
  std::array<double, 6> inner{};
  for (int k = 0; k < 3; ++k) {
    const double c = 0.5 * (box[k] + box[k + 3]), h = 0.5 * shrink * (box[k + 3] - box[k]);
    inner[k] = c - h, inner[k + 3] = c + h;
  }
  std::vector<SurfaceMesh::Face_index> gone;
  for (auto f : m.faces()) {
    std::array<double, 3> c{0, 0, 0};
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m))
      for (int k = 0; k < 3; ++k) c[k] += m.point(v)[k] / 3.0;
    bool in = true;
    for (int k = 0; k < 3; ++k) in = in && c[k] >= inner[k] && c[k] <= inner[k + 3];
    if (in) gone.push_back(f);
  }
  for (auto f : gone) CGAL::Euler::remove_face(m.halfedge(f), m);
  CGAL::Polygon_mesh_processing::duplicate_non_manifold_vertices(m);  // pinches the holes made
  m.collect_garbage();
  return m;
}

// `m` dented: vertices within `radius` of `centre` pushed inwards (against their normals) by
// depth * (1 - (d / radius)^2)^2, plus uniform noise of `rough` per axis there.
inline SurfaceMesh dented(SurfaceMesh m, const std::array<double, 3>& centre, double radius, double depth, double rough,
                          unsigned seed) {
  namespace PMP = CGAL::Polygon_mesh_processing;
  auto normals = m.add_property_map<SurfaceMesh::Vertex_index, Kernel::Vector_3>("v:dent_normal").first;
  PMP::compute_vertex_normals(m, normals);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-rough, rough);
  for (auto v : m.vertices()) {
    const auto p = m.point(v);
    const double d = std::sqrt(CGAL::squared_distance(p, Point_3(centre[0], centre[1], centre[2])));
    if (d >= radius) continue;
    const double t = 1 - (d / radius) * (d / radius), a = depth * t * t;
    const auto n = normals[v];
    m.point(v) = Point_3(p.x() - a * n.x() + u(rng), p.y() - a * n.y() + u(rng), p.z() - a * n.z() + u(rng));
  }
  m.remove_property_map(normals);
  return m;
}

// `m` dented in the box: at its vertex nearest the box's centre, within 0.4 of half the box's
// x side, 2.5% of m's diagonal deep, roughened by 0.2% of it (dented(), seed 3).
inline SurfaceMesh dented_in_box(const SurfaceMesh& m, const std::array<double, 6>& box) {
  const Point_3 centre(0.5 * (box[0] + box[3]), 0.5 * (box[1] + box[4]), 0.5 * (box[2] + box[5]));
  Point_3 at = m.point(*m.vertices().begin());
  for (auto v : m.vertices())
    if (CGAL::squared_distance(m.point(v), centre) < CGAL::squared_distance(at, centre)) at = m.point(v);
  const double diag = diagonal(box_of(m)), half = 0.5 * (box[3] - box[0]);
  return dented(m, {at.x(), at.y(), at.z()}, 0.4 * half, 0.025 * diag, 0.002 * diag, 3);
}

// A closed capsule along x: a cylinder of `radius` from -half_length to half_length with
// hemispherical ends, `rings` rings per end cap, `segments` around.
inline SurfaceMesh capsule(double radius, double half_length, int rings = 8, int cylinder_rings = 24,
                           int segments = 32) {
  std::vector<std::array<double, 2>> profile;  // (x, r) from the left pole (excluded) to the right one
  const double pi = 3.14159265358979323846;
  for (int i = 1; i <= rings; ++i) {
    const double a = 0.5 * pi * i / rings;
    profile.push_back({-half_length - radius * std::cos(a), radius * std::sin(a)});
  }
  for (int i = 1; i < cylinder_rings; ++i)
    profile.push_back({-half_length + 2 * half_length * i / cylinder_rings, radius});
  for (int i = 0; i < rings; ++i) {
    const double a = 0.5 * pi * i / rings;
    profile.push_back({half_length + radius * std::sin(a), radius * std::cos(a)});
  }
  SurfaceMesh m;
  const auto left = m.add_vertex(Point_3(-half_length - radius, 0, 0));
  std::vector<std::vector<SurfaceMesh::Vertex_index>> ring(profile.size());
  for (std::size_t i = 0; i < profile.size(); ++i)
    for (int s = 0; s < segments; ++s) {
      const double t = 2 * pi * s / segments;
      ring[i].push_back(m.add_vertex(Point_3(profile[i][0], profile[i][1] * std::cos(t), profile[i][1] * std::sin(t))));
    }
  const auto right = m.add_vertex(Point_3(half_length + radius, 0, 0));
  for (int s = 0; s < segments; ++s) {
    const int n = (s + 1) % segments;
    m.add_face(left, ring[0][n], ring[0][s]);
    for (std::size_t i = 0; i + 1 < ring.size(); ++i) {
      m.add_face(ring[i][s], ring[i][n], ring[i + 1][n]);
      m.add_face(ring[i][s], ring[i + 1][n], ring[i + 1][s]);
    }
    m.add_face(ring.back()[s], ring.back()[n], right);
  }
  return m;
}

// The database of the tests and the benchmark: `decoys` sample meshes scaled into the box of
// `original`, then a re-meshed copy of it (edge 0.8x its mean, noise `noise` x its diagonal).
// The copy is last, named "<name>_copy".
struct Database {
  std::vector<SurfaceMesh> models;
  std::vector<std::string> names;
};
inline Database sample_database(const std::string& data_dir, const SurfaceMesh& original, const std::string& name,
                                std::size_t decoys, double noise = 0.0005) {
  static const char* files[] = {"bull",  "elephant",    "camel", "hand", "armadillo", "man",    "dino",
                                "homer", "lion",        "pig",   "elk",  "mushroom",  "cactus", "blobby",
                                "bear",  "triceratops", "femur", "head", "knot1",     "eight",  "spool"};
  Database db;
  const auto box = box_of(original);
  for (std::size_t i = 0; i < decoys && i < sizeof files / sizeof *files; ++i) {
    if (name == files[i]) continue;
    SurfaceMesh m;
    read_mesh(data_dir + "/" + files[i] + ".off", m);
    db.models.push_back(normalized_like(std::move(m), box));
    db.names.push_back(files[i]);
  }
  db.models.push_back(remeshed_copy(original, 0.8 * mean_edge(original), noise * diagonal(box), 7));
  db.names.push_back(name + "_copy");
  return db;
}

}  // namespace graft::scenes
