// SPDX-License-Identifier: GPL-3.0-or-later
// The corpus of issue 15: every case made, seeded by its name, from CGAL's sample meshes.
#include "quality.h"

#include <graft/core/transform.h>
#include <graft/core/transform_mesh.h>
#include <graft/io/read_mesh.h>
#include <graft/io/write_mesh.h>

#include <CGAL/Polygon_mesh_processing/compute_normal.h>
#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Subdivision_method_3/subdivision_methods_3.h>
#include <CGAL/boost/graph/helpers.h>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace graft::quality {
namespace PMP = CGAL::Polygon_mesh_processing;
using Json = nlohmann::json;
using Face = SurfaceMesh::Face_index;
using Vertex = SurfaceMesh::Vertex_index;
using Halfedge = SurfaceMesh::Halfedge_index;

// ---------------------------------------------------------------------------------------------
// Small things.

Vec3 Rng::unit_vector() {
  const double z = uniform(-1, 1), a = uniform(0, 2 * M_PI), r = std::sqrt(std::max(0.0, 1 - z * z));
  return {r * std::cos(a), r * std::sin(a), z};
}

std::uint64_t seed_of(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return h;
}

Box box_of(const std::vector<Vec3>& points) {
  Box b{1e300, 1e300, 1e300, -1e300, -1e300, -1e300};
  for (const auto& p : points)
    for (int k = 0; k < 3; ++k) b[k] = std::min(b[k], p[k]), b[k + 3] = std::max(b[k + 3], p[k]);
  return b;
}

double diagonal_of(const Box& b) {
  double s = 0;
  for (int k = 0; k < 3; ++k) s += (b[k + 3] - b[k]) * (b[k + 3] - b[k]);
  return std::sqrt(std::max(0.0, s));
}

namespace {

std::string num(double x) {
  std::ostringstream os;
  os << std::setprecision(17) << x;
  return os.str();
}

}  // namespace

std::string box_arg(const Box& b) {
  std::string s;
  for (int i = 0; i < 6; ++i) s += (i ? "," : "") + num(b[i]);
  return s;
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream os(path, std::ios::binary);
  os << text;
  if (!os) throw std::runtime_error("cannot write " + path.string());
}

std::string read_text(const fs::path& path) {
  std::ifstream is(path, std::ios::binary);
  std::ostringstream os;
  os << is.rdbuf();
  return os.str();
}

const std::vector<std::string>& family_names() {
  static const std::vector<std::string> f{"snap", "compose", "fill", "restore", "align", "cut"};
  return f;
}

const Model& Corpus::model(const std::string& name) const {
  for (const auto& m : models)
    if (m->name == name) return *m;
  throw std::runtime_error("no corpus mesh " + name);
}

namespace {

// The fixed list (so that the figures stay comparable across changes).
const std::vector<std::string> closed_clean{"armadillo", "bear",     "bear_bis", "blobby",       "cactus",   "hand",
                                            "knot",      "knot1",    "retinal",  "eight",        "helmet",   "anchor_dense",
                                            "spool",     "fandisk",  "turbine",  "couplingdown", "rotor_small"};
const std::vector<std::string> closed_crossing{"cow", "bull", "camel", "man", "diplodocus", "elk"};
const std::vector<std::string> open_meshes{"lion", "lion-head", "head", "nefertiti", "pig", "mannequin-devil"};

Vec3 P(const SurfaceMesh& m, Vertex v) {
  const auto& p = m.point(v);
  return {p.x(), p.y(), p.z()};
}
Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
Vec3 mul(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

std::array<Vec3, 3> corners(const SurfaceMesh& m, Face f) {
  std::array<Vec3, 3> c{};
  int i = 0;
  for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) c[i++ % 3] = P(m, v);
  return c;
}
Vec3 centroid(const SurfaceMesh& m, Face f) {
  const auto c = corners(m, f);
  return mul(add(add(c[0], c[1]), c[2]), 1.0 / 3);
}
double area(const SurfaceMesh& m, Face f) {
  const auto c = corners(m, f);
  return 0.5 * norm(cross(sub(c[1], c[0]), sub(c[2], c[0])));
}

Box mesh_box(const SurfaceMesh& m) {
  std::vector<Vec3> p;
  for (auto v : m.vertices()) p.push_back(P(m, v));
  return box_of(p);
}

double mean_edge(const SurfaceMesh& m) {
  double s = 0;
  for (auto e : m.edges()) s += norm(sub(P(m, m.source(m.halfedge(e))), P(m, m.target(m.halfedge(e)))));
  return s / std::max<double>(1, m.number_of_edges());
}

void save(const fs::path& path, const SurfaceMesh& m) {
  fs::create_directories(path.parent_path());
  write_mesh(path, m);
}

// The faces `keep` of `m` as a mesh of their own (vertices in first-use order).
SurfaceMesh submesh(const SurfaceMesh& m, const std::vector<char>& keep) {
  SurfaceMesh out;
  std::vector<Vertex> map(m.number_of_vertices() + m.number_of_removed_vertices(), Vertex());
  for (auto f : m.faces()) {
    if (!keep[f]) continue;
    std::vector<Vertex> poly;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) {
      if (map[v] == Vertex()) map[v] = out.add_vertex(m.point(v));
      poly.push_back(map[v]);
    }
    out.add_face(poly);
  }
  PMP::duplicate_non_manifold_vertices(out);
  return out;
}

// A seeded point on the surface, uniform by area; also its face.
std::pair<Vec3, Face> surface_point(const SurfaceMesh& m, Rng& rng) {
  double total = 0;
  for (auto f : m.faces()) total += area(m, f);
  double pick = rng.uniform() * total;
  Face chosen = *m.faces().begin();
  for (auto f : m.faces()) {
    chosen = f;
    if ((pick -= area(m, f)) <= 0) break;
  }
  double a = rng.uniform(), b = rng.uniform();
  if (a + b > 1) a = 1 - a, b = 1 - b;
  const auto c = corners(m, chosen);
  return {add(c[0], add(mul(sub(c[1], c[0]), a), mul(sub(c[2], c[0]), b))), chosen};
}

Transform random_rotation(Rng& rng, const Vec3& centre, double min_deg, double max_deg) {
  const Vec3 axis = rng.unit_vector();
  return Transform::rotation(axis[0], axis[1], axis[2], rng.uniform(min_deg, max_deg), centre);
}

