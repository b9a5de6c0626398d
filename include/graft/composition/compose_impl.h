// SPDX-License-Identifier: GPL-3.0-or-later
// Definitions for compose.h. The pipeline runs on graft::SurfaceMesh (compiled once into
// graft::instances); other FaceGraph types are copied in and out.
#pragma once

#include <graft/composition/clip.h>
#include <graft/composition/internal/seam_slivers.h>
#include <graft/composition/compose.h>
#include <graft/composition/rasterize.h>
#include <graft/composition/seam.h>
#include <graft/composition/transition_surface.h>
#include <graft/core/error.h>
#include <graft/core/internal/new_crossings.h>
#include <graft/core/internal/soup_mesh.h>
#include <graft/core/internal/timing.h>
#include <graft/core/mesh_report.h>

#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/boost/graph/copy_face_graph.h>
#include <CGAL/boost/graph/helpers.h>

#include <chrono>
#include <numeric>
#include <cmath>

namespace graft {
namespace internal {

// Splits, near the cut, edges longer than a voxel along which the label changes more than
// the endpoints show, so that clipping one edge at its first crossing is right. Edges of
// constrained faces are left alone (those faces stay exactly as given).
inline void refine_near_cut(SurfaceMesh& m, const std::vector<char>& fixed_face, const VoxelGrid& g,
                            const std::vector<std::uint8_t>& labels) {
  for (int round = 0; round < 3; ++round) {
    std::vector<SurfaceMesh::Edge_index> todo;
    for (auto e : m.edges()) {
      const auto h = m.halfedge(e);
      const auto f0 = m.face(h), f1 = m.face(m.opposite(h));
      if ((f0 != SurfaceMesh::null_face() && f0.idx() < fixed_face.size() && fixed_face[f0.idx()]) ||
          (f1 != SurfaceMesh::null_face() && f1.idx() < fixed_face.size() && fixed_face[f1.idx()]))
        continue;
      const auto p = m.point(m.source(h)), q = m.point(m.target(h));
      const double len = std::sqrt(CGAL::squared_distance(p, q));
      if (len <= g.h) continue;
      const int steps = static_cast<int>(std::ceil(2 * len / g.h));
      const std::uint8_t lp = label_at(g, labels, {p.x(), p.y(), p.z()});
      const std::uint8_t lq = label_at(g, labels, {q.x(), q.y(), q.z()});
      int changes = 0;
      std::uint8_t last = lp;
      for (int s = 1; s <= steps; ++s) {
        const double t = static_cast<double>(s) / steps;
        const std::uint8_t l = label_at(
            g, labels, {p.x() + t * (q.x() - p.x()), p.y() + t * (q.y() - p.y()), p.z() + t * (q.z() - p.z())});
        changes += l != last;
        last = l;
      }
      if (changes > (lp != lq ? 1 : 0)) todo.push_back(e);
    }
    if (todo.empty()) return;
    CGAL::Polygon_mesh_processing::split_long_edges(todo, 0.5 * g.h, m);
  }
}

// With a user transition volume, constrained faces outside it act through the faces where
// their part of the mesh enters the volume: those are constrained in their place (found by a
// walk over the faces outside the volume, starting from the constrained ones).
inline std::vector<std::size_t> keep_in_volume(const SurfaceMesh& m, const std::vector<std::size_t>& keep,
                                               const VoxelGrid& g) {
  const auto top = g.high();
  const CGAL::Bbox_3 box(g.origin[0], g.origin[1], g.origin[2], top[0], top[1], top[2]);
  const std::size_t nf = m.number_of_faces();
  std::vector<char> meets(nf, 0), seen(nf, 0);
  for (auto f : m.faces()) {
    CGAL::Bbox_3 b;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) b += m.point(v).bbox();
    meets[f.idx()] = CGAL::do_overlap(b, box);
  }
  std::vector<std::size_t> out;
  std::vector<SurfaceMesh::Face_index> stack;
  for (auto f : keep) {
    if (meets[f]) {
      out.push_back(f);
      continue;
    }
    if (seen[f]) continue;
    seen[f] = 1;
    stack.assign(1, SurfaceMesh::Face_index(static_cast<SurfaceMesh::size_type>(f)));
    while (!stack.empty()) {
      const auto x = stack.back();
      stack.pop_back();
      for (auto h : CGAL::halfedges_around_face(m.halfedge(x), m)) {
        const auto y = m.face(m.opposite(h));
        if (y == SurfaceMesh::null_face() || seen[y.idx()]) continue;
        seen[y.idx()] = 1;
        if (meets[y.idx()])
          out.push_back(y.idx());
        else
          stack.push_back(y);
      }
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// Ties the 26 neighbours of each constrained voxel to the same model, except voxels next to
// constrained voxels of both models (those keep their own ties). Cut-independent.
inline void dilate_keep(VoxelRaster& r) {
  const VoxelGrid& g = r.grid;
  std::vector<std::uint8_t> grow(g.size(), 0);
  for (std::uint32_t z = 0; z < g.dims[2]; ++z)
    for (std::uint32_t y = 0; y < g.dims[1]; ++y)
      for (std::uint32_t x = 0; x < g.dims[0]; ++x) {
        const std::uint8_t k = r.bits[g.index(x, y, z)] & (voxel_keep_a | voxel_keep_b);
        if (!k) continue;
        for (std::uint32_t zz = z ? z - 1 : 0; zz <= std::min(z + 1, g.dims[2] - 1); ++zz)
          for (std::uint32_t yy = y ? y - 1 : 0; yy <= std::min(y + 1, g.dims[1] - 1); ++yy)
            for (std::uint32_t xx = x ? x - 1 : 0; xx <= std::min(x + 1, g.dims[0] - 1); ++xx)
              grow[g.index(xx, yy, zz)] |= k;
      }
  for (std::size_t v = 0; v < grow.size(); ++v) {
    std::uint8_t& bits = r.bits[v];
    if ((bits & (voxel_keep_a | voxel_keep_b)) || grow[v] == (voxel_keep_a | voxel_keep_b)) continue;
    bits |= grow[v];
  }
}

// Pieces the cut made: connected parts of the stitched mesh that the cut touched (they have a
// vertex on the transition surface) but that hold no constrained face, such as a sliver of one
// model left on the other's side. Untouched parts of the models (a separate component in its
// own region) stay. Returns how many pieces went.
inline std::size_t drop_loose_pieces(StitchedMesh& s, const std::vector<std::uint8_t>& fixed,
                                     const std::vector<std::uint8_t>& cut_point) {
  const std::size_t n = s.points.size();
  std::vector<std::uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& t : s.triangles)
    for (int k = 1; k < 3; ++k) {
      const auto a = find(t[0]), b = find(t[k]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  std::vector<char> kept_root(n, 0), cut_root(n, 0);
  for (std::size_t t = 0; t < s.triangles.size(); ++t)
    if (t < fixed.size() && fixed[t]) kept_root[find(s.triangles[t][0])] = 1;
  for (std::size_t v = 0; v < n && v < cut_point.size(); ++v)
    if (cut_point[v]) cut_root[find(static_cast<std::uint32_t>(v))] = 1;
  std::vector<char> dropped_root(n, 0);
  StitchedMesh out;
  out.paired_loops = s.paired_loops, out.unpaired_loops = s.unpaired_loops, out.filled_loops = s.filled_loops;
  // The points of the kept triangles, renumbered in order (no isolated vertices in the output).
  constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> number(n, none);
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const auto root = find(s.triangles[t][0]);
    if (cut_root[root] && !kept_root[root]) {
      dropped_root[root] = 1;
      continue;
    }
    std::array<std::uint32_t, 3> tri;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t i = s.triangles[t][k];
      if (number[i] == none) {
        number[i] = static_cast<std::uint32_t>(out.points.size());
        out.points.push_back(s.points[i]);
        out.smoothable.push_back(s.smoothable[i]);
      }
      tri[k] = number[i];
    }
    out.triangles.push_back(tri);
    out.origin.push_back(s.origin[t]);
  }
  s = std::move(out);
  return static_cast<std::size_t>(std::count(dropped_root.begin(), dropped_root.end(), 1));
}

// The voxels near the places where A or B crosses itself: those the crossing faces' boxes
// touch, grown by two voxels (the transition surface is interpolated between voxel centres, and
// the corefinement takes every face in a cube the surface passes through). The exact join
// cannot cut a model there; min_cut's `avoid` keeps the cut away when it can. O(n log n + k)
// for the crossing test of the n faces (CGAL's box intersection, k crossing pairs), plus the
// voxels of the crossing faces' boxes.
inline std::vector<std::uint8_t> crossing_voxels(const SurfaceMesh& a, const SurfaceMesh& b, const VoxelGrid& g,
                                          std::size_t& crossing_faces) {
  std::vector<std::uint8_t> avoid(g.size(), 0);
  crossing_faces = 0;
  for (const SurfaceMesh* m : {&a, &b}) {
    std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> pairs;
    CGAL::Polygon_mesh_processing::self_intersections(*m, std::back_inserter(pairs));
    std::vector<char> seen(m->number_of_faces() + m->number_of_removed_faces(), 0);
    for (const auto& [f0, f1] : pairs)
      for (auto f : {f0, f1}) {
        if (seen[f.idx()]) continue;
        seen[f.idx()] = 1, ++crossing_faces;
        CGAL::Bbox_3 bb;
        for (auto v : CGAL::vertices_around_face(m->halfedge(f), *m)) bb += m->point(v).bbox();
        long lo[3], hi[3];
        for (int k = 0; k < 3; ++k) {
          lo[k] = std::max(0L, g.cell(k, bb.min(k)) - 2);
          hi[k] = std::min(static_cast<long>(g.dims[k]) - 1, g.cell(k, bb.max(k)) + 2);
        }
        for (long z = lo[2]; z <= hi[2]; ++z)
          for (long y = lo[1]; y <= hi[1]; ++y)
            for (long x = lo[0]; x <= hi[0]; ++x)
              avoid[g.index(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y), static_cast<std::uint32_t>(z))] = 1;
      }
  }
  return avoid;
}

// The crossing pairs of the output that the inputs did not have (core/internal/new_crossings.h:
// a pair is old only when both faces are unchanged faces of the same input).
struct SeamJudge {
  FaceCorners a, b;
  SeamJudge(const SurfaceMesh& ma, const SurfaceMesh& mb) : a(ma), b(mb) {}
  std::size_t new_crossings(const SurfaceMesh& m, const std::vector<FaceOrigin>& origin, bool across_inputs = true,
                            std::size_t verified_from = std::numeric_limits<std::size_t>::max()) const {
    std::vector<std::uint8_t> source(m.number_of_faces(), kUnknownSource);
    std::vector<char> unchanged(m.number_of_faces(), 0);
    for (auto f : m.faces()) {
      const FaceOrigin o = f.idx() < origin.size() ? origin[f.idx()] : FaceOrigin::seam;
      if (o == FaceOrigin::seam) continue;
      source[f.idx()] = static_cast<std::uint8_t>(o);
      unchanged[f.idx()] = (o == FaceOrigin::a ? a : b).contains(m, f);
    }
    return count_new_crossings(m, source, unchanged, across_inputs, verified_from);
  }
};

ComposeResult compose_surface_meshes(const SurfaceMesh& a, const std::vector<std::size_t>& keep_a, const SurfaceMesh& b,
                                     const std::vector<std::size_t>& keep_b, const ComposeOptions& opt,
                                     SurfaceMesh& out, SurfaceMesh* out_b) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!opt.stitch && !out_b)
    throw Error(ErrorCategory::invalid_argument, "compose: without stitching, a second output mesh is needed for B");
  MeshRequirements needs;
  require_mesh(a, needs, "mesh A");
  require_mesh(b, needs, "mesh B");
  for (const auto* k : {&keep_a, &keep_b}) {
    const bool is_a = k == &keep_a;
    const std::size_t nf = is_a ? a.number_of_faces() : b.number_of_faces();
    if (k->empty())
      throw Error(ErrorCategory::invalid_argument,
                  std::string("compose: no face of ") + (is_a ? "A" : "B") + " is marked to keep",
                  "select at least one face of each model that the result must contain");
    for (auto f : *k)
      if (f >= nf)
        throw Error(ErrorCategory::invalid_argument, std::string("compose: keep face ") + std::to_string(f) + " of " +
                                                         (is_a ? "A" : "B") + " is out of range (" +
                                                         std::to_string(nf) + " faces)");
  }
  if (!(opt.cap_cost >= 0) || !std::isfinite(opt.cap_cost))
    throw Error(ErrorCategory::invalid_argument,
                "compose: cap_cost is " + std::to_string(opt.cap_cost) + "; it must be finite and at least 0",
                "use 1 (the default) to charge the cut for the caps it leaves, or 0 for the paper's eq. 2");
  if (!(opt.voxel_size >= 0) || !std::isfinite(opt.voxel_size))
    throw Error(ErrorCategory::invalid_argument,
                "compose: voxel_size is " + std::to_string(opt.voxel_size) + "; it must be finite and at least 0",
                "give a positive voxel side, or 0 for the default grid");
  if (opt.smooth_iterations < 0)
    throw Error(ErrorCategory::invalid_argument,
                "compose: smooth_iterations is " + std::to_string(opt.smooth_iterations) + "; it must be at least 0",
                "give 0 for no smoothing, or the number of passes");
  Progress progress(opt.progress);
  ComposeResult r;
  out.clear();
  if (out_b) out_b->clear();

