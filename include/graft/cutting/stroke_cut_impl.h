// SPDX-License-Identifier: GPL-3.0-or-later
// Definitions for stroke_cut.h. Compiled once into graft::instances (src/instances/cutting.cpp).
#pragma once

#include <graft/core/internal/vec3.h>
#include <graft/core/error.h>
#include <graft/cutting/stroke_cut.h>

#include <Eigen/Dense>
#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/boost/graph/Euler_operations.h>
#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/boykov_kolmogorov_max_flow.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>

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
constexpr std::uint32_t cut_none = std::numeric_limits<std::uint32_t>::max();
}  // namespace internal

struct StrokeCutter::Data {
  using Primitive = CGAL::AABB_face_graph_triangle_primitive<SurfaceMesh>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
  SurfaceMesh mesh;
  std::vector<SurfaceMesh::Face_index> face;            // by dense index
  std::vector<std::array<std::uint32_t, 3>> neighbour;  // across each of the face's halfedges
  std::vector<std::array<double, 3>> edge_length;
  std::vector<std::array<internal::V3, 3>> edge_mid;
  std::vector<internal::V3> centroid, normal;
  double mean_edge = 0, diagonal = 0;
  Tree tree;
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
  const std::size_t nf = m.number_of_faces();
  d.face.reserve(nf);
  for (auto f : m.faces()) d.face.push_back(f);
  d.neighbour.assign(nf, {cut_none, cut_none, cut_none});
  d.edge_length.resize(nf);
  d.edge_mid.resize(nf);
  d.centroid.resize(nf);
  d.normal.resize(nf);
  auto P = [&](SurfaceMesh::Vertex_index v) {
    const auto& p = m.point(v);
    return V3{p.x(), p.y(), p.z()};
  };
  double total = 0;
  std::size_t edges = 0;
  V3 lo = P(*m.vertices().begin()), hi = lo;
  for (auto v : m.vertices())
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], P(v)[k]), hi[k] = std::max(hi[k], P(v)[k]);
  d.diagonal = norm3(sub3(hi, lo));
  for (std::size_t i = 0; i < nf; ++i) {
    auto h = m.halfedge(d.face[i]);
    V3 c{0, 0, 0};
    std::array<V3, 3> corner;
    for (int k = 0; k < 3; ++k, h = m.next(h)) {
      corner[k] = P(m.source(h));
      const V3 a = P(m.source(h)), b = P(m.target(h));
      d.edge_length[i][k] = norm3(sub3(b, a));
      d.edge_mid[i][k] = {0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])};
      total += d.edge_length[i][k], ++edges;
      const auto o = m.opposite(h);
      if (!m.is_border(o)) d.neighbour[i][k] = static_cast<std::uint32_t>(m.face(o).idx());
      for (int j = 0; j < 3; ++j) c[j] += a[j] / 3;
    }
    d.centroid[i] = c;
    const V3 n = cross3(sub3(corner[1], corner[0]), sub3(corner[2], corner[0]));
    const double l = norm3(n);
    d.normal[i] = l > 0 ? V3{n[0] / l, n[1] / l, n[2] / l} : V3{0, 0, 0};
  }
  d.mean_edge = total / static_cast<double>(edges);
  if (!(d.mean_edge > 0) || !std::isfinite(d.mean_edge))
    throw Error(ErrorCategory::invalid_mesh, "stroke cut: the mesh's edges have no length (or NaN points)");
  d.tree.rebuild(faces(m).first, faces(m).second, m);
  d.tree.accelerate_distance_queries();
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
  const SurfaceMesh& m = d.mesh;
  const std::size_t nf = d.face.size();
  Progress progress(opt.progress);
  StrokeCutResult res;
  auto finish = [&](StrokeCutStatus s, std::string msg) {
    res.status = s;
    res.message = std::move(msg);
    res.timings.total_ms = ms(t0, Clock::now());
    return res;
  };
  auto adjacent = [&](std::uint32_t a, std::uint32_t b) {
    return d.neighbour[a][0] == b || d.neighbour[a][1] == b || d.neighbour[a][2] == b;
  };

  // 1. The stroke's faces: samples every half edge length, projected; the longest run of
  // consecutive edge-adjacent faces (a corner-adjacent step gets the face between).
  const double max_d = opt.max_distance > 0 ? opt.max_distance : 0.02 * d.diagonal;
  std::vector<std::uint32_t> samples;  // cut_none: off the surface
  auto project = [&](const V3& p) {
    const auto cp = d.tree.closest_point_and_primitive(Point_3(p[0], p[1], p[2]));
    const double dist = std::sqrt(CGAL::squared_distance(cp.first, Point_3(p[0], p[1], p[2])));
    samples.push_back(dist <= max_d ? static_cast<std::uint32_t>(cp.second.idx()) : cut_none);
  };
  for (std::size_t i = 0; i < stroke.size(); ++i) {
    if (i > 0) {
      const V3 a = stroke[i - 1], b = stroke[i];
      const int steps = static_cast<int>(std::min(100000.0, std::ceil(norm3(sub3(b, a)) / (0.5 * d.mean_edge))));
      for (int s = 1; s < steps; ++s) {
        const double t = static_cast<double>(s) / steps;
        project({a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])});
      }
    }
    project(stroke[i]);
  }
  if (std::all_of(samples.begin(), samples.end(), [](std::uint32_t f) { return f == cut_none; }))
    return finish(StrokeCutStatus::stroke_off_surface, "no stroke point lies on or near the surface");
  std::vector<std::uint32_t> best, run;
  std::vector<char> in_run(nf, 0), seen_mark(nf, 0);
  auto close_run = [&] {
    if (run.size() > best.size()) best = run;
    for (auto f : run) in_run[f] = 0;
    run.clear();
  };
  auto push = [&](std::uint32_t f) { run.push_back(f), in_run[f] = 1; };
  for (auto f : samples) {
    if (f == cut_none) {
      close_run();
      continue;
    }
    if (!run.empty() && f == run.back()) continue;
    if (in_run[f]) {
      // Back onto the run: a jitter of the last few faces trims the run back to f; a stroke
      // that really turns back on itself starts a new run.
      const auto at = std::find(run.end() - std::min<std::ptrdiff_t>(4, run.size()), run.end(), f);
      if (at != run.end()) {
        for (auto it = at + 1; it != run.end(); ++it) in_run[*it] = 0;
        run.erase(at + 1, run.end());
      } else {
        close_run();
        push(f);
      }
      continue;
    }
    if (run.empty() || adjacent(run.back(), f)) {
      push(f);
      continue;
    }
    // A jump: join the two faces by the fewest faces between them (breadth first, at most
    // 8 faces between, not through the run), or start a new run.
    std::vector<std::uint32_t> path;
    {
      std::vector<std::pair<std::uint32_t, std::uint32_t>> seen{{run.back(), cut_none}};  // (face, parent index)
      seen_mark[run.back()] = 1;
      for (std::size_t i = 0, depth_end = 1, depth = 0; i < seen.size(); ++i) {
        if (i == depth_end) ++depth, depth_end = seen.size();
        if (depth >= 9) break;
        for (auto g : d.neighbour[seen[i].first]) {
          if (g == cut_none || in_run[g] || seen_mark[g]) continue;
          seen_mark[g] = 1;
          seen.push_back({g, static_cast<std::uint32_t>(i)});
          if (g == f) {
            for (std::uint32_t k = static_cast<std::uint32_t>(seen.size() - 1); k != 0; k = seen[k].second)
              path.push_back(seen[k].first);
            std::reverse(path.begin(), path.end());
            break;
          }
        }
        if (!path.empty()) break;
      }
      for (const auto& x : seen) seen_mark[x.first] = 0;
    }
    if (path.empty()) {
      close_run();
      push(f);
    } else {
      for (auto g : path) push(g);
    }
  }
  close_run();
  const std::vector<std::uint32_t>& S = best;
  for (auto f : S) res.stroke_faces.push_back(f);
  const auto t1 = Clock::now();
  res.timings.stroke_ms = ms(t0, t1);
  if (S.size() < 3)
    return finish(StrokeCutStatus::stroke_too_short, "the stroke covers fewer than three faces in a row");
  if (!progress.report("stroke", 1.0)) return finish(StrokeCutStatus::cancelled, "cancelled");

  // 2. Loop completion: Dijkstra from S's last face to its first, around the surface.
  V3 v{0, 0, 0};
  for (auto f : S)
    for (int k = 0; k < 3; ++k) v[k] += d.normal[f][k];
  const double lv = norm3(v);
  if (lv > 0)
    for (auto& c : v) c /= lv;
  double cos_alpha = 1;
  for (auto f : S) cos_alpha = std::min(cos_alpha, dot3(d.normal[f], v));
  std::vector<std::uint32_t> probe;  // up to 16 stroke faces, evenly spread, for the ID term
  for (std::size_t i = 0; i < std::min<std::size_t>(16, S.size()); ++i)
    probe.push_back(S[i * S.size() / std::min<std::size_t>(16, S.size())]);
  // The stroke's two banks (the faces beside it, left and right of its drawing direction)
  // grow over the surface, the stroke a wall between them, each face joining the nearer bank:
  // the two regions meet along the stroke and along its continuation round the limb. The
  // loop is sought near that meeting line, so it goes round, not back beside the stroke.
  std::vector<char> on_stroke(nf, 0);
  for (auto f : S) on_stroke[f] = 1;
  std::vector<int> bank(nf, -1);
  std::vector<double> bank_distance(nf, std::numeric_limits<double>::infinity());  // from the stroke's side
  double stroke_length = 0;
  {
    std::vector<double>& dist = bank_distance;
    using Item = std::pair<double, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
    for (std::size_t i = 0; i < S.size(); ++i) {
      const std::uint32_t s0 = S[i > 0 ? i - 1 : 0], s1 = S[i + 1 < S.size() ? i + 1 : i];
      const V3 left = cross3(d.normal[S[i]], sub3(d.centroid[s1], d.centroid[s0]));
      for (auto g : d.neighbour[S[i]]) {
        if (g == cut_none || on_stroke[g] || bank[g] >= 0) continue;
        bank[g] = dot3(sub3(d.centroid[g], d.centroid[S[i]]), left) > 0 ? 0 : 1;
        dist[g] = 0;
        q.push({0.0, g});
      }
    }
    // Far enough to meet round a limb up to six times the stroke's length around; farther faces
    // stay unlabelled (the stroke's sides are decided near it).
    for (std::size_t i = 1; i < S.size(); ++i) stroke_length += norm3(sub3(d.centroid[S[i]], d.centroid[S[i - 1]]));
    const double reach = std::max(6 * stroke_length, 10 * d.mean_edge);
    while (!q.empty()) {
      const auto [c, f] = q.top();
      q.pop();
      if (c > dist[f]) continue;
      for (auto g : d.neighbour[f]) {
        if (g == cut_none || on_stroke[g]) continue;
        const double nc = c + norm3(sub3(d.centroid[g], d.centroid[f]));
        if (nc > reach) continue;
        if (nc < dist[g] || (nc == dist[g] && bank[f] < bank[g])) dist[g] = nc, bank[g] = bank[f], q.push({nc, g});
      }
    }
  }
  const double vote_scale = std::max(stroke_length, 2 * d.mean_edge);
  // The corridor: within two rings of where the banks' regions meet.
  std::vector<int> near_meeting(nf, -1);
  {
    std::vector<std::uint32_t> queue;
    for (std::uint32_t f = 0; f < nf; ++f) {
      if (on_stroke[f]) continue;
      for (auto g : d.neighbour[f])
        if (g != cut_none && !on_stroke[g] && bank[f] >= 0 && bank[g] >= 0 && bank[g] != bank[f]) {
          near_meeting[f] = 0, queue.push_back(f);
          break;
        }
    }
    for (std::size_t i = 0; i < queue.size(); ++i)
      if (near_meeting[queue[i]] < 2)
        for (auto g : d.neighbour[queue[i]])
          if (g != cut_none && near_meeting[g] < 0) near_meeting[g] = near_meeting[queue[i]] + 1, queue.push_back(g);
  }
  // Two tries: the paper's loop completion anywhere, then (if its loop does not separate the
  // stroke's two sides) within the corridor along the banks' meeting line.
  std::vector<int> ring, piece_side;
  std::vector<std::uint32_t> band, piece;
  std::vector<std::size_t> piece_size;
  const double h = d.mean_edge;
  std::vector<double> face_term(nf, -1.0);  // ID + ND of each face, when first needed
  std::pair<StrokeCutStatus, std::string> failure{StrokeCutStatus::no_loop, ""};
  // A third way round: the section of the surface by the plane of the stroke (a stroke drawn on
  // a screen across a limb lies in a plane through the eye). The faces that plane crosses, and
  // one ring more, are a corridor like the banks' one (among the faces the banks reached). Only
  // for a stroke of three or more points that is not straight (otherwise it has no plane).
  std::vector<char> near_plane;
  {
    std::vector<V3> pts(stroke.begin(), stroke.end());
    if (pts.size() >= 3) {
      V3 c{0, 0, 0};
      for (const auto& p : pts)
        for (int k = 0; k < 3; ++k) c[k] += p[k] / static_cast<double>(pts.size());
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (const auto& p : pts) {
        const Eigen::Vector3d q(p[0] - c[0], p[1] - c[1], p[2] - c[2]);
        cov += q * q.transpose();
      }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
      const auto ev = es.eigenvalues();  // ascending
      if (ev[2] > 0 && ev[1] > 0.01 * ev[2] && ev[0] < 0.01 * ev[1]) {
        const Eigen::Vector3d n = es.eigenvectors().col(0);
        near_plane.assign(nf, 0);
        std::vector<std::uint32_t> crossed;
        for (std::uint32_t f = 0; f < nf; ++f) {
          // Only where the banks reached (as far round as a loop is looked for).
          if (bank[f] < 0 && !on_stroke[f]) continue;
          bool below = false, above = false;
          for (auto vd : CGAL::vertices_around_face(m.halfedge(d.face[f]), m)) {
            const auto& q = m.point(vd);
            const double s = n[0] * (q.x() - c[0]) + n[1] * (q.y() - c[1]) + n[2] * (q.z() - c[2]);
            below = below || s <= 0, above = above || s >= 0;
          }
          if (below && above) near_plane[f] = 1, crossed.push_back(f);
        }
        for (auto f : crossed)
          for (auto g : d.neighbour[f])
            if (g != cut_none) near_plane[g] = 1;
      }
    }
  }
  auto loop_length = [&] {
    double len = 0;
    for (std::size_t i = 0; i < res.loop_faces.size(); ++i)
      len += norm3(sub3(d.centroid[res.loop_faces[i]], d.centroid[res.loop_faces[(i + 1) % res.loop_faces.size()]]));
    return len;
  };
  // mode 0: the paper's loop completion anywhere; 1: along the banks' meeting line; 2: along
  // the stroke's plane. True when the loop found separates the stroke's two sides.
  bool stop = false;  // cancelled
  // With `loop_only`, stops once the loop is found (res.loop_faces), before the band and sides.
  auto complete_loop = [&](int mode, bool loop_only = false) -> bool {
    if (stop) return false;
    const bool use_corridor = mode != 0;
    std::vector<char> blocked(nf, 0);
    for (std::uint32_t f = 0; f < nf; ++f)
      blocked[f] = !on_stroke[f] && (mode == 1 ? near_meeting[f] < 0 : mode == 2 ? !near_plane[f] : false);
    for (std::size_t i = 1; i + 1 < S.size(); ++i) {
      blocked[S[i]] = 1;
      // The faces along the stroke's middle, too: the loop must go around, not back beside it.
      if (i >= 2 && i + 2 < S.size())
        for (auto g : d.neighbour[S[i]])
          if (g != cut_none) blocked[g] = 1;
    }
    blocked[S.front()] = blocked[S.back()] = 0;
    std::vector<double> cost(nf, std::numeric_limits<double>::infinity());
    std::vector<std::uint32_t> from(nf, cut_none);
    using Item = std::pair<double, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
    cost[S.back()] = 0;
    heap.push({0.0, S.back()});
    while (!heap.empty()) {
      const auto [c, f] = heap.top();
      heap.pop();
      if (c > cost[f]) continue;
      if (f == S.front()) break;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t g = d.neighbour[f][k];
        if (g == cut_none || blocked[g] || (f == S.back() && g == S[S.size() - 2])) continue;
        const double step =
            (norm3(sub3(d.edge_mid[f][k], d.centroid[f])) + norm3(sub3(d.centroid[g], d.edge_mid[f][k]))) / h;
        // The paper's sum over the stroke's faces of 1 / distance, in units of h, estimated
        // from the probes.
        // Both terms depend on g alone: computed once per face (a face is reached up to 3 times).
        double& id_nd = face_term[g];
        if (id_nd < 0) {
          double id = 0;
          for (auto s : probe) id += h / std::max(h, norm3(sub3(d.centroid[s], d.centroid[g])));
          id *= static_cast<double>(S.size()) / static_cast<double>(probe.size());
          const double ng = dot3(d.normal[g], v);
          const double nd = ng >= cos_alpha ? 1.0 : (ng + 1) / (cos_alpha + 1);
          id_nd = opt.inverse_distance_weight * id + opt.normal_weight * nd;
        }
        // In the corridor the way round is given: the shortest path along it.
        const double nc = c + step + (use_corridor ? 0.0 : id_nd);
        if (nc < cost[g]) cost[g] = nc, from[g] = f, heap.push({nc, g});
      }
    }
    if (from[S.front()] == cut_none) {
      if (mode == 0) failure = {StrokeCutStatus::no_loop, "the stroke's ends cannot be joined around the surface"};
      return false;
    }
    res.loop_faces.clear();
    for (auto f : S) res.loop_faces.push_back(f);
    for (std::uint32_t f = from[S.front()]; f != S.back(); f = from[f]) res.loop_faces.push_back(f);
    if (!progress.report("loop", 1.0)) {
      stop = true;
      return false;
    }
    if (loop_only) return true;

    // 3. The fuzzy band and the two sides: the loop widened by `width` rings; the rest of the
    // mesh in connected pieces, each voting for a side below. A band that
    // would swallow a side (a short limb) is narrowed until both sides keep faces.
    for (int width = opt.width; width >= 1; --width) {
      ring.assign(nf, -1);
      band.clear();
      for (auto f : res.loop_faces) ring[f] = 0, band.push_back(f);
      for (std::size_t i = 0; i < band.size(); ++i) {
        const std::uint32_t f = band[i];
        if (ring[f] >= width) continue;
        for (auto g : d.neighbour[f])
          if (g != cut_none && ring[g] < 0) ring[g] = ring[f] + 1, band.push_back(g);
      }
      piece.assign(nf, cut_none);
      piece_size.clear();
      for (std::uint32_t f = 0; f < nf; ++f) {
        if (ring[f] >= 0 || piece[f] != cut_none) continue;
        const std::uint32_t id = static_cast<std::uint32_t>(piece_size.size());
        std::vector<std::uint32_t> stack{f};
        piece[f] = id;
        std::size_t size = 0;
        while (!stack.empty()) {
          const std::uint32_t x = stack.back();
          stack.pop_back();
          ++size;
          for (auto g : d.neighbour[x])
            if (g != cut_none && ring[g] < 0 && piece[g] == cut_none) piece[g] = id, stack.push_back(g);
        }
        piece_size.push_back(size);
      }
      if (piece_size.size() >= 2) break;
    }
    if (piece_size.size() < 2) {
      failure = {StrokeCutStatus::not_separating, "the completed loop (" + std::to_string(res.loop_faces.size()) +
                                                      " faces) does not cut the surface in two"};
      return false;
    }
    // Each piece goes to the side of the bank most of its faces joined (part 0: the left bank).
    // A loop that came back beside the stroke instead of going round leaves both banks' faces
    // mixed in one piece: then the second try, along the banks' meeting line.
    std::vector<double> vote(piece_size.size(), 0.0), labelled(piece_size.size(), 0.0);
    for (std::uint32_t f = 0; f < nf; ++f)
      if (piece[f] != cut_none && bank[f] >= 0) {
        // Near the stroke a bank says which side a face is on; farther round, a bank that grew
        // past the stroke's ends says little: the vote fades with the distance from the stroke.
        const double x = bank_distance[f] / vote_scale, w = std::exp(-x * x);
        vote[piece[f]] += bank[f] == 0 ? w : -w, labelled[piece[f]] += w;
      }
    piece_side.assign(piece_size.size(), 0);
    bool sides[2] = {false, false};
    double agree = 0, total = 0;
    for (std::size_t i = 0; i < piece_size.size(); ++i) {
      piece_side[i] = vote[i] >= 0 ? 0 : 1, sides[piece_side[i]] = true;
      agree += std::abs(vote[i]), total += labelled[i];
    }
    if (!sides[0] || !sides[1] || agree < 0.6 * total) {
      failure = {StrokeCutStatus::not_separating, "the completed loop does not separate the two sides of the stroke"};
      return false;
    }
    return true;
  };
  // The paper's loop, or the banks' one; then the plane's, kept when it is clearly shorter (the
  // paper's loop can go round a larger part than the one the stroke crosses).
  // The plane's loop is first only found (a search within its corridor); the band and sides are
  // made for it only when it is the shorter.
  int mode = complete_loop(0) ? 0 : complete_loop(1) ? 1 : -1;
  if (!near_plane.empty()) {
    const double used = mode >= 0 ? loop_length() : std::numeric_limits<double>::infinity();
    const std::vector<std::size_t> kept = res.loop_faces;
    if (complete_loop(2, true) && loop_length() <= used) {
      if (complete_loop(2)) mode = 2;
      else if (mode >= 0) complete_loop(mode);  // back to the loop chosen, band and sides
    } else {
      res.loop_faces = kept;  // only the loop was replaced
    }
  }
  if (stop) return finish(StrokeCutStatus::cancelled, "cancelled");
  const bool separated = mode >= 0;
  if (!separated) return finish(failure.first, failure.second);
  res.loop_way = mode;
  const auto t2 = Clock::now();
  res.timings.loop_ms = ms(t1, t2);
  res.band_faces = band.size();

  // 4. The min cut of the band's face graph.
  std::vector<std::uint32_t> node(nf, cut_none);
  for (std::uint32_t i = 0; i < band.size(); ++i) node[band[i]] = i;
  auto concavity = [&](std::uint32_t f, int k) {
    const std::uint32_t g = d.neighbour[f][k];
    const double a = 1 - std::clamp(dot3(d.normal[f], d.normal[g]), -1.0, 1.0);
    const bool concave = dot3(sub3(d.centroid[g], d.centroid[f]), d.normal[f]) > 0;
    return concave ? a : 0.1 * a;
  };
  double mean_conc = 0;
  std::size_t band_edges = 0;
  for (auto f : band)
    for (int k = 0; k < 3; ++k)
      if (d.neighbour[f][k] != cut_none) mean_conc += concavity(f, k), ++band_edges;
  mean_conc = band_edges ? std::max(mean_conc / static_cast<double>(band_edges), 1e-12) : 1.0;
  // How far each band edge's concavity is above three times the band's mean: only edges well
  // above the band's typical bend count as creases (mesh noise does not make the cut zig-zag).
  std::vector<std::array<double, 3>> crease(band.size(), {0.0, 0.0, 0.0});
  bool creased = false;  // any band edge counts as a crease (else the crease cut is the shortest)
  for (std::size_t i = 0; i < band.size(); ++i)
    for (int k = 0; k < 3; ++k)
      if (d.neighbour[band[i]][k] != cut_none) {
        crease[i][k] = std::max(0.0, concavity(band[i], k) / mean_conc - 3.0);
        creased = creased || crease[i][k] > 0;
      }
  using Traits = boost::adjacency_list_traits<boost::vecS, boost::vecS, boost::directedS>;
  struct EdgeProp {
    double capacity = 0, residual = 0;
    Traits::edge_descriptor reverse;
  };
  struct VertexProp {
    boost::default_color_type color = boost::white_color;
    double distance = 0;
    Traits::edge_descriptor predecessor;
  };
  using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::directedS, VertexProp, EdgeProp>;
  const std::size_t nb = band.size();
  // The band's face graph, built once; its capacities are set for each cut made on it.
  Graph g(nb + 2);
  const std::size_t source = nb, sink = nb + 1;
  struct Link {
    Traits::edge_descriptor e, r;
    std::uint32_t i;  // band index
    int k;
  };
  std::vector<Link> links;  // between two band faces
  std::vector<std::pair<Traits::edge_descriptor, Traits::edge_descriptor>> terminal(nb);  // from the source, to the sink
  auto add = [&](std::size_t a, std::size_t b) {
    const auto e = boost::add_edge(a, b, g).first, r = boost::add_edge(b, a, g).first;
    g[e].reverse = r, g[r].reverse = e;
    return std::make_pair(e, r);
  };
  for (std::uint32_t i = 0; i < nb; ++i)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t o = d.neighbour[band[i]][k];
      if (o != cut_none && node[o] != cut_none && node[o] > i) {
        const auto er = add(i, node[o]);
        links.push_back({er.first, er.second, i, k});
      }
    }
  for (std::uint32_t i = 0; i < nb; ++i) terminal[i] = {add(source, i).first, add(i, sink).first};
  // The band's min cut with the given crease weight: the side of each band face (by band
  // index) and the cut's length.
  auto band_cut = [&](double crease_weight, std::vector<int>& side_of) {
    auto capacity = [&](std::uint32_t i, int k) {
      return d.edge_length[band[i]][k] / h / (1.0 + crease_weight * crease[i][k]);
    };
    for (const auto& l : links) g[l.e].capacity = g[l.r].capacity = capacity(l.i, l.k);
    for (std::uint32_t i = 0; i < nb; ++i) {
      double to_side[2] = {0, 0};
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t o = d.neighbour[band[i]][k];
        if (o != cut_none && node[o] == cut_none) to_side[piece_side[piece[o]]] += capacity(i, k);
      }
      g[terminal[i].first].capacity = to_side[0];
      g[terminal[i].second].capacity = to_side[1];
    }
    boost::boykov_kolmogorov_max_flow(g, get(&EdgeProp::capacity, g), get(&EdgeProp::residual, g),
                                      get(&EdgeProp::reverse, g), get(&VertexProp::predecessor, g),
                                      get(&VertexProp::color, g), get(&VertexProp::distance, g),
                                      get(boost::vertex_index, g), source, sink);
    side_of.assign(nb, 0);
    for (std::uint32_t i = 0; i < nb; ++i) side_of[i] = g[i].color == boost::black_color ? 0 : 1;  // black: from the source
    double length = 0;
    for (std::uint32_t i = 0; i < nb; ++i)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t o = d.neighbour[band[i]][k];
        if (o == cut_none) continue;
        const int other = node[o] != cut_none ? side_of[node[o]] : piece_side[piece[o]];
        if (other != side_of[i] && (node[o] == cut_none || node[o] > i)) length += d.edge_length[band[i]][k];
      }
    return length;
  };
  // The cut along the creases, unless it is clearly longer than the shortest cut in the band: a
  // crease is followed where that costs little length, not round a detour.
  std::vector<int> band_side, shortest_side;
  const double crease_cut = band_cut(opt.crease_weight, band_side);
  if (opt.crease_weight > 0 && creased) {
    const double shortest = band_cut(0.0, shortest_side);
    if (crease_cut > (1 + opt.crease_detour) * shortest) band_side.swap(shortest_side);
  }
  std::vector<int> label(nf, 0);
  std::vector<char> free_face(nf, 0);
  for (std::uint32_t f = 0; f < nf; ++f) {
    if (node[f] != cut_none) {
      label[f] = band_side[node[f]];
      free_face[f] = 1;
    } else {
      label[f] = piece_side[piece[f]];
    }
  }
  const auto t4 = Clock::now();
  res.timings.cut_ms = ms(t2, t4);
  if (!progress.report("cut", 1.0)) return finish(StrokeCutStatus::cancelled, "cancelled");

  // 5. Smoothing: a band face with two or three neighbours on the other side changes sides.
  for (int pass = 0; pass < opt.smoothing_passes; ++pass) {
    std::vector<std::uint32_t> flip;
    for (auto f : band) {
      int other = 0;
      for (auto o : d.neighbour[f]) other += o != cut_none && label[o] != label[f];
      if (other >= 2) flip.push_back(f);
    }
    if (flip.empty()) break;
    for (auto f : flip) label[f] = 1 - label[f];
  }
  // Pinched vertices (both sides meet there in more than two runs): the smaller side's faces
  // around the vertex move over, so that each part is manifold there.
  std::vector<SurfaceMesh::Vertex_index> band_vertices;  // only they can be pinched
  for (auto f : band)
    for (auto vtx : CGAL::vertices_around_face(m.halfedge(d.face[f]), m)) band_vertices.push_back(vtx);
  std::sort(band_vertices.begin(), band_vertices.end());
  band_vertices.erase(std::unique(band_vertices.begin(), band_vertices.end()), band_vertices.end());
  for (int round = 0; round < 16; ++round) {
    bool changed = false;
    for (auto vtx : band_vertices) {
      std::vector<std::uint32_t> fan;
      for (auto f : CGAL::faces_around_target(m.halfedge(vtx), m))
        fan.push_back(f == SurfaceMesh::null_face() ? cut_none : static_cast<std::uint32_t>(f.idx()));
      int changes = 0, count[2] = {0, 0};
      for (std::size_t i = 0; i < fan.size(); ++i) {
        const std::uint32_t a = fan[i], b = fan[(i + 1) % fan.size()];
        if (a != cut_none) ++count[label[a]];
        if (a != cut_none && b != cut_none && label[a] != label[b]) ++changes;
      }
      // Round an inner vertex the sides change an even number of times; two is one cut
      // through it. At a border vertex the fan is open: one change is a cut, two a pinch.
      const bool open_fan = std::find(fan.begin(), fan.end(), cut_none) != fan.end();
      if (changes <= (open_fan ? 1 : 2)) continue;
      int minority = count[0] < count[1] ? 0 : 1;
      bool movable = true;
      for (auto f : fan)
        if (f != cut_none && label[f] == minority && !free_face[f]) movable = false;
      if (!movable) minority = 1 - minority;
      for (auto f : fan)
        if (f != cut_none && label[f] == minority && free_face[f]) label[f] = 1 - minority, changed = true;
    }
    if (!changed) break;
  }
  const auto t5 = Clock::now();
  res.timings.smooth_ms = ms(t4, t5);

  // 6. The split.
  res.side.assign(label.begin(), label.end());
  for (std::uint32_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t o = d.neighbour[f][k];
      if (o != cut_none && o > f && label[o] != label[f]) res.cut_length += d.edge_length[f][k];
    }
  std::size_t count[2] = {0, 0};
  for (auto l : label) ++count[l];
  const int big = count[0] >= count[1] ? 0 : 1;
  for (int s = 0; s < 2; ++s) {
    SurfaceMesh& part = res.parts[s];
    if (s == big) {  // the mesh without the other side's faces: cheaper than building it anew
      part = m;
      for (std::uint32_t f = 0; f < nf; ++f)
        if (label[f] != s) CGAL::Euler::remove_face(part.halfedge(d.face[f]), part);
      part.collect_garbage();
    }
    std::vector<SurfaceMesh::Vertex_index> map(s == big ? 0 : m.number_of_vertices(), SurfaceMesh::null_vertex());
    for (std::uint32_t f = 0; f < nf && s != big; ++f) {
      if (label[f] != s) continue;
      std::array<SurfaceMesh::Vertex_index, 3> tri;
      int k = 0;
      for (auto vtx : CGAL::vertices_around_face(m.halfedge(d.face[f]), m)) {
        auto& nv = map[vtx.idx()];
        if (nv == SurfaceMesh::null_vertex()) nv = part.add_vertex(m.point(vtx));
        tri[k++] = nv;
      }
      if (part.add_face(tri[0], tri[1], tri[2]) == SurfaceMesh::null_face())
        throw Error(ErrorCategory::internal, "stroke cut: a part came out non-manifold",
                    "please report this mesh and stroke");
    }
    std::vector<char> seen(part.number_of_halfedges(), 0);
    for (auto hh : part.halfedges()) {
      if (!part.is_border(hh) || seen[hh.idx()]) continue;
      ++res.boundary_loops[s];
      for (auto x : CGAL::halfedges_around_face(hh, part)) seen[x.idx()] = 1;
    }
  }
  if (res.parts[0].is_empty() || res.parts[1].is_empty())
    return finish(StrokeCutStatus::not_separating, "the cut left one side empty");
  res.timings.split_ms = ms(t5, Clock::now());
  progress.report("split", 1.0);
  return finish(StrokeCutStatus::cut, "");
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