SurfaceMesh moved(SurfaceMesh m, const Transform& t) {
  transform_mesh(m, t);
  return m;
}

const Soup& soup(const Model& cm) {
  auto& m = const_cast<Model&>(cm);
  if (!m.soup) m.soup = std::make_shared<Soup>(soup_of(m.mesh));
  return *m.soup;
}
const Shape& shape(const Model& cm) {
  auto& m = const_cast<Model&>(cm);
  if (!m.shape) m.shape = std::make_shared<Shape>(measure(soup(cm)));
  return *m.shape;
}

// The database's copy of a model and align's re-meshed B: isotropic re-meshing at 1.4 times
// the mean edge (other vertices, other triangles), then seeded noise of 0.05% of the diagonal.
const SurfaceMesh& remeshed(const Model& cm) {
  auto& m = const_cast<Model&>(cm);
  if (m.remeshed) return *m.remeshed;
  SurfaceMesh r = m.mesh;
  PMP::isotropic_remeshing(faces(r), 1.4 * mean_edge(r), r, CGAL::parameters::number_of_iterations(3));
  r.collect_garbage();
  Rng rng(seed_of("remeshed/" + m.name));
  const double noise = 0.0005 * m.diagonal;
  for (auto v : r.vertices()) {
    const auto p = r.point(v);
    r.point(v) = Point_3(p.x() + rng.uniform(-noise, noise), p.y() + rng.uniform(-noise, noise),
                         p.z() + rng.uniform(-noise, noise));
  }
  m.remeshed = std::make_shared<SurfaceMesh>(std::move(r));
  return *m.remeshed;
}

const SurfaceMesh& subdivided(const Model& cm, int level) {
  auto& m = const_cast<Model&>(cm);
  auto& slot = m.subdivided[level];
  if (!slot) {
    SurfaceMesh s = m.mesh;
    CGAL::Subdivision_method_3::Loop_subdivision(s, CGAL::parameters::number_of_iterations(level));
    slot = std::make_shared<SurfaceMesh>(std::move(s));
  }
  return *slot;
}

// Reads the command's JSON (an empty object when it wrote none).
Json read_json(const fs::path& path) {
  if (!fs::exists(path)) return Json::object();
  try {
    return Json::parse(read_text(path));
  } catch (...) {
    return Json::object();
  }
}

std::string status_of(const Json& j) { return j.contains("status") ? j["status"].get<std::string>() : ""; }

// Reads and measures an output; false (with the reason) when there is none.
bool read_output(const fs::path& path, Soup& s, Shape& sh, Outcome& o) {
  if (!fs::exists(path)) {
    o.failure = "no output written";
    return false;
  }
  try {
    s = read_soup(path);
  } catch (const std::exception&) {
    o.failure = "output unreadable";
    return false;
  }
  sh = measure(s);
  o.outputs.push_back(path);
  o.figures["faces"] = static_cast<double>(sh.faces);
  o.figures["closed"] = sh.closed;
  o.figures["manifold"] = sh.manifold;
  o.figures["pieces"] = static_cast<double>(sh.pieces);
  o.figures["border_edges"] = static_cast<double>(sh.border_edges);
  return true;
}

// The first failed requirement, in a fixed order, as the case's failure.
struct Verdict {
  Outcome& o;
  bool ok = true;
  void need(bool c, const std::string& why) {
    if (!c && ok) ok = false, o.failure = why;
  }
};

std::string pct(double x) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(2) << x << "%";
  return os.str();
}

// ---------------------------------------------------------------------------------------------
// snap: a closed mesh split across an axis into two parts sharing a band; B moved a little.

struct Axes {
  Vec3 centre;
  std::array<Vec3, 3> axis;  // principal axes, longest extent first
};

Axes principal_axes(const SurfaceMesh& m) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double total = 0;
  for (auto f : m.faces()) {
    const auto g = centroid(m, f);
    const double a = area(m, f);
    c += a * Eigen::Vector3d(g[0], g[1], g[2]);
    total += a;
  }
  c /= total;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (auto f : m.faces()) {
    const auto g = centroid(m, f);
    const Eigen::Vector3d d = Eigen::Vector3d(g[0], g[1], g[2]) - c;
    cov += area(m, f) * d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Axes ax;
  ax.centre = {c.x(), c.y(), c.z()};
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d e = es.eigenvectors().col(2 - k);  // largest eigenvalue first
    // A fixed sign: the largest component positive.
    int big = 0;
    for (int i = 1; i < 3; ++i)
      if (std::abs(e[i]) > std::abs(e[big])) big = i;
    if (e[big] < 0) e = -e;
    ax.axis[k] = {e.x(), e.y(), e.z()};
  }
  return ax;
}