  std::array<double, 6> box;
  {
    CGAL::Bbox_3 bb;
    for (auto v : a.vertices()) bb += a.point(v).bbox();
    for (auto v : b.vertices()) bb += b.point(v).bbox();
    box = {bb.xmin(), bb.ymin(), bb.zmin(), bb.xmax(), bb.ymax(), bb.zmax()};
  }
  VoxelRaster raster;
  raster.grid = composition_grid(box, opt);
  r.grid = raster.grid;
  raster.bits.assign(raster.grid.size(), 0);
  auto t = std::chrono::steady_clock::now();
  rasterize_surface(a, opt.volume ? keep_in_volume(a, keep_a, raster.grid) : keep_a, voxel_a, voxel_keep_a, raster);
  if (!progress.report("rasterize", 0.5)) return r.status = ComposeStatus::cancelled, r;
  rasterize_surface(b, opt.volume ? keep_in_volume(b, keep_b, raster.grid) : keep_b, voxel_b, voxel_keep_b, raster);
  r.ms_rasterize = ms_since(t);
  if (!progress.report("cut", 0)) return r.status = ComposeStatus::cancelled, r;

  // The surface between the labels is interpolated over voxel centres, so it can reach into
  // a voxel next to one of the other label: constrained voxels' 26 neighbours are constrained
  // too (where that does not meet the other model's), which keeps the surface off them.
  if (!opt.volume) dilate_keep(raster);
  t = std::chrono::steady_clock::now();
  std::vector<float> custom;
  if (opt.voxel_distance) custom = opt.voxel_distance(raster);
  MinCutResult cut = min_cut(raster, opt.voxel_distance ? &custom : nullptr, false, opt.cap_cost);
  r.ms_cut = ms_since(t);
  r.voxel_kinds = cut.kinds;
  r.cut_cost = cut.cost;
  switch (cut.status) {
    case CutStatus::cut:
      break;
    case CutStatus::no_overlap:
      r.status = ComposeStatus::no_overlap;
      r.message = "the models do not meet in the transition volume: no voxel holds both surfaces";
      return r;
    case CutStatus::no_keep_a:
      r.status = ComposeStatus::no_keep_a;
      r.message = "no face of A marked to keep lies in the transition volume";
      return r;
    case CutStatus::no_keep_b:
      r.status = ComposeStatus::no_keep_b;
      r.message = "no face of B marked to keep lies in the transition volume";
      return r;
    case CutStatus::conflict: {
      const auto c = raster.grid.coords(cut.conflict_voxel);
      const auto lo = raster.grid.low_corner(c[0], c[1], c[2]);
      const double hh = 0.5 * raster.grid.h;
      r.status = ComposeStatus::conflict;
      r.message = "faces of A and of B marked to keep meet in one voxel, around (" + std::to_string(lo[0] + hh) + ", " +
                  std::to_string(lo[1] + hh) + ", " + std::to_string(lo[2] + hh) +
                  "): keep less of one model there, or use a finer resolution";
      return r;
    }
  }
  if (!progress.report("clip", 0)) return r.status = ComposeStatus::cancelled, r;

