// SPDX-License-Identifier: GPL-3.0-or-later
// Hole filling, restoration and rigid deformation (repair.h).
#include <graft/applications/repair.h>
#include <graft/applications/rim_patch.h>
#include <graft/core/error.h>
#include <graft/core/internal/soup_mesh.h>
#include <graft/core/internal/timing.h>
#include <graft/core/mesh_report.h>
#include <graft/core/selection.h>
#include <graft/core/transform_mesh.h>
#include <graft/registration/align.h>
#include <graft/registration/kd_tree.h>

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace graft {
namespace {

std::array<double, 3> centroid(const SurfaceMesh& m, SurfaceMesh::Face_index f) {
  std::array<double, 3> c{0, 0, 0};
  int n = 0;
  for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) {
    for (int k = 0; k < 3; ++k) c[k] += m.point(v)[k];
    ++n;
  }
  for (auto& x : c) x /= std::max(n, 1);
  return c;
}

bool in_box(const std::array<double, 3>& p, const std::array<double, 6>& b) {
  return p[0] >= b[0] && p[0] <= b[3] && p[1] >= b[1] && p[1] <= b[4] && p[2] >= b[2] && p[2] <= b[5];
}

double diagonal_of(const std::array<double, 6>& b) {
  return std::sqrt((b[3] - b[0]) * (b[3] - b[0]) + (b[4] - b[1]) * (b[4] - b[1]) + (b[5] - b[2]) * (b[5] - b[2]));
}

double shortest_side(const std::array<double, 6>& b) { return std::min({b[3] - b[0], b[4] - b[1], b[5] - b[2]}); }

// The largest of `value` over the corners of face f.
template <class F>
double worst_corner(const SurfaceMesh& m, SurfaceMesh::Face_index f, F&& value) {
  double w = -std::numeric_limits<double>::infinity();
  for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) {
    const auto& p = m.point(v);
    w = std::max(w, value(std::array<double, 3>{p.x(), p.y(), p.z()}));
  }
  return w;
}

// The border vertices of `m` (a hole's rim) farther than `clear` inside `region`'s sides.
std::vector<KdTree::Point> rim_points(const SurfaceMesh& m, const std::array<double, 6>& region, double clear) {
  std::array<double, 6> inner = region;
  for (int k = 0; k < 3; ++k) inner[k] += clear, inner[k + 3] -= clear;
  std::vector<KdTree::Point> rim;
  for (auto h : m.halfedges())
    if (m.is_border(h)) {
      const auto& p = m.point(m.target(h));
      if (in_box({p.x(), p.y(), p.z()}, inner)) rim.push_back({p.x(), p.y(), p.z()});
    }
  return rim;
}

// The input's constraints: faces whose corners are all outside the box or within `band` of a
// side (whole faces: a long face reaching into the box is not constrained). With a hole's rim
// (`rim`, from rim_points; hole filling), every face whose corners are all farther than
// `clear` from it is constrained instead, wherever it is: the composition replaces only a ring
// round the hole and the hole, and is free to cut the input in that ring all round (a cut that
// missed the input near the rim would leave the rim open).
std::vector<std::size_t> input_constraints(const SurfaceMesh& m, const std::array<double, 6>& b,
                                           const std::vector<KdTree::Point>& rim, double band, double clear) {
  const KdTree tree(rim, false);
  std::vector<std::size_t> keep;
  for (auto f : m.faces()) {
    bool keep_it = false;
    if (!rim.empty()) {
      keep_it = worst_corner(m, f, [&](const std::array<double, 3>& c) {
                  double d2 = 0;
                  return tree.nearest(c, clear * clear, d2) == KdTree::none ? 0.0 : 1.0;
                }) == 0;
    } else {
      const double depth = worst_corner(m, f, [&](const std::array<double, 3>& c) {
        double d = std::numeric_limits<double>::infinity();
        for (int k = 0; k < 3; ++k) d = std::min({d, c[k] - b[k], b[k + 3] - c[k]});
        return d;  // negative outside the box
      });
      keep_it = depth < band;
    }
    if (keep_it) keep.push_back(f.idx());
  }
  return keep;
}

// The distance (model units) from each voxel of `g` to the nearest voxel `input`'s surface
// meets (the distance transform of the query's rasterization).
std::vector<double> surface_distance(const SurfaceMesh& input, const VoxelGrid& g) {
  const OccupancyGrid occ = rasterize_occupancy(input, g);
  std::vector<char> seed(g.size(), 0);
  for (std::uint32_t z = 0; z < g.dims[2]; ++z)
    for (std::uint32_t y = 0; y < g.dims[1]; ++y)
      for (std::uint32_t x = 0; x < g.dims[0]; ++x) seed[g.index(x, y, z)] = occ.test(x, y, z);
  std::vector<double> dist = squared_distance_transform(g, seed);
  for (auto& x : dist) x = std::isfinite(x) ? std::sqrt(x) * g.h : x;
  return dist;
}