void snap_cases(Corpus& corpus, std::vector<Case>& cases) {
  for (const auto& up : corpus.models) {
    const Model* m = up.get();
    if (!m->closed) continue;
    for (int axis = 0; axis < 2; ++axis)
      for (int at : {35, 65})
        for (int band : {2, 5}) {
          Case c;
          c.family = "snap";
          c.model = m;
          c.name = m->name + "/axis" + std::to_string(axis + 1) + "_at" + std::to_string(at) + "_band" +
                   std::to_string(band);
          c.dir = corpus.work / "snap" / m->name / (c.name.substr(m->name.size() + 1));
          const fs::path dir = c.dir;
          c.prepare = [m, axis, at, band, dir, name = c.name] {
            const Axes ax = principal_axes(m->mesh);
            const Vec3 e = ax.axis[axis];
            double lo = 1e300, hi = -1e300;
            for (auto v : m->mesh.vertices()) {
              const double t = dot(sub(P(m->mesh, v), ax.centre), e);
              lo = std::min(lo, t), hi = std::max(hi, t);
            }
            const double cut = lo + 0.01 * at * (hi - lo), half = 0.005 * band * (hi - lo);
            std::vector<char> in_a(m->mesh.number_of_faces(), 0), in_b(m->mesh.number_of_faces(), 0);
            for (auto f : m->mesh.faces()) {
              const double t = dot(sub(centroid(m->mesh, f), ax.centre), e);
              in_a[f] = t <= cut + half;
              in_b[f] = t >= cut - half;
            }
            Rng rng(seed_of("snap/" + name));
            const Vec3 through = add(ax.centre, mul(e, cut));
            const Vec3 dir3 = rng.unit_vector();
            const double deg = rng.uniform(-6, 6);
            const Vec3 shift = mul(rng.unit_vector(), rng.uniform(0, 0.02) * m->diagonal);
            const Transform motion = Transform::rotation(dir3[0], dir3[1], dir3[2], deg, through)
                                         .then(Transform::translation(shift[0], shift[1], shift[2]));
            save(dir / "a.off", submesh(m->mesh, in_a));
            save(dir / "b.off", moved(submesh(m->mesh, in_b), motion));
            // The motion applied to B (rows of its 3x4 matrix), for looking into a case by hand.
            std::ostringstream os;
            os.precision(17);
            for (int i = 0; i < 12; ++i) os << motion.matrix()[i] << (i % 4 == 3 ? "\n" : " ");
            write_text(dir / "motion.txt", os.str());
          };
          c.command = [dir] {
            return std::vector<std::string>{"snap",      (dir / "a.off").string(), (dir / "b.off").string(),
                                            "--anchor-a", "-o",  (dir / "out.off").string(),
                                            "--json",    (dir / "out.json").string()};
          };
          c.judge = [m, dir](Outcome& o) {
            o.inputs = {dir / "a.off", dir / "b.off"};
            o.status = status_of(read_json(dir / "out.json"));
            Soup s;
            Shape sh;
            if (!read_output(dir / "out.off", s, sh, o)) return;
            const Soup a = read_soup(dir / "a.off"), b = read_soup(dir / "b.off");
            const Shape sa = measure(a), sb = measure(b);
            const std::size_t fresh = new_crossings(s, sh, {{&a, &sa}, {&b, &sb}, {&soup(*m), &shape(*m)}}, m->diagonal);
            const Distance to_out(s), to_orig(soup(*m));
            const double h =
                std::max(one_sided(samples(s), to_orig), one_sided(samples(soup(*m)), to_out)) / m->diagonal * 100;
            o.figures["new_crossings"] = static_cast<double>(fresh);
            o.figures["hausdorff_pct"] = h;
            Verdict v{o};
            v.need(sh.manifold, "not manifold");
            if (shape(*m).closed) v.need(sh.closed, std::to_string(sh.border_edges) + " border edges");
            v.need(sh.pieces == shape(*m).pieces, std::to_string(sh.pieces) + " pieces");
            v.need(sh.crossings_known && fresh == 0, std::to_string(fresh) + " new crossing pairs");
            v.need(h <= 1.0, "Hausdorff " + pct(h) + " of the diagonal");
            o.success = v.ok;
          };
          cases.push_back(std::move(c));
        }
  }
}

// ---------------------------------------------------------------------------------------------
// compose: a closed mesh with a copy of itself turned about its centre, kept at opposite ends;
// and hand-placed pairs of animals.

void judge_compose(Outcome& o, const fs::path& dir, const std::vector<std::pair<const Soup*, const Shape*>>& inputs,
                   const std::vector<const Soup*>& surfaces, std::size_t expect_pieces, bool expect_closed,
                   double diagonal) {
  const Json j = read_json(dir / "out.json");
  o.status = status_of(j);
  Soup s;
  Shape sh;
  if (!read_output(dir / "out.off", s, sh, o)) return;
  const double voxel = j.contains("voxel_size") ? j["voxel_size"].get<double>() : 0;
  const std::size_t fresh = new_crossings(s, sh, inputs, diagonal);
  std::vector<std::unique_ptr<Distance>> d;
  for (const auto* surface : surfaces) d.push_back(std::make_unique<Distance>(*surface));
  std::size_t near = 0, used = 0;
  std::vector<char> is_used(s.points.size(), 0);
  for (const auto& f : s.faces)
    for (auto v : f) is_used[v] = 1;
  for (std::size_t v = 0; v < s.points.size(); ++v) {
    if (!is_used[v]) continue;
    ++used;
    double best = std::numeric_limits<double>::infinity();
    for (const auto& t : d) best = std::min(best, (*t)(s.points[v]));
    near += best <= voxel;
  }
  const double near_pct = used ? 100.0 * near / used : 0;
  o.figures["new_crossings"] = static_cast<double>(fresh);
  o.figures["near_input_pct"] = near_pct;
  o.figures["voxel"] = voxel;
  Verdict v{o};
  v.need(sh.manifold, "not manifold");
  if (expect_closed) v.need(sh.closed, std::to_string(sh.border_edges) + " border edges");
  v.need(sh.pieces == expect_pieces, std::to_string(sh.pieces) + " pieces");
  v.need(sh.crossings_known && fresh == 0, std::to_string(fresh) + " new crossing pairs");
  v.need(near_pct >= 99.0, pct(near_pct) + " of vertices within a voxel of an input");
  o.success = v.ok;
}

// Faces of `m` meeting a box (the command's box selection, made here independently).
std::vector<std::size_t> faces_meeting(const SurfaceMesh& m, const Box& b) {
  const CGAL::Bbox_3 box(b[0], b[1], b[2], b[3], b[4], b[5]);
  std::vector<std::size_t> out;
  std::size_t i = 0;
  for (auto f : m.faces()) {
    const auto c = corners(m, f);
    const Kernel::Triangle_3 t(Point_3(c[0][0], c[0][1], c[0][2]), Point_3(c[1][0], c[1][1], c[1][2]),
                               Point_3(c[2][0], c[2][1], c[2][2]));
    if (!t.is_degenerate() && CGAL::do_intersect(t, box)) out.push_back(i);
    ++i;
  }
  return out;
}

