// SPDX-License-Identifier: GPL-3.0-or-later
// Definitions for stroke_cut.h. Compiled once into graft::instances (src/instances/cutting.cpp).
#pragma once

#include <graft/core/error.h>
#include <graft/core/internal/vec3.h>
#include <graft/cutting/internal/band_cut.h>
#include <graft/cutting/internal/cut_graph.h>
#include <graft/cutting/internal/cut_smoothing.h>
#include <graft/cutting/internal/fuzzy_band.h>
#include <graft/cutting/internal/loop_completion.h>
#include <graft/cutting/internal/split_parts.h>
#include <graft/cutting/internal/stroke_banks.h>
#include <graft/cutting/internal/stroke_faces.h>
#include <graft/cutting/stroke_cut.h>

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>

namespace graft {

const char* to_string(StrokeCutStatus s) {
  switch (s) {
    case StrokeCutStatus::cut:
      return "cut";
    case StrokeCutStatus::stroke_off_surface:
      return "stroke_off_surface";
    case StrokeCutStatus::stroke_too_short:
      return "stroke_too_short";
    case StrokeCutStatus::no_loop:
      return "no_loop";
    case StrokeCutStatus::not_separating:
      return "not_separating";
    case StrokeCutStatus::cancelled:
      return "cancelled";
  }
  return "unknown";
}

namespace internal {
namespace cutting {
// Every stage's scratch memory, sized for the mesh once and reused: a stroke's work then
// follows what it touches (the stroke, its banks, the loop, the band, the smaller side).
struct Workspace {
  RunScratch run;
  StrokeBanks banks;
  Corridor corridor;
  LoopScratch loop;
  FuzzyBand band;
  StampedArray<std::uint32_t> band_node;
  Sides sides;
};
}  // namespace cutting
}  // namespace internal

struct StrokeCutter::Data {
  using Primitive = CGAL::AABB_face_graph_triangle_primitive<SurfaceMesh>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
  SurfaceMesh mesh;
  internal::cutting::CutGraph graph;
  Tree tree;
  // Workspaces not in use; cut() takes one (or makes one) and gives it back, so that cuts may
  // run in parallel on one cutter.
  std::mutex pool_mutex;
  std::vector<std::unique_ptr<internal::cutting::Workspace>> pool;
};

StrokeCutter::StrokeCutter(const SurfaceMesh& mesh) : d_(std::make_unique<Data>()) {
  using namespace internal;
  Data& d = *d_;
  // A copy face by face, in the input's face order (so that face i here is the i-th face of
  // faces(mesh), whatever the input's removed elements), unused vertices left out.
  if (faces(mesh).empty()) throw Error(ErrorCategory::invalid_mesh, "stroke cut: the mesh has no faces");
  SurfaceMesh& m = d.mesh;
  {
    std::vector<SurfaceMesh::Vertex_index> map(mesh.number_of_vertices() + mesh.number_of_removed_vertices(),
                                               SurfaceMesh::null_vertex());
    for (auto f : mesh.faces()) {
      if (mesh.degree(f) != 3)
        throw Error(ErrorCategory::invalid_mesh, "stroke cut: the mesh is not a triangle mesh", "triangulate it first");
      std::array<SurfaceMesh::Vertex_index, 3> t;
      int k = 0;
      for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
        auto& nv = map[v.idx()];
        if (nv == SurfaceMesh::null_vertex()) nv = m.add_vertex(mesh.point(v));
        t[k++] = nv;
      }
      if (m.add_face(t[0], t[1], t[2]) == SurfaceMesh::null_face())
        throw Error(ErrorCategory::invalid_mesh,
                    "stroke cut: the mesh is not manifold (an edge or vertex is shared badly)",
                    "graft info lists the problems; read_mesh repairs most of them");
    }
  }
  {
    // A manifold vertex has one fan: walking around it from one halfedge meets all of them.
    std::vector<std::size_t> incident(m.number_of_vertices(), 0);
    for (auto h : m.halfedges()) ++incident[m.target(h).idx()];
    for (auto v : m.vertices()) {
      if (m.is_isolated(v)) continue;
      std::size_t around = 0;
      for (auto h : CGAL::halfedges_around_target(m.halfedge(v), m)) (void)h, ++around;
      if (around != incident[v.idx()])
        throw Error(ErrorCategory::invalid_mesh, "stroke cut: the mesh has a non-manifold vertex",
                    "graft info lists them; split them (read_mesh does) before cutting");
    }
  }
  d.graph = internal::cutting::make_cut_graph(m);
  d.tree.rebuild(faces(m).first, faces(m).second, m);
  d.tree.accelerate_distance_queries();
  d.pool.push_back(std::make_unique<internal::cutting::Workspace>());
}