  t = std::chrono::steady_clock::now();
  std::vector<char> fixed_a(a.number_of_faces(), 0), fixed_b(b.number_of_faces(), 0);
  for (auto f : keep_a) fixed_a[f] = 1;
  for (auto f : keep_b) fixed_b[f] = 1;
  // The exact join (seam.h) on the default grid; the voxel clip and zipper below with a user
  // transition volume (the models leave the grid) or when the exact join cannot cut a model.
  JoinedModels joined;
  if (!opt.volume) {
    joined = join_on_transition_surface(a, b, raster, cut.labels, fixed_a, fixed_b, &cut.outside);
    // The surface cut a model where it crosses itself: cut again, away from those places.
    if (!joined.ok && joined.input_crosses) {
      const auto t_again = std::chrono::steady_clock::now();
      const std::vector<std::uint8_t> avoid = crossing_voxels(a, b, raster.grid, r.crossing_input_faces);
      MinCutResult again = min_cut(raster, opt.voxel_distance ? &custom : nullptr, false, opt.cap_cost, &avoid);
      r.ms_cut += ms_since(t_again);
      if (again.status == CutStatus::cut) {
        JoinedModels second = join_on_transition_surface(a, b, raster, again.labels, fixed_a, fixed_b, &again.outside);
        if (second.ok) {
          cut = std::move(again), joined = std::move(second);
          r.cut_cost = cut.cost;
          r.cut_avoided_crossings = true;
        }
      }
    }
  }
  if (opt.keep_surface) transition_surface_mesh(transition_surface(raster.grid, cut.labels), r.transition_surface);
  // What the guarantee promises, checked on the output: closed when both inputs are, no new
  // crossings. Otherwise `out` keeps the result and the status says what is wrong.
  const SeamJudge judge(a, b);
  auto judge_result = [&](const std::vector<FaceOrigin>& origin) {
    r.face_origin = origin;  // polygon_soup_to_polygon_mesh keeps the triangles' order
    r.open_loops = border_loop_count(out);
    r.pieces = piece_count(out);
    const bool closed_inputs = CGAL::is_closed(a) && CGAL::is_closed(b);
    if (closed_inputs && r.open_loops > 0) {
      r.status = ComposeStatus::open_seam;
      r.message = std::to_string(r.open_loops) +
                  " border loops are left open although both models are closed (a clipped border found no partner: "
                  "the cut crosses a part where only one model has surface); try other keep selections or another "
                  "resolution";
    } else if (r.new_self_intersections > 0) {
      r.status = ComposeStatus::self_intersecting;
      r.message = std::to_string(r.new_self_intersections) +
                  " pairs of faces cross that did not in the inputs (the seam folds where the two surfaces meet at a "
                  "shallow angle); try another resolution";
    } else if (100 * r.cap_points > out.number_of_vertices()) {
      r.status = ComposeStatus::capped;
      r.message = std::to_string(r.cap_points) + " of the " + std::to_string(out.number_of_vertices()) +
                  " vertices are on caps away from both models (the cut goes through a part only one model has, "
                  "and the result is closed there by a patch of the transition surface); keep more of that part, "
                  "or turn the models so that their parts overlap";
    } else if (r.pieces > 1 && piece_count(a) == 1 && piece_count(b) == 1) {
      r.status = ComposeStatus::split;
      r.message = "the result is in " + std::to_string(r.pieces) +
                  " pieces although A and B are one piece each (the cut left a part of one model apart from the "
                  "rest, closed by the seam); keep that part with the other constraints, or move the keep "
                  "selections";
    }
  };
  if (joined.ok) {
    r.exact_seam = true;
    r.ms_clip = ms_since(t);
    if (!progress.report("stitch", 0)) return r.status = ComposeStatus::cancelled, r;
    t = std::chrono::steady_clock::now();
    StitchedMesh& s = joined.mesh;
    // Where the surfaces coincide at the cut the curves coincide, and the seam between them
    // is a row of triangles of no area.
    internal::remove_seam_slivers(s, joined.fixed, 1e-7 * raster.grid.h);
    r.dropped_pieces = drop_loose_pieces(s, joined.fixed, joined.on_cut);
    r.seam_loops = joined.curves_a;
    if (!opt.stitch) {  // the two cut models, without the seam's faces
      StitchedMesh part[2];
      for (int side = 0; side < 2; ++side) {
        std::vector<std::uint32_t> number(s.points.size(), std::numeric_limits<std::uint32_t>::max());
        for (std::size_t i = 0; i < s.triangles.size(); ++i) {
          if (s.origin[i] != (side ? FaceOrigin::b : FaceOrigin::a)) continue;
          std::array<std::uint32_t, 3> tri;
          for (int k = 0; k < 3; ++k) {
            auto& n = number[s.triangles[i][k]];
            if (n == std::numeric_limits<std::uint32_t>::max())
              n = static_cast<std::uint32_t>(part[side].points.size()), part[side].points.push_back(s.points[s.triangles[i][k]]);
            tri[k] = n;
          }
          part[side].triangles.push_back(tri);
        }
      }
      soup_to_mesh(part[0].points, part[0].triangles, out);
      soup_to_mesh(part[1].points, part[1].triangles, *out_b);
      r.face_origin.assign(out.number_of_faces(), FaceOrigin::a);
      r.face_origin.insert(r.face_origin.end(), out_b->number_of_faces(), FaceOrigin::b);
    } else {
      const FarFromModels far(raster, a, b);
      if (opt.seam_strips) {
        SeamStripOptions so;
        so.must_go = [&](const std::array<double, 3>& p) { return far(Point_3(p[0], p[1], p[2])); };
        r.seam_strips = rebuild_seam_strips(s, so);
      }
      soup_to_mesh(s.points, s.triangles, out);
      // The rebuilt strips (at the end of the soup) were tested against every face already,
      // by the same rule, when the mesh's vertices are the soup's points.
      const bool same_points = out.number_of_vertices() == s.points.size() && out.number_of_faces() == s.triangles.size();
      r.new_self_intersections =
          judge.new_crossings(out, s.origin, true,
                              same_points ? std::min(r.seam_strips.first_new, s.triangles.size()) : s.triangles.size());
      r.cap_points = far_seam_points(out, s.origin, far);
      judge_result(s.origin);
    }
  } else {
    r.exact_seam_failure = joined.failure;
  SurfaceMesh ra = a, rb = b;
  refine_near_cut(ra, fixed_a, raster.grid, cut.labels);
  refine_near_cut(rb, fixed_b, raster.grid, cut.labels);
  const std::vector<std::uint8_t> zone = intersection_voxels(raster);
  const ClippedPart ca = clip_to_label(ra, raster.grid, cut.labels, 0, &zone);
  const ClippedPart cb = clip_to_label(rb, raster.grid, cut.labels, 1, &zone);
  r.ms_clip = ms_since(t);
  if (!progress.report("stitch", 0)) return r.status = ComposeStatus::cancelled, r;

  t = std::chrono::steady_clock::now();
  auto is_fixed = [&](const std::vector<char>& fixed, std::size_t f) { return f < fixed.size() && fixed[f]; };
  if (!opt.stitch) {
    soup_to_mesh(ca.points, ca.triangles, out);
    soup_to_mesh(cb.points, cb.triangles, *out_b);
    r.face_origin.assign(out.number_of_faces(), FaceOrigin::a);
    r.face_origin.insert(r.face_origin.end(), out_b->number_of_faces(), FaceOrigin::b);
  } else {
    StitchOptions so;
    so.pair_distance = 3 * raster.grid.h;
    so.fill_perimeter = 8 * raster.grid.h;
    so.smooth_iterations = opt.smooth_iterations;
    so.smooth_distance = opt.smooth_distance * raster.grid.h;
    so.smooth_weight = opt.smooth_weight;
    std::vector<std::uint8_t> fixed;
    for (auto f : ca.face_origin) fixed.push_back(is_fixed(fixed_a, f));
    for (auto f : cb.face_origin) fixed.push_back(is_fixed(fixed_b, f));
    StitchedMesh s = stitch(ca, cb, so, fixed);
    std::vector<std::uint8_t> cut_point(ca.on_cut);
    cut_point.insert(cut_point.end(), cb.on_cut.begin(), cb.on_cut.end());
    r.dropped_pieces = drop_loose_pieces(s, fixed, cut_point);
    r.seam_loops = s.paired_loops;
    r.open_loops = s.unpaired_loops;
    r.filled_loops = s.filled_loops;
    soup_to_mesh(s.points, s.triangles, out);
    // Zipping two loops that are not alike can fold the seam into a neighbouring face; more
    // smoothing unfolds it. Count the new crossings and smooth again while there are any
    // (up to a few rounds). When the mesh's vertices are the soup's points in order (no pinch
    // was split), a round only moves points; otherwise the mesh is rebuilt.
    auto same_numbering = [&] {
      if (out.number_of_vertices() != s.points.size()) return false;
      for (auto v : out.vertices())
        if (out.point(v) != Point_3(s.points[v.idx()][0], s.points[v.idx()][1], s.points[v.idx()][2])) return false;
      return true;
    };
    bool numbered = same_numbering();
    // The rounds count only what smoothing can change (pairs with a changed face); the final
    // count also takes unchanged faces of A against B.
    r.new_self_intersections = judge.new_crossings(out, s.origin, false);
    for (int round = 0; round < 6 && r.new_self_intersections > 0 && opt.smooth_weight > 0; ++round) {
      smooth_seam(s, 3, opt.smooth_weight);
      r.extra_smoothing += 3;
      if (numbered) {
        for (auto v : out.vertices())
          out.point(v) = Point_3(s.points[v.idx()][0], s.points[v.idx()][1], s.points[v.idx()][2]);
      } else {
        soup_to_mesh(s.points, s.triangles, out);
        numbered = same_numbering();
      }
      r.new_self_intersections = judge.new_crossings(out, s.origin, false);
    }
    r.new_self_intersections = judge.new_crossings(out, s.origin);
    judge_result(s.origin);
  }
  }
  r.ms_stitch = ms_since(t);
  if (opt.keep_labels) r.labels = std::move(cut.labels);
  r.ms_total = ms_since(t0);
  return r;
}

}  // namespace internal