// The faces of `m` whose centroids lie in `region`, as a mesh of their own (faces in order),
// and for each of its faces the face of `m` it is.
SurfaceMesh crop(const SurfaceMesh& m, const std::array<double, 6>& region, std::vector<std::size_t>& from) {
  std::vector<std::array<double, 3>> pts;
  std::vector<std::array<std::uint32_t, 3>> tris;
  std::vector<std::uint32_t> number(m.number_of_vertices() + m.number_of_removed_vertices(),
                                    std::numeric_limits<std::uint32_t>::max());
  from.clear();
  internal::append_faces(
      m, [&](SurfaceMesh::Face_index f) { return in_box(centroid(m, f), region); }, number, pts, tris, from);
  SurfaceMesh out;
  internal::soup_to_mesh(pts, tris, out);
  return out;
}

// A mesh cropped to a region: the faces whose centroids lie there (crop()), with their faces in the mesh.
struct Crop {
  SurfaceMesh mesh;
  std::vector<std::size_t> from;
};

// Faces of a crop (from crop()'s `from`) that are among `keep` (sorted faces of the mesh).
std::vector<std::size_t> kept_in_crop(const std::vector<std::size_t>& from, const std::vector<std::size_t>& keep) {
  std::vector<std::size_t> k;
  for (std::size_t i = 0; i < from.size(); ++i)
    if (std::binary_search(keep.begin(), keep.end(), from[i])) k.push_back(i);
  return k;
}

// The composition of the input and the placed model inside the box: both cropped to a
// region, the box grown by a margin (the faces whose centroids lie there); the crops are composed on
// compose()'s own grid around them, so that they are joined exactly on one transition surface
// (seam.h), and the composed patch is put back in the input's place. The crop's border is
// made of the input's constrained faces, which compose() leaves unchanged, so the patch and
// the rest of the input share those points exactly and are welded there. `out` is that mesh
// (faces: the input's outside the crop, in order, then the patch's); the result's
// face_origin covers all of them.
ComposeResult compose_in_box(const SurfaceMesh& input, const Crop& a, const std::vector<std::size_t>& keep_a,
                             const Crop& b, const std::vector<std::size_t>& keep_b, ComposeOptions co,
                             SurfaceMesh& out) {
  co.volume.reset();
  SurfaceMesh patch;
  ComposeResult r = compose(a.mesh, keep_a, b.mesh, keep_b, co, patch);
  out.clear();
  if (patch.is_empty()) return r;
  // The input outside the crop, then the patch, points at one place merged: the patch's
  // vertices onto the input's, but two of the input's own vertices, or of the patch's away
  // from the input, kept apart (internal::PointWelder).
  std::vector<std::array<double, 3>> pts;
  std::vector<std::array<std::uint32_t, 3>> tris;
  internal::PointWelder welder(pts);
  std::vector<char> cropped(input.number_of_faces() + input.number_of_removed_faces(), 0);
  for (auto f : a.from) cropped[f] = 1;
  std::vector<FaceOrigin> origin;
  auto add_faces = [&](const SurfaceMesh& m, std::uint32_t mesh, const std::vector<char>* skip,
                       const std::vector<FaceOrigin>* o) {
    std::size_t i = 0;
    for (auto f : m.faces()) {
      const std::size_t index = i++;
      if (skip && (*skip)[f.idx()]) continue;
      std::array<std::uint32_t, 3> t{};
      int k = 0;
      for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) {
        if (k == 3) break;
        const auto& q = m.point(v);
        const std::array<double, 3> p{q.x(), q.y(), q.z()};
        // The patch is welded onto the input where the input has a point (the crop's border).
        t[k++] = mesh == 0 ? welder.vertex(0, v.idx(), p) : welder.vertex_onto(0, mesh, v.idx(), p);
      }
      tris.push_back(t);
      origin.push_back(o && index < o->size() ? (*o)[index] : FaceOrigin::a);
    }
  };
  add_faces(input, 0, &cropped, nullptr);
  add_faces(patch, 1, nullptr, &r.face_origin);
  internal::soup_to_mesh(pts, tris, out);
  r.face_origin = std::move(origin);
  return r;
}