void compose_cases(Corpus& corpus, std::vector<Case>& cases) {
  for (const auto& up : corpus.models) {
    const Model* m = up.get();
    if (!m->closed) continue;
    for (int deg : {10, 20, 30, 40}) {
      Case c;
      c.family = "compose";
      c.model = m;
      c.name = m->name + "/turn" + std::to_string(deg);
      c.dir = corpus.work / "compose" / m->name / ("turn" + std::to_string(deg));
      const fs::path dir = c.dir;
      // The longest side of the box, the keep boxes at its two 30% ends, the turn's axis
      // across that side through the centre, in a seeded direction.
      int k = 0;
      for (int i = 1; i < 3; ++i)
        if (m->box[i + 3] - m->box[i] > m->box[k + 3] - m->box[k]) k = i;
      const double ext = m->box[k + 3] - m->box[k], margin = 0.01 * m->diagonal;
      Box keep_a{}, keep_b{};
      for (int i = 0; i < 3; ++i) {
        keep_a[i] = keep_b[i] = m->box[i] - margin;
        keep_a[i + 3] = keep_b[i + 3] = m->box[i + 3] + margin;
      }
      keep_a[k + 3] = m->box[k] + 0.3 * ext;
      keep_b[k] = m->box[k + 3] - 0.3 * ext;
      Rng rng(seed_of("compose/" + c.name));
      const double phi = rng.uniform(0, 2 * M_PI);
      Vec3 axis{0, 0, 0};
      axis[(k + 1) % 3] = std::cos(phi), axis[(k + 2) % 3] = std::sin(phi);
      Vec3 centre{};
      for (int i = 0; i < 3; ++i) centre[i] = 0.5 * (m->box[i] + m->box[i + 3]);
      const Transform turn = Transform::rotation(axis[0], axis[1], axis[2], deg, centre);
      std::string move = "rotate:" + num(axis[0]) + "," + num(axis[1]) + "," + num(axis[2]) + "," + num(deg) + "," +
                         num(centre[0]) + "," + num(centre[1]) + "," + num(centre[2]);
      c.prepare = [m, dir] { save(dir / "model.off", m->mesh); };
      c.command = [dir, keep_a, keep_b, move] {
        return std::vector<std::string>{"compose",
                                        (dir / "model.off").string(),
                                        (dir / "model.off").string(),
                                        "--keep-a",
                                        "box:" + box_arg(keep_a),
                                        "--keep-b",
                                        "box:" + box_arg(keep_b),
                                        "--move-b",
                                        move,
                                        "-o",
                                        (dir / "out.off").string(),
                                        "--json",
                                        (dir / "out.json").string()};
      };
      c.judge = [m, dir, turn](Outcome& o) {
        o.inputs = {dir / "model.off"};
        const Soup b = soup_of(moved(m->mesh, turn));
        const Shape sb = measure(b);
        judge_compose(o, dir, {{&soup(*m), &shape(*m)}, {&b, &sb}}, {&soup(*m), &b}, shape(*m).pieces, shape(*m).closed,
                      m->diagonal);
      };
      cases.push_back(std::move(c));
    }
  }

  // Hand-placed pairs of animals: the main job's two (from its boxes and moves), a bull's head
  // on the cow, and the camel's head and neck on the cow.
  struct Pair {
    std::string name, a, b, keep_a, move_a, move_b;
    std::vector<Box> keep_b;  // a union of boxes on B, as a face list
    int resolution;
  };
  const std::vector<Pair> pairs{
      {"cow_head_on_bull", "cow", "bull", "box:0.3,-1,-1,1,1,1", "", "mirror:1,0,0", {{0, -1, -1, 1, 1, 1}}, 64},
      {"centaur_man_on_cow",
       "man",
       "cow",
       "box:-1,-1,0.1,1,1,1",
       "rotate:1,0,0,-90;rotate:0,1,0,90;scale:0.7;translate:0.15,0.16,0",
       "",
       {{-0.6, -0.4, -0.3, 0.1, 0.4, 0.3}, {-0.6, -0.4, -0.3, 0.6, -0.15, 0.3}},
       96},
      {"bull_head_on_cow", "bull", "cow", "box:-1,-1,-1,-0.3,1,1", "mirror:1,0,0", "", {{-1, -1, -1, 0, 1, 1}}, 64},
      {"camel_head_on_cow",
       "camel",
       "cow",
       "box:-1,-1,0.3,1,1,1",
       "rotate:0,1,0,90;scale:0.8;translate:0.05,-0.1,0",
       "",
       {{-1, -1, -1, 0, 1, 1}},
       64},
  };
  for (const auto& p : pairs) {
    const Model* a = &corpus.model(p.a);
    const Model* b = &corpus.model(p.b);
    Case c;
    c.family = "compose";
    c.model = a;
    c.name = "pairs/" + p.name;
    c.dir = corpus.work / "compose" / "pairs" / p.name;
    const fs::path dir = c.dir;
    c.prepare = [a, b, p, dir] {
      save(dir / "a.off", a->mesh);
      save(dir / "b.off", b->mesh);
      std::vector<std::size_t> keep;
      for (const auto& box : p.keep_b)
        for (auto f : faces_meeting(b->mesh, box)) keep.push_back(f);
      std::sort(keep.begin(), keep.end());
      keep.erase(std::unique(keep.begin(), keep.end()), keep.end());
      std::string text;
      for (auto f : keep) text += std::to_string(f) + "\n";
      write_text(dir / "keep_b.txt", text);
    };
    c.command = [p, dir] {
      std::vector<std::string> args{"compose",
                                    (dir / "a.off").string(),
                                    (dir / "b.off").string(),
                                    "--keep-a",
                                    p.keep_a,
                                    "--keep-b",
                                    "faces:" + (dir / "keep_b.txt").string(),
                                    "--resolution",
                                    std::to_string(p.resolution),
                                    "-o",
                                    (dir / "out.off").string(),
                                    "--json",
                                    (dir / "out.json").string()};
      if (!p.move_a.empty()) args.insert(args.end(), {"--move-a", p.move_a});
      if (!p.move_b.empty()) args.insert(args.end(), {"--move-b", p.move_b});
      return args;
    };
    c.judge = [a, b, p, dir](Outcome& o) {
      o.inputs = {dir / "a.off", dir / "b.off"};
      const Soup sa = soup_of(p.move_a.empty() ? a->mesh : moved(a->mesh, parse_transform(p.move_a)));
      const Soup sb = soup_of(p.move_b.empty() ? b->mesh : moved(b->mesh, parse_transform(p.move_b)));
      const Shape ha = measure(sa), hb = measure(sb);
      judge_compose(o, dir, {{&sa, &ha}, {&sb, &hb}}, {&sa, &sb}, 1, true, std::max(a->diagonal, b->diagonal));
    };
    cases.push_back(std::move(c));
  }
}

// ---------------------------------------------------------------------------------------------
// fill and restore: holes and flaws in boxes, repaired from a database holding a re-meshed,
// perturbed copy of the model (turned in half of the cases) and every other corpus mesh.