StrokeCutter::~StrokeCutter() = default;
StrokeCutter::StrokeCutter(StrokeCutter&&) noexcept = default;
StrokeCutter& StrokeCutter::operator=(StrokeCutter&&) noexcept = default;
const SurfaceMesh& StrokeCutter::mesh() const { return d_->mesh; }

bool StrokeCutter::cast(const std::array<double, 3>& origin, const std::array<double, 3>& direction,
                        std::array<double, 3>& hit) const {
  if (!(internal::norm3(direction) > 0)) return false;
  const Kernel::Ray_3 ray(Point_3(origin[0], origin[1], origin[2]),
                          Kernel::Vector_3(direction[0], direction[1], direction[2]));
  const auto r = d_->tree.first_intersection(ray);
  if (!r) return false;
  if (const Point_3* p = boost::get<Point_3>(&r->first)) {
    hit = {p->x(), p->y(), p->z()};
    return true;
  }
  if (const Kernel::Segment_3* s = boost::get<Kernel::Segment_3>(&r->first)) {  // the ray runs in a face
    const Point_3 a =
        CGAL::squared_distance(s->source(), ray.source()) <= CGAL::squared_distance(s->target(), ray.source())
            ? s->source()
            : s->target();
    hit = {a.x(), a.y(), a.z()};
    return true;
  }
  return false;
}