// Restoration by the rim join: the flaw cut out of the input, the hole patched (try_rim).
// The flaw: the input's vertices deeper in the box than side_band (of its shortest side) and
// farther than tau from the placed model (tau: half a percent of the box's diagonal, or three
// times the median distance when that is more, but at most 0.6 max_deviation), in pieces
// (through edges) that come within 0.3 of the box's shortest side of its centre (beyond the
// input's point nearest the centre). The faces with a corner on them, deeper than side_band,
// are cut out (made a set of disks by close_face_set): the input near the box's sides is kept,
// as the composition keeps it, and the rim lies where the input and the model agree. The model must follow the input
// within max_deviation of the box's diagonal on the ring of vertices round the cut, and on all
// the input's vertices in the box outside the cut (99th percentiles), else nothing is tried: a
// model that strays where the input is kept may stray inside the flaw as well, where nothing
// can check it. False when no flaw is found or the join fails: the composition is tried then.
template <class TryRim>
bool restore_by_rim(const SurfaceMesh& input, const SurfaceMesh& near_model, const std::array<double, 6>& box,
                    const RepairOptions& opt, RepairResult& r, TryRim&& try_rim) {
  if (near_model.is_empty()) return false;
  using Primitive = CGAL::AABB_face_graph_triangle_primitive<SurfaceMesh>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
  Tree tree(faces(near_model).first, faces(near_model).second, near_model);
  tree.accelerate_distance_queries();
  const std::size_t nv = input.number_of_vertices() + input.number_of_removed_vertices();
  const std::size_t nf = input.number_of_faces() + input.number_of_removed_faces();
  std::vector<double> d(nv, -1);
  std::vector<double> all;
  for (auto v : input.vertices()) {
    const auto& p = input.point(v);
    if (!in_box({p.x(), p.y(), p.z()}, box)) continue;
    d[v.idx()] = std::sqrt(tree.squared_distance(p));
    all.push_back(d[v.idx()]);
  }
  if (all.empty()) return false;
  std::nth_element(all.begin(), all.begin() + static_cast<long>(all.size() / 2), all.end());
  const double diagonal = diagonal_of(box),
               tau = std::min(std::max(0.005 * diagonal, 3 * all[all.size() / 2]), 0.6 * opt.max_deviation * diagonal);
  const double band = opt.side_band * shortest_side(box);
  auto deep = [&](const Point_3& p) {
    double depth = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k) depth = std::min({depth, p[k] - box[k], box[k + 3] - p[k]});
    return depth >= band;
  };
  std::array<double, 3> centre{};
  for (int k = 0; k < 3; ++k) centre[k] = 0.5 * (box[k] + box[k + 3]);
  // Near the centre: within 0.3 of the box's shortest side beyond the input's point nearest it.
  double nearest_centre = std::numeric_limits<double>::infinity();
  auto to_centre = [&](const Point_3& p) {
    return std::sqrt((p.x() - centre[0]) * (p.x() - centre[0]) + (p.y() - centre[1]) * (p.y() - centre[1]) +
                     (p.z() - centre[2]) * (p.z() - centre[2]));
  };
  for (auto v : input.vertices())
    if (d[v.idx()] >= 0) nearest_centre = std::min(nearest_centre, to_centre(input.point(v)));
  const double reach = nearest_centre + 0.3 * shortest_side(box);
  // Pieces of the flawed vertices; those reaching near the centre are the flaw.
  std::vector<char> flawed(nv, 0), seen(nv, 0);
  bool any = false;
  for (auto v0 : input.vertices()) {
    if (seen[v0.idx()] || !(d[v0.idx()] > tau) || !deep(input.point(v0))) continue;
    std::vector<SurfaceMesh::Vertex_index> piece{v0}, stack{v0};
    seen[v0.idx()] = 1;
    bool central = false;
    while (!stack.empty()) {
      const auto v = stack.back();
      stack.pop_back();
      const auto& p = input.point(v);
      central = central || to_centre(p) <= reach;
      for (auto u : CGAL::vertices_around_target(input.halfedge(v), input))
        if (!seen[u.idx()] && d[u.idx()] > tau && deep(input.point(u)))
          seen[u.idx()] = 1, piece.push_back(u), stack.push_back(u);
    }
    if (central) {
      any = true;
      for (auto v : piece) flawed[v.idx()] = 1;
    }
  }
  if (!any) return false;
  // The cut: the faces with a corner on the flaw (so that the rim is on vertices that are not),
  // deeper than side_band.
  std::vector<char> allowed(nf, 0), hole(nf, 0);
  for (auto f : input.faces()) {
    bool in = true, flaw = false;
    for (auto v : CGAL::vertices_around_face(input.halfedge(f), input)) {
      in = in && d[v.idx()] >= 0 && deep(input.point(v));
      flaw = flaw || flawed[v.idx()];
    }
    allowed[f.idx()] = in;
    hole[f.idx()] = in && flaw;
  }
  if (!close_face_set(input, allowed, hole)) return false;
  // How far the model is from the input round the cut: the vertices in the box of the faces
  // kept next to it.
  std::vector<char> on_hole(nv, 0), ring_v(nv, 0);
  for (auto f : input.faces())
    if (hole[f.idx()])
      for (auto v : CGAL::vertices_around_face(input.halfedge(f), input)) on_hole[v.idx()] = 1;
  std::vector<double> round;
  for (auto f : input.faces()) {
    if (hole[f.idx()]) continue;
    bool next_to = false;
    for (auto v : CGAL::vertices_around_face(input.halfedge(f), input)) next_to = next_to || on_hole[v.idx()];
    if (!next_to) continue;
    for (auto v : CGAL::vertices_around_face(input.halfedge(f), input))
      if (!ring_v[v.idx()] && d[v.idx()] >= 0) {  // in the box (where the model is cropped round)
        ring_v[v.idx()] = 1;
        round.push_back(d[v.idx()]);
      }
  }
  if (round.empty()) return false;
  const std::size_t k = std::min(round.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(round.size())));
  std::nth_element(round.begin(), round.begin() + static_cast<long>(k), round.end());
  const double near = round[k];
  // And over the rest of the box: the input kept there must be the model's surface too.
  std::vector<double> kept;
  for (auto v : input.vertices())
    if (d[v.idx()] >= 0 && !on_hole[v.idx()]) kept.push_back(d[v.idx()]);
  double kept99 = 0;
  if (!kept.empty()) {
    const std::size_t q = std::min(kept.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(kept.size())));
    std::nth_element(kept.begin(), kept.begin() + static_cast<long>(q), kept.end());
    kept99 = kept[q];
  }
  if (near > opt.max_deviation * diagonal || kept99 > opt.max_deviation * diagonal) return false;
  // The input without the cut, patched.
  std::vector<std::array<double, 3>> pts;
  std::vector<std::array<std::uint32_t, 3>> tris;
  std::vector<std::uint32_t> number(nv, std::numeric_limits<std::uint32_t>::max());
  std::vector<std::size_t> from;
  internal::append_faces(
      input, [&](SurfaceMesh::Face_index f) { return !hole[f.idx()]; }, number, pts, tris, from);
  SurfaceMesh holed;
  internal::soup_to_mesh(pts, tris, holed);
  const double deviation = r.deviation;
  r.deviation = near / diagonal;
  if (try_rim(holed, near)) return true;
  r.deviation = deviation;
  return false;
}