const char* to_string(ComposeStatus s) noexcept {
  switch (s) {
    case ComposeStatus::composed:
      return "composed";
    case ComposeStatus::no_overlap:
      return "no_overlap";
    case ComposeStatus::no_keep_a:
      return "no_keep_a";
    case ComposeStatus::no_keep_b:
      return "no_keep_b";
    case ComposeStatus::conflict:
      return "conflict";
    case ComposeStatus::cancelled:
      return "cancelled";
    case ComposeStatus::open_seam:
      return "open_seam";
    case ComposeStatus::self_intersecting:
      return "self_intersecting";
    case ComposeStatus::capped:
      return "capped";
    case ComposeStatus::split:
      return "split";
  }
  return "unknown";
}

void split_edges_across_box(SurfaceMesh& m, const std::array<double, 3>& lo, const std::array<double, 3>& hi,
                            double max_length) {
  if (!(max_length > 0)) throw Error(ErrorCategory::invalid_argument, "split_edges_across_box: max_length must be > 0");
  const CGAL::Bbox_3 box(lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
  auto inside = [&](const Point_3& p) {
    return p.x() >= lo[0] && p.x() <= hi[0] && p.y() >= lo[1] && p.y() <= hi[1] && p.z() >= lo[2] && p.z() <= hi[2];
  };
  for (int round = 0; round < 8; ++round) {
    std::vector<SurfaceMesh::Edge_index> todo;
    for (auto e : m.edges()) {
      const Point_3 &p = m.point(m.vertex(e, 0)), &q = m.point(m.vertex(e, 1));
      if (inside(p) && inside(q)) continue;
      if (CGAL::squared_distance(p, q) <= max_length * max_length) continue;
      if (CGAL::do_intersect(Kernel::Segment_3(p, q), box)) todo.push_back(e);
    }
    if (todo.empty()) return;
    CGAL::Polygon_mesh_processing::split_long_edges(todo, max_length, m);
  }
}

VoxelGrid composition_grid(const std::array<double, 6>& models_box, const ComposeOptions& opt) {
  std::array<double, 6> box = opt.volume ? *opt.volume : models_box;
  for (int k = 0; k < 3; ++k)
    if (!(box[k + 3] > box[k]) || !std::isfinite(box[k]) || !std::isfinite(box[k + 3]))
      throw Error(ErrorCategory::invalid_argument, "compose: the transition volume is empty or not finite",
                  "give x0,y0,z0,x1,y1,z1 with x0 < x1, y0 < y1, z0 < z1");
  const double ext = std::max({box[3] - box[0], box[4] - box[1], box[5] - box[2]});
  constexpr double bytes_per_voxel = 40;  // raster, cut and labels (see min_cut)
  auto voxels_at = [&](double h) {
    double n = 1;
    for (int k = 0; k < 3; ++k) n *= std::ceil((box[k + 3] - box[k]) / h) + (opt.volume ? 0 : 2);
    return n;
  };
  double h;
  const bool explicit_choice = opt.resolution > 0 || opt.voxel_size > 0;
  if (opt.resolution > 0)
    h = ext / opt.resolution;
  else if (opt.voxel_size > 0)
    h = opt.voxel_size;
  else {
    h = ext / std::max<std::uint32_t>(1, opt.default_resolution);
    for (int i = 0; i < 400 && voxels_at(h) * bytes_per_voxel > static_cast<double>(opt.memory_budget); ++i) h *= 1.1;
  }
  const double need = voxels_at(h) * bytes_per_voxel;
  if (need > static_cast<double>(opt.memory_budget))
    throw Error(ErrorCategory::resource_limit,
                "compose: " + std::to_string(static_cast<long long>(voxels_at(h))) + " voxels would need about " +
                    std::to_string(static_cast<long long>(need / (1 << 20))) + " MiB, over the budget of " +
                    std::to_string(opt.memory_budget >> 20) + " MiB",
                explicit_choice ? "choose a coarser resolution or a larger memory_budget"
                                : "the memory budget is too small for any grid: give a larger memory_budget");
  if (voxels_at(h) > double(std::size_t(1) << 29))
    throw Error(ErrorCategory::resource_limit, "compose: more than 2^29 voxels", "choose a coarser resolution");
  VoxelGrid g;
  g.h = h;
  for (int k = 0; k < 3; ++k) {
    const std::uint32_t n = static_cast<std::uint32_t>(std::ceil((box[k + 3] - box[k]) / h));
    g.dims[k] = std::max<std::uint32_t>(1, n) + (opt.volume ? 0 : 2);
    g.origin[k] = opt.volume ? box[k] : box[k] - h;  // one voxel of padding around the models
  }
  return g;
}

}  // namespace graft