StrokeCutResult StrokeCutter::cut(const std::vector<std::array<double, 3>>& stroke, const StrokeCutOptions& opt) const {
  using namespace internal;
  using namespace internal::cutting;
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  auto ms = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  if (opt.width < 1) throw Error(ErrorCategory::invalid_argument, "stroke cut: width must be >= 1");
  if (!(opt.max_distance >= 0) || !(opt.inverse_distance_weight >= 0) || !(opt.normal_weight >= 0) ||
      !(opt.crease_weight >= 0) || !(opt.crease_detour >= 0) || opt.smoothing_passes < 0)
    throw Error(ErrorCategory::invalid_argument, "stroke cut: distances, weights and passes must be >= 0");
  for (const auto& p : stroke)
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      throw Error(ErrorCategory::invalid_argument, "stroke cut: a stroke point is NaN or infinite");
  const Data& d = *d_;
  const CutGraph& g = d.graph;
  // A workspace of the pool, given back when the cut returns.
  std::unique_ptr<Workspace> held;
  {
    std::lock_guard<std::mutex> lock(d_->pool_mutex);
    if (!d_->pool.empty()) held = std::move(d_->pool.back()), d_->pool.pop_back();
  }
  if (!held) held = std::make_unique<Workspace>();
  struct GiveBack {
    Data* d;
    std::unique_ptr<Workspace>& w;
    ~GiveBack() {
      try {
        std::lock_guard<std::mutex> lock(d->pool_mutex);
        d->pool.push_back(std::move(w));
      } catch (...) {  // no room to keep it: the next cut makes another
      }
    }
  } give_back{d_.get(), held};
  Workspace& ws = *held;

  Progress progress(opt.progress);
  StrokeCutResult res;
  auto finish = [&](StrokeCutStatus s, std::string msg) {
    res.status = s;
    res.message = std::move(msg);
    res.timings.total_ms = ms(t0, Clock::now());
    return std::move(res);
  };

  // 1. The stroke's faces: samples every half mean edge along the stroke, each on its nearest
  // face (none beyond max_distance), and their longest run.
  const double max_d = opt.max_distance > 0 ? opt.max_distance : 0.02 * g.diagonal;
  std::vector<std::uint32_t> samples;
  auto project = [&](const V3& p) {
    const auto cp = d.tree.closest_point_and_primitive(Point_3(p[0], p[1], p[2]));
    const double dist = std::sqrt(CGAL::squared_distance(cp.first, Point_3(p[0], p[1], p[2])));
    samples.push_back(dist <= max_d ? static_cast<std::uint32_t>(cp.second.idx()) : none);
  };
  for (std::size_t i = 0; i < stroke.size(); ++i) {
    if (i > 0) {
      const V3 a = stroke[i - 1], b = stroke[i];
      const int steps = static_cast<int>(std::min(100000.0, std::ceil(norm3(sub3(b, a)) / (0.5 * g.mean_edge))));
      for (int s = 1; s < steps; ++s) {
        const double t = static_cast<double>(s) / steps;
        project({a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])});
      }
    }
    project(stroke[i]);
  }
  if (std::all_of(samples.begin(), samples.end(), [](std::uint32_t f) { return f == none; }))
    return finish(StrokeCutStatus::stroke_off_surface, "no stroke point lies on or near the surface");
  const std::vector<std::uint32_t> S = longest_face_run(g, samples, ws.run);
  res.stroke_faces.assign(S.begin(), S.end());
  const auto t1 = Clock::now();
  res.timings.stroke_ms = ms(t0, t1);
  if (S.size() < 3)
    return finish(StrokeCutStatus::stroke_too_short, "the stroke covers fewer than three faces in a row");
  if (!progress.report("stroke", 1.0)) return finish(StrokeCutStatus::cancelled, "cancelled");

  // 2-3. The loop and the band with its sides. The retry policy: the paper's loop anywhere;
  // if its band does not separate the stroke's sides, the shortest loop along the banks'
  // meeting line; then the loop along the stroke's plane, taken (with its band) when it is no
  // longer than the loop chosen, or when it is at most 1.5 times as long and its band's cut
  // is the shorter.
  grow_banks(g, S, ws.banks);
  const LoopTerms terms = loop_terms(g, S, opt.inverse_distance_weight, opt.normal_weight);
  ws.loop.clear_terms(g.size());
  std::pair<StrokeCutStatus, std::string> failure{StrokeCutStatus::no_loop, ""};
  bool cancelled = false;
  // The loop of a way (0: anywhere, 1: the banks' meeting line, 2: the stroke's plane).
  auto find_loop = [&](int way) {
    const Corridor* corridor = nullptr;
    if (way == 1) meeting_corridor(g, ws.banks, 2, ws.corridor), corridor = &ws.corridor;
    if (way == 2) corridor = &ws.corridor;  // made by the caller
    auto loop = complete_loop(g, S, terms, ws.banks, corridor, ws.loop);
    if (loop.empty() && way == 0) failure = {StrokeCutStatus::no_loop, "the stroke's ends cannot be joined around the surface"};
    if (!loop.empty() && !progress.report("loop", 1.0)) cancelled = true;
    return loop;
  };
  // The band and sides of a loop: true when they separate the stroke's sides.
  auto band_of = [&](const std::vector<std::uint32_t>& loop, int way) {
    const std::string why = make_band(g, loop, opt.width, ws.banks, ws.band, S.size(), way == 2);
    if (!why.empty()) failure = {StrokeCutStatus::not_separating, why};
    return why.empty();
  };
  std::vector<std::uint32_t> chosen;
  int way = -1;
  std::optional<BandCut> kept;  // the chosen band's cut, when already made
  for (int w = 0; w < 2 && way < 0 && !cancelled; ++w) {
    auto loop = find_loop(w);
    if (cancelled) break;
    if (!loop.empty()) res.loop_faces.assign(loop.begin(), loop.end());
    if (!loop.empty() && band_of(loop, w)) way = w, chosen = std::move(loop);
  }
  if (!cancelled) {
    plane_corridor(g, d.mesh, stroke, S, ws.banks, ws.corridor);
    if (ws.corridor.exists) {
      const double used = way >= 0 ? loop_length(g, chosen) : std::numeric_limits<double>::infinity();
      auto loop = find_loop(2);
      const double plane = loop.empty() ? 0 : loop_length(g, loop);
      if (!cancelled && !loop.empty() && plane <= used) {
        if (band_of(loop, 2)) {
          way = 2, chosen = std::move(loop);
        } else if (way >= 0) {
          band_of(chosen, way);  // back to the band of the loop chosen
        } else {
          res.loop_faces.assign(loop.begin(), loop.end());
        }
      } else if (!cancelled && !loop.empty() && plane <= 1.5 * used) {
        // A loop along the plane a little longer than the one chosen (two zig-zag paths of
        // faces, their lengths a rough guide): the one whose cut is shorter.
        BandCut first = cut_band(g, ws.band, opt.crease_weight, opt.crease_detour, ws.band_node);
        if (band_of(loop, 2)) {
          BandCut second = cut_band(g, ws.band, opt.crease_weight, opt.crease_detour, ws.band_node);
          if (second.length < first.length) {
            way = 2, chosen = std::move(loop), kept = std::move(second);
          } else {
            band_of(chosen, way), kept = std::move(first);
          }
        } else {
          band_of(chosen, way), kept = std::move(first);
        }
      }
    }
  }
  if (cancelled) return finish(StrokeCutStatus::cancelled, "cancelled");
  if (way < 0) return finish(failure.first, failure.second);
  res.loop_faces.assign(chosen.begin(), chosen.end());
  res.loop_way = way;
  const auto t2 = Clock::now();
  res.timings.loop_ms = ms(t1, t2);
  res.band_faces = ws.band.faces.size();

  // 4. The band's min cut.
  const BandCut band_cut =
      kept ? std::move(*kept) : cut_band(g, ws.band, opt.crease_weight, opt.crease_detour, ws.band_node);
  label_band(g, ws.band, band_cut.side, ws.sides);
  const auto t4 = Clock::now();
  res.timings.cut_ms = ms(t2, t4);
  if (!progress.report("cut", 1.0)) return finish(StrokeCutStatus::cancelled, "cancelled");

  // 5. Smoothing.
  smooth_cut(g, d.mesh, opt.smoothing_passes, ws.sides);
  const auto t5 = Clock::now();
  res.timings.smooth_ms = ms(t4, t5);

  // 6. The sides of every face, and the split.
  res.cut_length = cut_length(g, ws.sides);
  const std::size_t nf = g.size();
  res.side.resize(nf);
  for (std::uint32_t f = 0; f < nf; ++f) res.side[f] = ws.sides(f);
  if (std::find(res.side.begin(), res.side.end(), 1 - res.side.front()) == res.side.end())
    return finish(StrokeCutStatus::not_separating, "the cut left one side empty");
  if (opt.make_parts) split(res);
  res.timings.split_ms = ms(t5, Clock::now());
  progress.report("split", 1.0);
  return finish(StrokeCutStatus::cut, "");
}