fs::path database_for(const Corpus& corpus, const Model& m, bool turned) {
  const fs::path dir = corpus.work / "databases" / (m.name + (turned ? "_turned" : "_straight"));
  const fs::path copy = dir / (m.name + "_copy.off");
  if (fs::exists(copy)) return dir;
  fs::create_directories(dir);
  SurfaceMesh c = remeshed(m);
  if (turned) {
    Rng rng(seed_of("database/" + m.name));
    Vec3 centre{};
    for (int i = 0; i < 3; ++i) centre[i] = 0.5 * (m.box[i] + m.box[i + 3]);
    transform_mesh(c, random_rotation(rng, centre, 20, 180));
  }
  save(copy, c);
  for (const auto& other : corpus.models)
    if (other->name != m.name) {
      const fs::path link = dir / other->file.filename();
      std::error_code ec;
      fs::remove(link, ec);
      fs::create_symlink(fs::absolute(other->file), link);
    }
  return dir;
}

void repair_cases(Corpus& corpus, std::vector<Case>& cases, bool fill) {
  const std::string family = fill ? "fill" : "restore";
  std::size_t index = 0;
  for (const auto& up : corpus.models) {
    const Model* m = up.get();
    if (!m->closed) continue;
    for (int i = 0; i < 3; ++i, ++index) {
      const bool turned = index % 2 == 1;
      const bool bump = !fill && i % 2 == 1;
      Case c;
      c.family = family;
      c.model = m;
      const std::string what = fill ? "hole" : (bump ? "bump" : "dent");
      c.name = m->name + "/" + what + std::to_string(i) + (turned ? "_turned" : "_straight");
      c.dir = corpus.work / family / m->name / (what + std::to_string(i));
      const fs::path dir = c.dir;
      Rng rng(seed_of(family + "/" + c.name));
      const auto [point, face] = surface_point(m->mesh, rng);
      (void)face;
      const double side = rng.uniform(0.10, 0.20) * m->diagonal;
      Box flaw{}, given{};
      for (int k = 0; k < 3; ++k) {
        flaw[k] = point[k] - side / 2, flaw[k + 3] = point[k] + side / 2;
        given[k] = flaw[k] - side / 4, given[k + 3] = flaw[k + 3] + side / 4;
      }
      c.prepare = [&corpus, m, dir, flaw, fill, bump, turned, point, side] {
        database_for(corpus, *m, turned);
        SurfaceMesh input = m->mesh;
        if (fill) {
          std::vector<Face> gone;
          for (auto f : input.faces())
            if (inside(flaw, centroid(input, f))) gone.push_back(f);
          for (auto f : gone) CGAL::Euler::remove_face(input.halfedge(f), input);
          PMP::duplicate_non_manifold_vertices(input);
          input.collect_garbage();
        } else {
          auto normals = input.add_property_map<Vertex, Kernel::Vector_3>("v:quality_normal").first;
          PMP::compute_vertex_normals(input, normals);
          const double r = side / 2, depth = (bump ? 0.3 : -0.3) * r;
          for (auto v : input.vertices()) {
            const Vec3 p = P(input, v);
            const double d = norm(sub(p, point));
            if (d >= r) continue;
            const double t = 1 - (d / r) * (d / r), a = depth * t * t;
            const auto n = normals[v];
            input.point(v) = Point_3(p[0] + a * n.x(), p[1] + a * n.y(), p[2] + a * n.z());
          }
          input.remove_property_map(normals);
        }
        save(dir / "input.off", input);
      };
      c.command = [&corpus, m, dir, given, fill, turned] {
        return std::vector<std::string>{fill ? "fill-hole" : "restore",
                                        (dir / "input.off").string(),
                                        "--box",
                                        box_arg(given),
                                        "--database",
                                        database_for(corpus, *m, turned).string(),
                                        "-o",
                                        (dir / "out.off").string(),
                                        "--json",
                                        (dir / "out.json").string()};
      };
      c.judge = [&corpus, m, dir, given, flaw, turned](Outcome& o) {
        o.inputs = {dir / "input.off"};
        const Json j = read_json(dir / "out.json");
        o.status = status_of(j);
        const std::string chosen = j.contains("model") ? j["model"].get<std::string>() : "";
        o.figures["copy_chosen"] = chosen == m->name + "_copy";
        // How far the database's copy itself (as placed on the original) strays from the
        // original in the flaw's box, in % of the given box's diagonal: above the 2% the
        // Hausdorff measure allows, no placement of the copy can pass (noted on a failure,
        // success unchanged).
        const Soup straight = soup_of(remeshed(*m));
        const Distance to_orig(soup(*m));  // (also the Hausdorff measure's, below)
        const auto orig_samples = samples(soup(*m));
        const double strays =
            std::max(one_sided(samples(straight), to_orig, &flaw), one_sided(orig_samples, Distance(straight), &flaw)) /
            diagonal_of(given) * 100;
        o.figures["copy_strays_pct"] = strays;
        const std::string beyond = strays > 2.0 ? " (beyond reach: the copy strays " + pct(strays) + " in the flaw)" : "";
        Soup s;
        Shape sh;
        if (!read_output(dir / "out.off", s, sh, o)) {
          if (!chosen.empty() && chosen != m->name + "_copy") o.failure = "chose " + chosen + ", not the copy";
          o.failure += beyond;
          return;
        }
        const Soup in = read_soup(dir / "input.off");
        const Shape sin = measure(in);
        const Soup copy = read_soup(database_for(corpus, *m, turned) / (m->name + "_copy.off"));
        const Shape scopy = measure(copy);
        const std::size_t fresh =
            new_crossings(s, sh, {{&in, &sin}, {&copy, &scopy}, {&soup(*m), &shape(*m)}}, m->diagonal);
        const Distance to_out(s);
        const double h = std::max(one_sided(samples(s), to_orig, &given), one_sided(orig_samples, to_out, &given)) /
                         diagonal_of(given) * 100;
        o.figures["new_crossings"] = static_cast<double>(fresh);
        o.figures["hausdorff_box_pct"] = h;
        Verdict v{o};
        v.need(chosen == m->name + "_copy", "chose " + chosen + ", not the copy");
        v.need(sh.manifold, "not manifold");
        if (shape(*m).closed) v.need(sh.closed, std::to_string(sh.border_edges) + " border edges");
        v.need(sh.pieces <= shape(*m).pieces, std::to_string(sh.pieces) + " pieces");
        v.need(sh.crossings_known && fresh == 0, std::to_string(fresh) + " new crossing pairs");
        v.need(h <= 2.0, "Hausdorff in the box " + pct(h) + " of its diagonal");
        o.success = v.ok;
        if (!v.ok) o.failure += beyond;
      };
      cases.push_back(std::move(c));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// align: a part of a moved (similarity) copy, exact or re-meshed, aligned into the whole model.

void align_cases(Corpus& corpus, std::vector<Case>& cases) {
  for (const auto& up : corpus.models) {
    const Model* m = up.get();
    for (int remesh = 0; remesh < 2; ++remesh)
      for (int k = 0; k < 2; ++k) {
        Case c;
        c.family = "align";
        c.model = m;
        const std::string what = (remesh ? "remeshed" : "exact") + std::to_string(k);
        c.name = m->name + "/" + what;
        c.dir = corpus.work / "align" / m->name / what;
        const fs::path dir = c.dir;
        Rng rng(seed_of("align/" + c.name));
        Vec3 centre{};
        for (int i = 0; i < 3; ++i) centre[i] = 0.5 * (m->box[i] + m->box[i + 3]);
        const double scale = std::exp(rng.uniform(std::log(0.5), std::log(2.0)));
        const Vec3 shift = mul(rng.unit_vector(), rng.uniform(0, 1) * m->diagonal);
        const Transform sim = random_rotation(rng, centre, 0, 180)
                                  .then(Transform::scaling(scale, centre))
                                  .then(Transform::translation(shift[0], shift[1], shift[2]));
        const double radius = rng.uniform(0.15, 0.40) * m->diagonal;
        const std::uint64_t point_seed = rng.next();
        c.prepare = [m, dir, sim, radius, remesh, point_seed] {
          save(dir / "model.off", m->mesh);
          SurfaceMesh b = moved(remesh ? remeshed(*m) : m->mesh, sim);
          Rng pr(point_seed);
          const Vec3 q = surface_point(m->mesh, pr).first;
          const Vec3 sq = sim.apply(q);
          const double r = radius * std::cbrt(std::abs(sim.determinant()));
          std::string text;
          std::size_t i = 0, n = 0;
          for (auto f : b.faces()) {
            if (norm(sub(centroid(b, f), sq)) <= r) text += std::to_string(i) + "\n", ++n;
            ++i;
          }
          save(dir / "b.off", b);
          write_text(dir / "part_b.txt", text);
        };
        c.command = [dir] {
          return std::vector<std::string>{"align",   (dir / "model.off").string(),
                                          (dir / "b.off").string(),
                                          "--part-b", "faces:" + (dir / "part_b.txt").string(),
                                          "--scale", "-o",
                                          (dir / "out.off").string(),
                                          "--json",  (dir / "out.json").string()};
        };
        c.judge = [m, dir, sim, remesh](Outcome& o) {
          o.inputs = {dir / "model.off", dir / "b.off"};
          const Json j = read_json(dir / "out.json");
          o.status = j.contains("status")      ? j["status"].get<std::string>()
                     : j.contains("converged") ? (j["converged"].get<bool>() ? "converged" : "not_converged")
                                               : "";
          if (!j.contains("matrix")) {
            o.failure = "no transform reported";
            return;
          }
          Soup s;
          Shape sh;
          if (!read_output(dir / "out.off", s, sh, o)) return;
          std::array<double, 12> t{};
          const auto m4 = j["matrix"].get<std::vector<double>>();
          for (int i = 0; i < 12; ++i) t[i] = m4[i];
          // The written file must be B moved by the reported transform (it is what a user gets).
          const Soup b = read_soup(dir / "b.off");
          const Transform reported = Transform::from_matrix(t);
          double off = 0;
          for (std::size_t i = 0; i < std::min(b.points.size(), s.points.size()); ++i)
            off = std::max(off, norm(sub(reported.apply(b.points[i]), s.points[i])));
          if (b.points.size() != s.points.size()) off = 1e300;
          // The error of the reported transform after the known similarity: identity expected.
          const Transform e = sim.then(reported);
          const auto& a = e.matrix();
          Eigen::Matrix3d L;
          for (int r = 0; r < 3; ++r)
            for (int cc = 0; cc < 3; ++cc) L(r, cc) = a[4 * r + cc];
          const double sc = std::cbrt(std::abs(L.determinant()));
          const Eigen::Matrix3d R = L / sc;
          Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
          const Eigen::Matrix3d Rn = svd.matrixU() * svd.matrixV().transpose();
          const double cosang = std::clamp((Rn.trace() - 1) / 2, -1.0, 1.0);
          const double rot = std::acos(cosang) * 180 / M_PI;
          Vec3 centre{};
          for (int i = 0; i < 3; ++i) centre[i] = 0.5 * (m->box[i] + m->box[i + 3]);
          const double trans = norm(sub(e.apply(centre), centre)) / m->diagonal * 100;
          const double scale_err = std::abs(sc - 1) * 100;
          o.figures["rotation_deg"] = rot;
          o.figures["translation_pct"] = trans;
          o.figures["scale_pct"] = scale_err;
          const double max_rot = remesh ? 1.0 : 0.5, max_trans = remesh ? 0.5 : 0.2, max_scale = 0.5;
          Verdict v{o};
          v.need(off <= 1e-6 * m->diagonal * 10, "written B is not B moved by the reported transform");
          v.need(rot <= max_rot, "rotation off by " + std::to_string(rot) + " degrees");
          v.need(trans <= max_trans, "translation off by " + pct(trans) + " of the diagonal");
          v.need(scale_err <= max_scale, "scale off by " + pct(scale_err));
          o.success = v.ok;
        };
        cases.push_back(std::move(c));
      }
  }
}

// ---------------------------------------------------------------------------------------------
// cut: strokes across thin parts. A thin part is found by plane sections: through seeded
// surface points, in many directions, the shortest closed section that cuts a cap off the
// mesh by itself (the faces on one side of it reach no other section of that plane), when
// that cap is elongated (section length / sqrt(cap area) < 1.6). Its section is the reference
// loop; the stroke is three to five of its points on one side.

struct Section {
  bool closed = false;
  std::vector<Vec3> points;   // the loop, in order
  std::vector<Face> faces;    // the faces it crosses
  double length = 0;
};

// The plane section through `start` (a face the plane crosses), walked face to face.
Section walk_section(const SurfaceMesh& m, Face start, const Vec3& p0, const Vec3& n) {
  Section s;
  auto side = [&](Vertex v) { return dot(sub(P(m, v), p0), n) >= 0; };
  auto crossed = [&](Halfedge h) { return side(m.source(h)) != side(m.target(h)); };
  auto point_on = [&](Halfedge h) {
    const Vec3 a = P(m, m.source(h)), b = P(m, m.target(h));
    const double sa = dot(sub(a, p0), n), sb = dot(sub(b, p0), n);
    return add(a, mul(sub(b, a), sa / (sa - sb)));
  };
  Halfedge first;
  for (auto h : CGAL::halfedges_around_face(m.halfedge(start), m))
    if (crossed(h)) {
      first = h;
      break;
    }
  if (first == Halfedge()) return s;
  Halfedge h = first;
  const std::size_t limit = m.number_of_faces() + 1;
  for (std::size_t step = 0; step < limit; ++step) {
    // h: a crossed halfedge of the current face, the way out.
    s.faces.push_back(m.face(h));
    s.points.push_back(point_on(h));
    const Halfedge o = m.opposite(h);
    if (m.is_border(o)) return s;  // an open section
    if (m.face(o) == start) {
      s.closed = true;
      break;
    }
    Halfedge next;
    for (auto g : CGAL::halfedges_around_face(o, m))
      if (g != o && crossed(g)) next = g;
    if (next == Halfedge()) return s;
    h = next;
  }
  if (!s.closed) return s;
  for (std::size_t i = 0; i < s.points.size(); ++i)
    s.length += norm(sub(s.points[(i + 1) % s.points.size()], s.points[i]));
  return s;
}

// The area of the faces on `positive`'s side reached from the section without crossing the
// plane; negative when they reach another crossing of the plane (not a cap of this section)
// or pass `limit`.
double cap_area(const SurfaceMesh& m, const Section& s, const Vec3& p0, const Vec3& n, bool positive, double limit,
                std::vector<char>& mark) {
  auto side = [&](Vertex v) { return dot(sub(P(m, v), p0), n) >= 0; };
  auto kind = [&](Face f) {  // 0: all negative, 1: all positive, 2: crossed
    int pos = 0, cnt = 0;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) pos += side(v), ++cnt;
    return pos == 0 ? 0 : pos == cnt ? 1 : 2;
  };
  std::vector<Face> touched, stack;
  for (auto f : s.faces) mark[f] = 2, touched.push_back(f);
  for (auto f : s.faces)
    for (auto h : CGAL::halfedges_around_face(m.halfedge(f), m)) {
      const Halfedge o = m.opposite(h);
      if (m.is_border(o)) continue;
      const Face g = m.face(o);
      if (mark[g] || kind(g) != (positive ? 1 : 0)) continue;
      mark[g] = 1, touched.push_back(g), stack.push_back(g);
    }
  double total = 0;
  bool cap = true;
  while (!stack.empty() && cap) {
    const Face f = stack.back();
    stack.pop_back();
    total += area(m, f);
    if (total > limit) cap = false;
    for (auto h : CGAL::halfedges_around_face(m.halfedge(f), m)) {
      const Halfedge o = m.opposite(h);
      if (m.is_border(o)) {
        cap = false;
        break;
      }
      const Face g = m.face(o);
      if (mark[g]) continue;
      if (kind(g) == 2) {  // another crossing of the plane
        cap = false;
        break;
      }
      mark[g] = 1, touched.push_back(g), stack.push_back(g);
    }
  }
  for (auto f : touched) mark[f] = 0;
  return cap ? total : -1;
}

struct ThinPart {
  Vec3 point, normal;
  Section loop;
  double cap = 0, score = 0;
};

std::vector<ThinPart> thin_parts(const Model& model) {
  const SurfaceMesh& m = model.mesh;
  double total = 0;
  for (auto f : m.faces()) total += area(m, f);
  std::vector<Vec3> dirs;  // a Fibonacci half-sphere
  const int nd = 40;
  for (int i = 0; i < nd; ++i) {
    const double z = (i + 0.5) / nd, r = std::sqrt(1 - z * z), a = i * M_PI * (3 - std::sqrt(5.0));
    dirs.push_back({r * std::cos(a), r * std::sin(a), z});
  }
  std::vector<char> mark(m.number_of_faces() + m.number_of_removed_faces(), 0);
  Rng rng(seed_of("cut/" + model.name));
  std::vector<ThinPart> found;
  for (int trial = 0; trial < 64; ++trial) {
    const auto [point0, face] = surface_point(m, rng);
    const Vec3 point = centroid(m, face);  // the plane through a face's centroid crosses it
    (void)point0;
    ThinPart best;
    best.loop.length = 0.6 * model.diagonal;
    for (const auto& n : dirs) {
      Section s = walk_section(m, face, point, n);
      if (!s.closed || s.length >= best.loop.length) continue;
      double cap = -1;
      for (bool positive : {true, false}) {
        const double c = cap_area(m, s, point, n, positive, 0.45 * total, mark);
        if (c > 0.003 * total && (cap < 0 || c < cap)) cap = c;
      }
      if (cap < 0) continue;
      best.point = point, best.normal = n, best.loop = std::move(s), best.cap = cap;
    }
    if (best.cap <= 0) continue;
    best.score = best.loop.length / std::sqrt(best.cap);
    if (best.score < 1.6) found.push_back(std::move(best));
  }
  std::sort(found.begin(), found.end(), [](const ThinPart& a, const ThinPart& b) { return a.score < b.score; });
  auto loop_centre = [](const Section& s) {
    Vec3 c{0, 0, 0};
    for (const auto& p : s.points) c = add(c, mul(p, 1.0 / s.points.size()));
    return c;
  };
  std::vector<ThinPart> chosen;
  for (auto& t : found) {
    bool apart = true;
    for (const auto& c : chosen)
      apart = apart && norm(sub(loop_centre(t.loop), loop_centre(c.loop))) > 1.5 * std::max(t.loop.length, c.loop.length);
    if (apart) chosen.push_back(std::move(t));
    if (chosen.size() == 3) break;
  }
  return chosen;
}

// The section of `m` in the plane of a thin part: the closed one nearest its point.
Section section_like(const SurfaceMesh& m, const ThinPart& t) {
  Face best;
  double bd = 1e300;
  for (auto f : m.faces()) {
    const double d = norm(sub(centroid(m, f), t.point));
    if (d < bd) {
      // the plane must cross the face
      int pos = 0;
      for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) pos += dot(sub(P(m, v), t.point), t.normal) >= 0;
      if (pos == 1 || pos == 2) bd = d, best = f;
    }
  }
  if (best == Face()) return {};
  return walk_section(m, best, t.point, t.normal);
}

void cut_cases(Corpus& corpus, std::vector<Case>& cases) {
  for (const auto& up : corpus.models) {
    const Model* m = up.get();
    if (!m->closed) continue;
    const auto parts = thin_parts(*m);
    for (std::size_t i = 0; i < parts.size(); ++i)
      for (int level = 0; level < 3; ++level) {
        Case c;
        c.family = "cut";
        c.model = m;
        const std::string what = "part" + std::to_string(i) + "_sub" + std::to_string(level);
        c.name = m->name + "/" + what;
        c.dir = corpus.work / "cut" / m->name / what;
        const fs::path dir = c.dir;
        const ThinPart part = parts[i];
        auto reference = std::make_shared<Section>();
        auto stroke = std::make_shared<std::string>();
        c.prepare = [m, dir, part, level, reference, stroke, name = c.name] {
          const SurfaceMesh& mesh = level == 0 ? m->mesh : subdivided(*m, level);
          save(dir / "mesh.off", mesh);
          *reference = level == 0 ? part.loop : section_like(mesh, part);
          stroke->clear();
          if (!reference->closed) return;
          // Three to five points of the loop, spread over 35% of its length from a seeded start.
          Rng rng(seed_of("cut/" + name));
          const int k = 3 + static_cast<int>(rng.next() % 3);
          const double start = rng.uniform();
          const auto& pts = reference->points;
          std::vector<double> at(pts.size() + 1, 0);
          for (std::size_t j = 0; j < pts.size(); ++j) at[j + 1] = at[j] + norm(sub(pts[(j + 1) % pts.size()], pts[j]));
          for (int j = 0; j < k; ++j) {
            double u = std::fmod(start + 0.35 * j / (k - 1), 1.0) * at.back();
            std::size_t seg = std::upper_bound(at.begin(), at.end(), u) - at.begin() - 1;
            seg = std::min(seg, pts.size() - 1);
            const double w = (u - at[seg]) / std::max(1e-300, at[seg + 1] - at[seg]);
            const Vec3 q = add(pts[seg], mul(sub(pts[(seg + 1) % pts.size()], pts[seg]), w));
            *stroke += (j ? " " : "") + num(q[0]) + "," + num(q[1]) + "," + num(q[2]);
          }
        };
        c.command = [dir, stroke] {
          return std::vector<std::string>{"cut", (dir / "mesh.off").string(), "--stroke", *stroke, "-o",
                                          (dir / "out").string(), "--json", (dir / "out.json").string()};
        };
        c.judge = [m, dir, reference](Outcome& o) {
          o.inputs = {dir / "mesh.off"};
          o.status = status_of(read_json(dir / "out.json"));
          o.figures["reference_length"] = reference->length;
          Soup s1, s2;
          Shape h1, h2;
          if (!read_output(dir / "out_1.off", s1, h1, o) || !read_output(dir / "out_2.off", s2, h2, o)) return;
          o.figures.erase("closed");
          // The new border of each part (not the mesh's own border, for open meshes).
          const Shape input = measure(read_soup(dir / "mesh.off"), false);
          const NewBorder n1 = new_border(h1, input), n2 = new_border(h2, input);
          const std::size_t loops1 = n1.loops, loops2 = n2.loops;
          const double length1 = n1.length;
          o.markers = reference->points;
          const double ratio = length1 / std::max(1e-300, reference->length);
          Vec3 c{0, 0, 0};
          for (const auto& p : reference->points) c = add(c, mul(p, 1.0 / reference->points.size()));
          double far = 0;
          for (const auto& p : n1.points) far = std::max(far, norm(sub(p, c)));
          o.figures["length_ratio"] = ratio;
          o.figures["distance_from_reference"] = far / std::max(1e-300, reference->length);
          o.figures["new_loops_1"] = static_cast<double>(loops1);
          o.figures["new_loops_2"] = static_cast<double>(loops2);
          Verdict v{o};
          v.need(h1.faces > 0 && h2.faces > 0, "an empty part");
          v.need(h1.manifold && h2.manifold, "a part is not manifold");
          v.need(loops1 == 1 && loops2 == 1,
                 std::to_string(loops1) + " and " + std::to_string(loops2) + " new border loops");
          v.need(ratio <= 1.3, "cut " + std::to_string(ratio) + " times the reference loop");
          v.need(far <= 0.5 * reference->length, "cut away from the reference loop");
          o.success = v.ok;
          (void)m;
        };
        cases.push_back(std::move(c));
      }
  }
}

}  // namespace