enum class Mode { fill, restore };

RepairResult repair(const SurfaceMesh& input, const std::array<double, 6>& box, const ModelDatabase& db,
                    const RepairOptions& opt, SurfaceMesh& out, Mode mode) {
  const auto t0 = std::chrono::steady_clock::now();
  out.clear();
  MeshRequirements needs;
  require_mesh(input, needs, "the input mesh");
  if (!(opt.side_band > 0 && opt.side_band < 0.5) || !(opt.centre_radius >= 0) || !(opt.hole_distance >= 0) ||
      !(opt.max_score >= 0) || !(opt.max_deviation >= 0))
    throw Error(
        ErrorCategory::invalid_argument,
        "repair: side_band must be in (0, 0.5), centre_radius, hole_distance, max_score and max_deviation >= 0");
  RepairResult r;
  r.match = db.search(input, box, opt.search);  // checks the box and the database
  r.ms_search = r.match.ms;
  const double score = r.match.score;
  if (score > opt.max_score) {
    r.status = RepairStatus::no_match;
    r.message = "the best model, '" + r.match.name + "', matches the box with score " + std::to_string(score) +
                " (above max_score " + std::to_string(opt.max_score) +
                "): add a model of this shape to the database, check the box, or raise max_score (graft: --max-score)";
    r.placement = r.match.placement;
    r.ms_total = internal::ms_since(t0);
    return r;
  }
  const double s = shortest_side(box);
  r.placement = r.match.placement;
  SurfaceMesh model = transformed_copy(db.mesh(r.match.model), r.placement);
  // Where the composition happens (compose_in_box): the box grown by a quarter of its longest
  // side all round, at 96 voxels along the region's longest side by default (a voxel of a
  // 64th of the box's longest side).
  const double longest_side = std::max({box[3] - box[0], box[4] - box[1], box[5] - box[2]});
  std::array<double, 6> region{};
  for (int k = 0; k < 3; ++k)
    region[k] = box[k] - 0.25 * longest_side, region[k + 3] = box[k + 3] + 0.25 * longest_side;
  const std::uint32_t resolution = opt.compose.resolution ? opt.compose.resolution : 96;
  const double voxel = opt.compose.resolution == 0 && opt.compose.voxel_size > 0 ? opt.compose.voxel_size
                                                                                 : 1.5 * longest_side / resolution;
  Crop crop_model;
  crop_model.mesh = crop(model, region, crop_model.from);

  // The promise of `repaired`, checked on the result: manifold, in no more pieces than the
  // input, no border edge the input did not have (the seam closed all round), and none of the
  // input's border edges inside the box left open (the holes there filled). Edges are told by
  // their end points' coordinates: the input's unchanged points keep theirs exactly. "" when
  // it holds.
  using EdgeKey = std::array<double, 6>;
  auto edge_key = [](const Point_3& p, const Point_3& q) {
    EdgeKey k{p.x(), p.y(), p.z(), q.x(), q.y(), q.z()};
    if (std::lexicographical_compare(k.begin() + 3, k.end(), k.begin(), k.begin() + 3))
      std::rotate(k.begin(), k.begin() + 3, k.end());
    return k;
  };
  std::vector<EdgeKey> input_borders;
  for (auto h : input.halfedges())
    if (input.is_border(h))
      input_borders.push_back(edge_key(input.point(input.source(h)), input.point(input.target(h))));
  std::sort(input_borders.begin(), input_borders.end());
  const std::size_t pieces_before = inspect_mesh(input).components;
  auto broken = [&](const SurfaceMesh& m, const MeshReport& rep) -> std::string {
    if (!rep.manifold()) return "the composed result is not manifold";
    std::size_t fresh = 0, left_open = 0;
    for (auto h : m.halfedges()) {
      if (!m.is_border(h)) continue;
      const Point_3 &p = m.point(m.source(h)), &q = m.point(m.target(h));
      if (!std::binary_search(input_borders.begin(), input_borders.end(), edge_key(p, q)))
        ++fresh;
      else if (in_box({p.x(), p.y(), p.z()}, box) && in_box({q.x(), q.y(), q.z()}, box))
        ++left_open;
    }
    if (fresh > 0)
      return "the composed result has " + std::to_string(fresh) +
             " border edges the input did not have (the seam is open)";
    if (left_open > 0)
      return "the composed result leaves " + std::to_string(left_open) + " of the input's border edges in the box open";
    if (rep.components > pieces_before)
      return "the composed result is in " + std::to_string(rep.components) + " pieces where the input had " +
             std::to_string(pieces_before);
    return "";
  };
  // The rim join (patch_holes): the model's surface over `holed`'s holes in the box zipped to
  // their rims, where `near` (model units) bounds how far the model lies from `holed` round
  // them. True, with `out` and `r` set, when the result keeps the promise of `repaired`, or
  // when the progress callback (opt.compose's, stage "join") asked to stop (not_composed).
  auto try_rim = [&](const SurfaceMesh& holed, double near) {
    double edges = 0;
    std::size_t count = 0;
    const SurfaceMesh& cm = crop_model.mesh;
    for (auto e : cm.edges()) {
      edges +=
          std::sqrt(CGAL::squared_distance(cm.point(cm.source(cm.halfedge(e))), cm.point(cm.target(cm.halfedge(e)))));
      ++count;
    }
    const double mean_edge = count ? edges / static_cast<double>(count) : 0;
    RimPatchOptions ro;
    ro.gap = std::max(2 * near, 1e-3 * diagonal_of(box));
    ro.offset = std::max(2 * ro.gap, 0.3 * mean_edge);
    ro.follow = std::max(ro.gap, 0.01 * diagonal_of(box));
    const auto t_rim = std::chrono::steady_clock::now();
    auto cancel = [&] {  // true, with the status set, when the callback asks to stop
      r.compose = ComposeResult{};
      r.compose.status = ComposeStatus::cancelled;
      r.compose.message = "cancelled";
      r.status = RepairStatus::not_composed;
      r.message = "cancelled";
      r.ms_total = internal::ms_since(t0);
      return true;
    };
    if (opt.compose.progress && !opt.compose.progress("join", 0)) return cancel();  // the join's stage
    SurfaceMesh m;
    r.rim = patch_holes(holed, model, box, region, ro, m);
    r.ms_compose += internal::ms_since(t_rim);
    // The join's last report: when the join is clean it is done and the answer no longer
    // matters; otherwise a stop asked here stops before the composition.
    const bool go_on = !opt.compose.progress || opt.compose.progress("join", 1);
    if (!r.rim.ok) return go_on ? false : cancel();
    const std::string w = broken(m, inspect_mesh(m));
    if (!w.empty()) {
      r.rim.ok = false;
      r.rim.failure = w;
      return false;
    }
    out = std::move(m);
    r.join = "rim";
    r.compose = ComposeResult{};
    r.compose.status = ComposeStatus::composed;
    // Where each face came from: the input's (holed's, in order), the model's, the strip's.
    r.compose.face_origin.assign(out.number_of_faces(), FaceOrigin::seam);
    const std::size_t kept = r.rim.mesh_faces;
    for (std::size_t f = 0; f < kept + r.rim.patch_faces && f < r.compose.face_origin.size(); ++f)
      r.compose.face_origin[f] = f < kept ? FaceOrigin::a : FaceOrigin::b;
    r.status = RepairStatus::repaired;
    r.ms_total = internal::ms_since(t0);
    return true;
  };
  if (mode == Mode::restore && opt.rim_join && restore_by_rim(input, crop_model.mesh, box, opt, r, try_rim)) return r;

  // How closely the placed model follows the input where the input is good (hole filling:
  // all of its surface in the box; restoration: the part within the side band): a model that
  // strays there strays in the patch too, and the result would not be the repair it claims.
  {
    const SurfaceMesh& near_model = crop_model.mesh;
    std::vector<double> d;
    if (!near_model.is_empty()) {
      using Primitive = CGAL::AABB_face_graph_triangle_primitive<SurfaceMesh>;
      using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
      Tree tree(faces(near_model).first, faces(near_model).second, near_model);
      tree.accelerate_distance_queries();
      for (auto v : input.vertices()) {
        const auto& p = input.point(v);
        const std::array<double, 3> c{p.x(), p.y(), p.z()};
        if (!in_box(c, box)) continue;
        if (mode == Mode::restore) {
          double depth = std::numeric_limits<double>::infinity();
          for (int k = 0; k < 3; ++k) depth = std::min({depth, c[k] - box[k], box[k + 3] - c[k]});
          if (depth > opt.side_band * s) continue;
        }
        d.push_back(std::sqrt(tree.squared_distance(p)));
      }
    }
    if (!d.empty()) {
      const std::size_t k = std::min(d.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(d.size())));
      std::nth_element(d.begin(), d.begin() + static_cast<long>(k), d.end());
      const double diagonal = std::sqrt((box[3] - box[0]) * (box[3] - box[0]) + (box[4] - box[1]) * (box[4] - box[1]) +
                                        (box[5] - box[2]) * (box[5] - box[2]));
      r.deviation = d[k] / diagonal;
    }
    if (d.empty() || r.deviation > opt.max_deviation) {
      r.status = RepairStatus::no_match;
      r.message = d.empty() ? "the chosen model '" + r.match.name + "' has no surface near the box"
                            : "the chosen model '" + r.match.name + "' strays from the input's surface in the box by " +
                                  std::to_string(100 * r.deviation) +
                                  "% of the box's diagonal (99th percentile; above max_deviation " +
                                  std::to_string(100 * opt.max_deviation) +
                                  "%): its patch would not follow the input; add a closer model or raise max_deviation "
                                  "(graft: --max-deviation)";
      r.ms_total = internal::ms_since(t0);
      return r;
    }
  }

  // Constraints (§5.1-5.2).
  // Near a hole's rim the constraints stay six voxels off on the input's side; on the
  // model's, its faces over the input's last 2.5 voxels before the rim are kept, so that the
  // cut crosses the input in the ring between, all round the hole.
  const std::vector<KdTree::Point> rim =
      mode == Mode::fill ? rim_points(input, region, 6 * voxel) : std::vector<KdTree::Point>();
  std::vector<std::size_t> keep_input = input_constraints(input, box, rim, opt.side_band * s, 6 * voxel), keep_model;
  if (mode == Mode::restore) {
    std::array<double, 3> centre{};
    for (int k = 0; k < 3; ++k) centre[k] = 0.5 * (box[k] + box[k + 3]);
    std::vector<std::pair<double, std::size_t>> d;  // the farthest corner's distance to the centre
    for (auto f : model.faces()) {
      if (!in_box(centroid(model, f), box)) continue;
      d.push_back({worst_corner(model, f,
                                [&](const std::array<double, 3>& c) {
                                  return std::sqrt((c[0] - centre[0]) * (c[0] - centre[0]) +
                                                   (c[1] - centre[1]) * (c[1] - centre[1]) +
                                                   (c[2] - centre[2]) * (c[2] - centre[2]));
                                }),
                   f.idx()});
    }
    if (!d.empty()) {
      const double nearest = std::min_element(d.begin(), d.end())->first;
      for (const auto& [dist, f] : d)
        if (dist <= nearest + opt.centre_radius * s) keep_model.push_back(f);
    }
  } else {
    VoxelGrid g;
    g.h = longest_side / 64;
    for (int k = 0; k < 3; ++k) {
      g.origin[k] = box[k];
      g.dims[k] = static_cast<std::uint32_t>(std::max(1.0, std::ceil((box[k + 3] - box[k]) / g.h)));
    }
    const std::vector<double> dist = surface_distance(input, g);
    std::vector<std::pair<double, std::size_t>> d;  // the nearest corner's distance to the input
    for (auto f : model.faces()) {
      if (!in_box(centroid(model, f), box)) continue;
      const double near = -worst_corner(model, f, [&](const std::array<double, 3>& c) {
        std::array<std::uint32_t, 3> v{};
        for (int k = 0; k < 3; ++k) v[k] = static_cast<std::uint32_t>(g.clamped_cell(k, c[k]));
        return -dist[g.index(v[0], v[1], v[2])];
      });
      d.push_back({near, f.idx()});
    }
    double far = 0;
    for (const auto& e : d) far = std::max(far, e.first);
    // Farther than hole_distance; when nothing is, the farthest (80% of the largest and more).
    const bool any_far = far > opt.hole_distance * s;
    const double threshold = any_far ? opt.hole_distance * s : 0.8 * far;
    if (far > 0)
      for (const auto& [dist_f, f] : d)
        if ((any_far ? dist_f > threshold : dist_f >= threshold) && dist_f > 0) keep_model.push_back(f);
    if (!rim.empty() && !keep_model.empty()) {
      const KdTree tree(rim, false);
      const double reach = 2.5 * voxel;
      for (auto f : model.faces()) {
        if (!in_box(centroid(model, f), region)) continue;
        const double beyond = worst_corner(model, f, [&](const std::array<double, 3>& c) {
          double d2 = 0;
          return tree.nearest(c, reach * reach, d2) == KdTree::none ? 1.0 : 0.0;
        });
        if (beyond == 0) keep_model.push_back(f.idx());
      }
    }
  }
  std::sort(keep_model.begin(), keep_model.end());
  keep_model.erase(std::unique(keep_model.begin(), keep_model.end()), keep_model.end());
  r.keep_input = keep_input.size();
  r.keep_model = keep_model.size();
  if (keep_input.empty() || keep_model.empty()) {
    r.status = RepairStatus::no_constraint;
    r.message = keep_input.empty() ? "no face of the input lies near the box's sides"
                : mode == Mode::restore
                    ? "the chosen model '" + r.match.name + "' has no surface in the box"
                    : "the chosen model '" + r.match.name + "' has no surface away from the input's in the box";
    r.ms_total = internal::ms_since(t0);
    return r;
  }

  auto t = std::chrono::steady_clock::now();
  // Hole filling: the rim join first (try_rim), when the holes' rims lie in the box.
  if (mode == Mode::fill && opt.rim_join && try_rim(input, r.deviation * diagonal_of(box))) return r;
  // Attempts, until one is clean: the crops joined exactly (compose_in_box) at the grid given,
  // or at 96, 120 and 72 voxels; then the whole models with the box as compose()'s transition
  // volume (the voxel clip and zipper) at 64 voxels along the box (its crossing checks run on
  // the whole output, so once: on a large model they take minutes). A seam that
  // folds or stays open at one grid is often clean at another (the cut moves by a voxel or
  // two), and the zipper closes some holes the exact join leaves open where the two surfaces
  // lie too close to be told apart. Without a clean one, the least bad result is kept: closed
  // before open, then the fewest new crossings.
  r.join = "compose";
  Crop crop_input;
  crop_input.mesh = crop(input, region, crop_input.from);
  ComposeOptions co = opt.compose;
  const bool chosen_grid = co.resolution != 0 || co.voxel_size != 0;
  struct Attempt {
    bool crop;
    std::uint32_t resolution;
  };
  std::vector<Attempt> attempts{{true, co.resolution}};
  if (!chosen_grid) attempts = {{true, resolution}, {true, 120}, {true, 72}, {false, 64}};
  bool have = false;
  std::string why;
  std::array<std::size_t, 3> best_rank{};
  for (const Attempt& at : attempts) {
    ComposeOptions c = co;
    if (!chosen_grid) c.resolution = at.resolution;
    SurfaceMesh m;
    ComposeResult cr;
    if (at.crop) {
      cr = compose_in_box(input, crop_input, kept_in_crop(crop_input.from, keep_input), crop_model,
                          kept_in_crop(crop_model.from, keep_model), c, m);
    } else {
      c.volume = box;
      cr = compose(input, keep_input, model, keep_model, c, m);
    }
    if (cr.status == ComposeStatus::cancelled) {
      r.compose = std::move(cr);
      out.clear();
      have = false;
      break;
    }
    const bool made = cr.status == ComposeStatus::composed || is_flawed(cr.status);
    if (!made) {
      if (!have && r.compose.face_origin.empty() && r.compose.message.empty()) r.compose = std::move(cr);
      continue;
    }
    const MeshReport rep = inspect_mesh(m);
    const std::string w = broken(m, rep);  // what the result breaks round the input, flawed or not
    const bool clean = cr.status == ComposeStatus::composed && w.empty();
    const std::array<std::size_t, 3> rank{clean ? 0u : 1u, rep.closed ? 0u : 1u, cr.new_self_intersections};
    if (!have || rank < best_rank) {
      have = true;
      best_rank = rank;
      r.compose = std::move(cr);
      out = std::move(m);
      why = w;
    }
    if (clean) break;
  }
  r.ms_compose = internal::ms_since(t);
  if (is_flawed(r.compose.status)) {
    r.status = RepairStatus::flawed;
    r.message = why.empty() ? r.compose.message : why;
  } else if (r.compose.status != ComposeStatus::composed) {
    r.status = RepairStatus::not_composed;
    r.message = r.compose.message;
    out.clear();
  } else if (!why.empty()) {
    r.status = RepairStatus::flawed;
    r.message = why;
  }
  r.ms_total = internal::ms_since(t0);
  return r;
}

}  // namespace