void StrokeCutter::split(StrokeCutResult& r) const {
  if (r.side.size() != d_->graph.size())
    throw Error(ErrorCategory::invalid_argument, "stroke cut: split() needs the side of every face (a cut's result)");
  internal::cutting::split_parts(d_->mesh, r.side, r.parts, r.boundary_loops);
}

std::vector<std::array<double, 3>> project_screen_stroke(const StrokeCutter& cutter, const Camera& c,
                                                         const std::vector<std::array<double, 2>>& screen) {
  using namespace internal;
  if (c.width <= 0 || c.height <= 0 || !(c.fov_y_degrees > 0 && c.fov_y_degrees < 180))
    throw Error(ErrorCategory::invalid_argument, "project_screen_stroke: a bad camera (size or field of view)");
  V3 fwd = sub3(c.target, c.eye);
  const double lf = norm3(fwd);
  if (!(lf > 0)) throw Error(ErrorCategory::invalid_argument, "project_screen_stroke: the camera's eye is its target");
  for (auto& x : fwd) x /= lf;
  V3 right = cross3(fwd, c.up);
  const double lr = norm3(right);
  if (!(lr > 0))
    throw Error(ErrorCategory::invalid_argument, "project_screen_stroke: the camera's up is along its view");
  for (auto& x : right) x /= lr;
  const V3 up = cross3(right, fwd);
  const double t = std::tan(0.5 * c.fov_y_degrees * 3.14159265358979323846 / 180);
  const double aspect = static_cast<double>(c.width) / c.height;
  std::vector<std::array<double, 3>> out;
  for (const auto& s : screen) {
    const double x = (2 * (s[0] + 0.5) / c.width - 1) * t * aspect, y = (1 - 2 * (s[1] + 0.5) / c.height) * t;
    const V3 dir{fwd[0] + x * right[0] + y * up[0], fwd[1] + x * right[1] + y * up[1],
                 fwd[2] + x * right[2] + y * up[2]};
    std::array<double, 3> hit;
    if (cutter.cast(c.eye, dir, hit)) out.push_back(hit);
  }
  return out;
}

}  // namespace graft