Corpus load_corpus(const fs::path& data, const fs::path& work) {
  Corpus c;
  c.data = data;
  c.work = work;
  auto add_model = [&](const std::string& name, bool closed) {
    auto m = std::make_unique<Model>();
    m->name = name;
    m->file = data / (name + ".off");
    m->closed = closed;
    ReadOptions ro;
    read_mesh(m->file, m->mesh, ro);
    m->box = mesh_box(m->mesh);
    m->diagonal = diagonal_of(m->box);
    if (CGAL::is_closed(m->mesh) != closed)
      std::fprintf(stderr, "graft_quality: %s is %s, not as the issue lists it\n", name.c_str(),
                   closed ? "open" : "closed");
    c.models.push_back(std::move(m));
  };
  for (const auto& n : closed_clean) add_model(n, true);
  for (const auto& n : closed_crossing) add_model(n, true);
  for (const auto& n : open_meshes) add_model(n, false);
  return c;
}

std::vector<Case> make_cases(Corpus& corpus, const std::string& family) {
  std::vector<Case> cases;
  if (family == "snap") snap_cases(corpus, cases);
  else if (family == "compose") compose_cases(corpus, cases);
  else if (family == "fill") repair_cases(corpus, cases, true);
  else if (family == "restore") repair_cases(corpus, cases, false);
  else if (family == "align") align_cases(corpus, cases);
  else if (family == "cut") cut_cases(corpus, cases);
  else throw std::runtime_error("no family " + family);
  return cases;
}

}  // namespace graft::quality