const char* to_string(RepairStatus s) noexcept {
  switch (s) {
    case RepairStatus::repaired:
      return "repaired";
    case RepairStatus::no_match:
      return "no_match";
    case RepairStatus::no_constraint:
      return "no_constraint";
    case RepairStatus::not_composed:
      return "not_composed";
    case RepairStatus::flawed:
      return "flawed";
  }
  return "unknown";
}

RepairResult fill_hole(const SurfaceMesh& input, const std::array<double, 6>& box, const ModelDatabase& database,
                       const RepairOptions& options, SurfaceMesh& out) {
  return repair(input, box, database, options, out, Mode::fill);
}

RepairResult restore(const SurfaceMesh& input, const std::array<double, 6>& box, const ModelDatabase& database,
                     const RepairOptions& options, SurfaceMesh& out) {
  return repair(input, box, database, options, out, Mode::restore);
}

RigidDeformer::RigidDeformer(const SurfaceMesh& mesh, std::vector<std::size_t> fixed, std::vector<std::size_t> moving)
    : mesh_(mesh), fixed_(std::move(fixed)), moving_(std::move(moving)) {
  require_mesh(mesh_, MeshRequirements{}, "the mesh to deform");
  for (const auto* sel : {&fixed_, &moving_}) {
    if (sel->empty())
      throw Error(ErrorCategory::empty_selection,
                  std::string("deform: the ") + (sel == &fixed_ ? "fixed" : "moving") + " selection is empty");
    for (auto f : *sel)
      if (f >= mesh_.number_of_faces())
        throw Error(ErrorCategory::invalid_argument, "deform: face " + std::to_string(f) +
                                                         " is out of range (the mesh has " +
                                                         std::to_string(mesh_.number_of_faces()) + " faces)");
  }
}

ComposeResult RigidDeformer::apply(const Transform& move, const ComposeOptions& options, SurfaceMesh& out) const {
  if (move.reverses_orientation())
    throw Error(ErrorCategory::invalid_argument, "deform: the move mirrors the model",
                "give a rotation and/or translation");
  const auto& m = move.matrix();  // rigid: the 3x3 part orthonormal
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const double dot = m[i] * m[j] + m[4 + i] * m[4 + j] + m[8 + i] * m[8 + j];
      if (std::abs(dot - (i == j ? 1.0 : 0.0)) > 1e-9)
        throw Error(ErrorCategory::invalid_argument, "deform: the move is not rigid (it scales or shears)",
                    "give a rotation and/or translation");
    }
  const SurfaceMesh clone = transformed_copy(mesh_, move);
  return compose(mesh_, fixed_, clone, moving_, options, out);
}

}  // namespace graft
