// SPDX-License-Identifier: GPL-3.0-or-later
// Soft-ICP snapping and merging: the driver that sequences the stages under internal/
// (definitions; compiled once into graft::instances by src/instances/snapping.cpp).
#pragma once

#include <graft/snapping/internal/correspondence.h>
#include <graft/snapping/internal/crossings.h>
#include <graft/snapping/internal/loop_pairing.h>
#include <graft/snapping/internal/overlap_cut.h>
#include <graft/snapping/internal/shared_join.h>
#include <graft/snapping/internal/region_fit.h>
#include <graft/snapping/internal/snap_merge.h>
#include <graft/snapping/internal/snap_region.h>
#include <graft/snapping/internal/soft_icp.h>
#include <graft/snapping/snap_impl.h>

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>

#include <queue>
#include <mutex>
#include <set>
#include <unordered_set>
#include <CGAL/Polygon_mesh_processing/shape_predicates.h>

namespace graft {
namespace internal {
namespace snapping {

inline void to_mesh(const SurfaceMesh& in, const Part& p, SurfaceMesh& out) {
  out = in;
  std::size_t i = 0;
  for (auto v : out.vertices()) {
    const V3& x = p.pos[i++];
    out.point(v) = Point_3(x[0], x[1], x[2]);
  }
}

inline Transform to_transform(const Affine& t) {
  Transform::Matrix m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m[4 * r + c] = t.A(r, c);
    m[4 * r + 3] = t.b[r];
  }
  return Transform::from_matrix(m);
}

}  // namespace snapping

inline void check_snap_options(const SnapOptions& o) {
  auto bad = [](const std::string& what, const std::string& hint) {
    throw Error(ErrorCategory::invalid_argument, "snap: " + what, hint);
  };
  if (!(o.elasticity >= 1 && o.elasticity <= 10))
    bad("elasticity must be in [1, 10]", "1 moves the parts most, 10 least");
  if (o.iterations < 1 || o.iterations > 1000) bad("iterations must be in [1, 1000]", "the paper's runs use about 10");
  for (double w : o.weights)
    if (!(w >= 0) || !std::isfinite(w)) bad("weights must be finite and >= 0", "give three, like 0.6,0.2,0.2");
  if (!(o.weights[0] > 0)) bad("the distance weight w1 must be > 0", "the correspondence needs a positional term");
  if (!(o.pair_distance > 0) || !(o.max_gap > 0) || !(o.search_distance > 0))
    bad("pair_distance, max_gap and search_distance must be > 0", "the defaults are 2, 0.5 and 4");
  if (!(o.rigid_distance >= 0.25) || !std::isfinite(o.rigid_distance))
    bad("rigid_distance must be finite and >= 0.25", "it is in units of the snapping region's size");
  if (o.leaf_size < 4 || o.leaf_size > 4096) bad("leaf_size must be in [4, 4096]", "the default is 24");
  if (o.max_samples < 16) bad("max_samples must be >= 16", "the default is 1024");
  if (!(o.tolerance >= 0)) bad("tolerance must be >= 0", "0 runs every iteration");
  if (o.remesh_rings < 0 || o.remesh_iterations < 0 || o.unfold_rounds < 0)
    bad("remesh_rings, remesh_iterations and unfold_rounds must be >= 0", "");
  if ((o.loop_a < 0) != (o.loop_b < 0)) bad("give both loop_a and loop_b, or neither", "");
}

namespace snapping {

// A copy of `m` whose edges near its border (both ends within `reach` of a border vertex,
// along the edges) are split to at most `max_length`: the same surface, with more points
// where a thin overlap needs them. Returns the number of vertices added.
inline std::size_t refine_near_border(const SurfaceMesh& m, double reach, double max_length, SurfaceMesh& out) {
  out = m;
  const std::size_t before = out.number_of_vertices();
  std::vector<double> d(out.num_vertices(), inf);
  using Entry = std::pair<double, std::uint32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  for (auto v : out.vertices())
    if (out.is_border(v, false)) d[v.idx()] = 0, queue.push({0.0, static_cast<std::uint32_t>(v.idx())});
  while (!queue.empty()) {
    const auto [dv, vi] = queue.top();
    queue.pop();
    const SurfaceMesh::Vertex_index v(vi);
    if (dv > d[vi] || dv > reach) continue;
    for (auto h : CGAL::halfedges_around_target(out.halfedge(v), out)) {
      const auto u = out.source(h);
      const double du = dv + std::sqrt(CGAL::squared_distance(out.point(u), out.point(v)));
      if (du < d[u.idx()]) d[u.idx()] = du, queue.push({du, static_cast<std::uint32_t>(u.idx())});
    }
  }
  std::vector<SurfaceMesh::Edge_index> near;
  for (auto e : out.edges())
    if (d[out.vertex(e, 0).idx()] <= reach && d[out.vertex(e, 1).idx()] <= reach) near.push_back(e);
  if (!near.empty()) CGAL::Polygon_mesh_processing::split_long_edges(near, max_length, out);
  return out.number_of_vertices() - before;
}

}  // namespace snapping

std::vector<std::vector<std::size_t>> boundary_loops_of(const SurfaceMesh& m) {
  // Halfedges only: any polygon mesh. Same numbering and order as make_part's loops.
  std::vector<std::size_t> number(m.num_vertices() + m.number_of_removed_vertices(), 0);
  std::size_t n = 0;
  for (auto v : m.vertices()) number[v.idx()] = n++;
  std::vector<char> seen(m.num_halfedges() + m.number_of_removed_halfedges(), 0);
  std::vector<std::vector<std::size_t>> out;
  for (auto h : m.halfedges()) {
    if (!m.is_border(h) || seen[h.idx()]) continue;
    std::vector<std::size_t> loop;
    for (auto x = h; !seen[x.idx()]; x = m.next(x)) seen[x.idx()] = 1, loop.push_back(number[m.source(x).idx()]);
    std::rotate(loop.begin(), std::min_element(loop.begin(), loop.end()), loop.end());
    out.push_back(std::move(loop));
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a[0] < b[0]; });
  return out;
}


SnapResult snap_surface_meshes(const SurfaceMesh& a, const SurfaceMesh& b, const SnapOptions& opt, SurfaceMesh& out_a,
                               SurfaceMesh& out_b, SurfaceMesh* merged) {
  SnapResult r = snap_once(a, b, opt, out_a, out_b, merged);
  // Too thin to fit on these tessellations: refused as a thin overlap; or merged flawed after
  // a pair of loops was refused as thin (its loops left open), or without a fit (the region
  // fit found fewer than a dozen pairs and did not move B), or merged flawed at all when the
  // parts are coarse (under kCoarseFaces faces together: on the scoreboard's CAD and thin
  // cases their overlap held too few points to cut and zip; larger parts have the points, and
  // refining them costs seconds).
  constexpr std::size_t kCoarseFaces = 60000;
  const bool coarse = a.number_of_faces() + b.number_of_faces() < kCoarseFaces;
  const bool retry_flawed = r.status == SnapStatus::merge_flawed &&
                            (coarse || r.thin_overlap || (r.fit_pairs < 12 && !(r.fit_after < r.fit_before)));
  if (!opt.refine_thin_overlap || !((r.status == SnapStatus::not_enough_overlap && r.thin_overlap) || retry_flawed))
    return r;
  // The parts face each other but overlap by less than two edges (or so few of B's points lie
  // on A that the fit had nothing to hold): on coarse parts that overlap holds too few points
  // to fit and cut. Split the edges within six mean edges of both borders
  // to half the parts' mean edge (the surface is unchanged) and try once more; keep the first
  // answer if the second is no better. (On the scoreboard's snap family a third of the edge
  // made 89 cases succeed, half 92.)
  const double edge = 0.5 * (r.mean_edge_a + r.mean_edge_b);
  SurfaceMesh fine_a, fine_b;
  const std::size_t added = snapping::refine_near_border(a, 6 * edge, edge / 2, fine_a) +
                            snapping::refine_near_border(b, 6 * edge, edge / 2, fine_b);
  if (added == 0) return r;
  SurfaceMesh try_a, try_b, try_m;
  SnapResult again = snap_once(fine_a, fine_b, opt, try_a, try_b, merged ? &try_m : nullptr, true);
  if (again.status == SnapStatus::not_enough_overlap || again.status == SnapStatus::cancelled) return r;
  again.refined_points = added;
  // A flawed merge of the refined parts, or one joined on what they share: the user's parts,
  // each point where the snap put it (refining keeps the vertices and their indices and adds
  // the new ones after them), may share their overlap exactly; joined on it, the result holds
  // only the user's faces, and is preferred.
  if (merged && (again.status == SnapStatus::merge_flawed || again.shared_triangles > 0)) {
    SurfaceMesh ma = a, mb = b;
    for (auto v : ma.vertices()) ma.point(v) = try_a.point(SurfaceMesh::Vertex_index(v.idx()));
    for (auto v : mb.vertices()) mb.point(v) = try_b.point(SurfaceMesh::Vertex_index(v.idx()));
    const snapping::Part pa = snapping::make_part(ma), pb = snapping::make_part(mb);
    std::vector<std::uint32_t> all_a(pa.size()), all_b(pb.size());
    std::iota(all_a.begin(), all_a.end(), 0u);
    std::iota(all_b.begin(), all_b.end(), 0u);
    SurfaceMesh joined;
    SnapResult s = again;
    if (snapping::merge_shared(pa, pb, all_a, all_b, false, joined, s) && s.new_self_intersections == 0) {
      // Each snapped pair of loops joined: that many loops fewer on each side, and no more
      // pieces than the parts' own less one per pair.
      const std::size_t loops = boundary_loops_of(a).size() + boundary_loops_of(b).size();
      const std::size_t pieces = piece_count(a) + piece_count(b);
      const std::size_t pairs = s.pairs.size();
      s.pieces = piece_count(joined);
      if (loops >= 2 * pairs && pieces >= pairs && s.open_loops <= loops - 2 * pairs && s.pieces <= pieces - pairs) {
        s.status = SnapStatus::snapped;
        s.message.clear();
        s.lost_points = 0, s.lost_distance = 0, s.added_distance = 0, s.welded_points = 0;
        out_a = std::move(ma), out_b = std::move(mb);
        *merged = std::move(joined);
        return s;
      }
    }
  }
  // After a flawed merge the retry replaces it only when it settled: a clean merge on which
  // Soft-ICP met its tolerance before the iterations ran out (or, above, the user's parts
  // sharing their overlap exactly where it put them, whatever the iterations). One that did
  // not settle, on the scoreboard, was a part that had slid along an overlap which did not
  // hold it: a clean seam with the far part turned.
  if (retry_flawed && !(again.status == SnapStatus::snapped && again.iterations < opt.iterations)) return r;
  out_a = std::move(try_a), out_b = std::move(try_b);
  if (merged) *merged = std::move(try_m);
  return again;
}

SnapResult snap_once(const SurfaceMesh& a, const SurfaceMesh& b, const SnapOptions& opt, SurfaceMesh& out_a,
                     SurfaceMesh& out_b, SurfaceMesh* merged, bool refined) {
  using namespace snapping;
  const auto t0 = std::chrono::steady_clock::now();
  check_snap_options(opt);
  {
    const void* outs[3] = {&out_a, &out_b, merged};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (outs[i] && (outs[i] == static_cast<const void*>(&a) || outs[i] == static_cast<const void*>(&b) ||
                        (j > i && outs[i] == outs[j])))
          throw Error(ErrorCategory::invalid_argument,
                      "snap: an output is an input or another output (they are written at the same time)",
                      "give distinct meshes for out_a, out_b and merged");
  }
  MeshRequirements needs;
  MeshReport report_a, report_b;
  both([&] { report_a = inspect_mesh(a, inspection_for(needs)); },
       [&] { report_b = inspect_mesh(b, inspection_for(needs)); });
  require(report_a, needs, "part A");
  require(report_b, needs, "part B");
  SnapResult r;
  out_a.clear();
  out_b.clear();
  if (merged) merged->clear();
  Progress progress(opt.progress);
  auto cancelled = [&] {
    r.status = SnapStatus::cancelled;
    r.message = "cancelled";
    return r;
  };
  auto t = std::chrono::steady_clock::now();
  Part pa, pb;
  both([&] { pa = make_part(a); }, [&] { pb = make_part(b); });
  if (pa.loops.empty() || pb.loops.empty()) {
    r.status = SnapStatus::no_boundary_loop;
    r.message = std::string("part ") + (pa.loops.empty() ? "A" : "B") +
                " has no boundary loop: snapping joins parts along their open borders; cut the part open first";
    return r;
  }
  if (opt.loop_a >= static_cast<int>(pa.loops.size()) || opt.loop_b >= static_cast<int>(pb.loops.size())) {
    r.status = SnapStatus::no_boundary_loop;
    r.message = "the loop asked for does not exist: A has " + std::to_string(pa.loops.size()) + " loops, B " +
                std::to_string(pb.loops.size());
    return r;
  }
  Plan plan = pair_loops(pa, pb, opt);

  // Stage 1, regions: probe, drop the pairs that do not overlap, and probe again until every
  // pair left passes (dropping a loop changes which points the others reach). `wide` also
  // asks for regions at least two edges wide on both parts.
  Probe qa, qb;
  std::string why;
  bool thin = false;          // the first pair refused was refused for a thin overlap
  bool thin_dropped = false;  // some pair was refused for a thin overlap
  r.mean_edge_a = pa.mean_edge, r.mean_edge_b = pb.mean_edge;
  auto select_pairs = [&](Plan plan, bool wide_needed, const SnapOptions& o) {
    while (!plan.loop_a.empty()) {
      both([&] { qa = probe(pa, plan.loop_a, pb, plan.loop_b, o); },
           [&] { qb = probe(pb, plan.loop_b, pa, plan.loop_a, o); });
      Plan kept;
      for (std::size_t k = 0; k < plan.loop_a.size(); ++k) {
        const int i = plan.loop_a[k], j = plan.loop_b[k];
        const bool gap_ok =
            qa.gap[k] <= o.max_gap * pb.loop_radius[j] && qb.gap[k] <= o.max_gap * pa.loop_radius[i];
        const bool wide = qa.R_plain[k] >= 2 * pa.mean_edge && qb.R_plain[k] >= 2 * pb.mean_edge;
        if (gap_ok && (wide || !wide_needed)) {
          kept.loop_a.push_back(i), kept.loop_b.push_back(j);
          continue;
        }
        thin_dropped = thin_dropped || gap_ok;
        if (why.empty()) {
          thin = gap_ok;
          why = !gap_ok ? "loop " + std::to_string(i) + " of A and loop " + std::to_string(j) +
                              " of B are too far from the other part (median gap " +
                              std::to_string(std::max(qa.gap[k], qb.gap[k])) + ")"
                        : "the parts overlap by less than two edges at loop " + std::to_string(i) + " of A";
        }
      }
      if (kept.loop_a.size() == plan.loop_a.size()) break;
      plan = kept;
    }
    return plan;
  };
  const double edge = 0.5 * (pa.mean_edge + pb.mean_edge);
  Zone za, zb;
  // Stage 2, region fit (internal/region_fit.h): register the parts' strips along their loops
  // rigidly (the probe's points: a placement that barely overlaps still has a strip to fit),
  // then find the regions again where the parts now lie.
  Affine pre_a, pre_b;  // applied to the parts before Soft-ICP
  bool held = false;    // the fit put B where the overlap says
  // The fit is given the pairs whose gap is up to twice max_gap: a loop small beside the
  // placement's error (a cactus's arm, a tail) still has a strip for the fit to register, and
  // after the fit its pair must pass max_gap itself.
  SnapOptions loose = opt;
  loose.max_gap = 2 * opt.max_gap;
  plan = select_pairs(plan, false, loose);
  const std::string why_loose = why;  // why a pair was refused even so (reported if nothing is left)
  if (!plan.loop_a.empty()) {
    const RegionFit fit = fit_regions(pa, pb, qb.growth, qb.R_plain, edge);
    r.fit_before = fit.before, r.fit_after = fit.after, r.fit_pairs = fit.pairs;
    // Regions under two edges wide are refused below unless the fit shows that the overlap
    // holds B: enough of B's points lie on A after it, to a tenth of an edge.
    held = fit.pairs >= 12 && fit.after <= 0.1 * edge;
    if (fit.improved) {
      // The parts as they lie, kept, with the number of pairs that pass max_gap there: a fit
      // that slides B along a surface that does not hold it (a cylinder's axis, a turn round
      // it) can carry the loops apart, and then the placement given is the better start.
      const Plan before = plan;
      const std::size_t passing = select_pairs(plan, false, opt).loop_a.size();
      const auto rest_a = pa.rest, rest_b = pb.rest;
      const auto centre_a = pa.loop_centre, centre_b = pb.loop_centre;
      if (opt.anchor_a) {
        pre_b = fit.motion;
      } else {  // both move, halfway each
        pre_b = half_of(fit.motion);
        pre_a = inverse(pre_b);
      }
      for (auto* pp : {&pa, &pb}) {
        const Affine& m = pp == &pa ? pre_a : pre_b;
        for_blocks(pp->size(), 4096, [&](std::size_t begin, std::size_t end) {
          for (std::size_t v = begin; v < end; ++v) pp->rest[v] = m(pp->rest[v]), pp->pos[v] = pp->rest[v];
        });
        for (auto& c : pp->loop_centre) c = m(c);
      }
      // Where the fit put B, loops that were too far apart to pair as placed may face each
      // other (a small loop, a tail's or a horn's, is allowed a gap of half its radius, and the
      // placement's error is the whole part's): pair all loops again.
      plan = pair_loops(pa, pb, opt);  // (the loops asked for, when given)
      if (select_pairs(plan, false, opt).loop_a.size() < passing) {
        pa.rest = rest_a, pb.rest = rest_b, pa.pos = rest_a, pb.pos = rest_b;
        pa.loop_centre = centre_a, pb.loop_centre = centre_b;
        pre_a = pre_b = Affine();
        plan = before;
        held = false;
        r.fit_after = r.fit_before;
      }
    }
  }
  why.clear();
  thin = thin_dropped = false;
  plan = select_pairs(plan, !held, opt);
  r.thin_overlap = thin_dropped;
  if (plan.loop_a.empty()) {
    r.status = SnapStatus::not_enough_overlap;
    r.thin_overlap = thin;
    if (why.empty()) why = why_loose;
    r.message = (why.empty() ? std::string("no loop of A faces a loop of B") : why) +
                ": drag the parts so that their open ends overlap";
    return r;
  }
  both([&] { build_zone(pa, plan.loop_a, qa, opt, za); }, [&] { build_zone(pb, plan.loop_b, qb, opt, zb); });
  // A region under an edge wide has too few points to snap, unless the fit laid B on A (held):
  // then the parts share that overlap as they lie and the merge joins them on it.
  const double least = held ? 0.25 : 1.0;
  for (std::size_t k = 0; k < plan.loop_a.size(); ++k)
    if (!(za.R[k] >= least * pa.mean_edge) || !(zb.R[k] >= least * pb.mean_edge)) {
      r.status = SnapStatus::not_enough_overlap;
      r.thin_overlap = true;
      r.message = std::string("the parts overlap by less than ") + (held ? "a quarter of an edge" : "an edge") +
                  " at loop " + std::to_string(plan.loop_a[k]) +
                  " of A: drag the parts so that their open ends overlap";
      return r;
    }
  for (std::size_t k = 0; k < plan.loop_a.size(); ++k) {
    SnapLoopPair lp;
    lp.loop_a = plan.loop_a[k], lp.loop_b = plan.loop_b[k];
    lp.region_a = za.R[k], lp.region_b = zb.R[k];
    for (std::size_t i = 0; i < za.region.size(); ++i)
      lp.region_vertices_a += za.inner[i] && za.pair[za.region[i]] == int(k);
    for (std::size_t i = 0; i < zb.region.size(); ++i)
      lp.region_vertices_b += zb.inner[i] && zb.pair[zb.region[i]] == int(k);
    r.pairs.push_back(lp);
  }
  r.zone_vertices_a = za.vertex.size(), r.zone_vertices_b = zb.vertex.size();
  r.ms_regions = ms_since(t);
  if (!progress.report("regions", 1)) return cancelled();

  MatchScales scales = match_scales(za, zb);
  vertex_normals(pa, za, za.normal);
  vertex_normals(pb, zb, zb.normal);
  {
    // The correspondence before the snap: on these regions, with the fit undone.
    const Affine undo_a = inverse(pre_a), undo_b = inverse(pre_b);
    std::vector<V3> keep_a, keep_b;
    for (auto v : za.vertex) keep_a.push_back(pa.pos[v]), pa.pos[v] = undo_a(pa.pos[v]);
    for (auto v : zb.vertex) keep_b.push_back(pb.pos[v]), pb.pos[v] = undo_b(pb.pos[v]);
    vertex_normals(pa, za, za.normal);
    vertex_normals(pb, zb, zb.normal);
    const Stats placed = match_stats(pa, za, pb, zb, opt, scales, edge);
    r.mean_before = placed.mean, r.max_before = placed.max;
    for (std::size_t i = 0; i < za.vertex.size(); ++i) pa.pos[za.vertex[i]] = keep_a[i];
    for (std::size_t i = 0; i < zb.vertex.size(); ++i) pb.pos[zb.vertex[i]] = keep_b[i];
    vertex_normals(pa, za, za.normal);
    vertex_normals(pb, zb, zb.normal);
  }
  const double Rmean = scales.length, kscale = scales.curvature;
  const double tol = opt.tolerance * edge;
  for (int it = 1; it <= opt.iterations; ++it) {
    const bool move_a = !opt.anchor_a && (it % 2 == 1);
    Part& p = move_a ? pa : pb;
    Part& q = move_a ? pb : pa;
    Zone& zp = move_a ? za : zb;
    Zone& zq = move_a ? zb : za;
    t = std::chrono::steady_clock::now();
    vertex_normals(p, zp, zp.normal);
    vertex_normals(q, zq, zq.normal);
    Matches m;
    match(p, zp, q, zq, region_tree(q, zq), opt.weights, Rmean, kscale, m);
    reject_far(m, 3.0, edge);
    r.ms_correspondence += ms_since(t);
    const Stats st = stats_of(m);
    if (st.count == 0) break;
    // Converged when most matches have met: the median, not the mean, which a few matches
    // beyond the overlap keep up (Soft-ICP would chase them and drift).
    if (st.median <= tol) break;
    t = std::chrono::steady_clock::now();
    soft_icp_step(p, zp, m, static_cast<double>(it) / opt.iterations, opt.elasticity, opt);
    r.ms_transforms += ms_since(t);
    r.iterations = it;
    if (!progress.report("soft-icp", static_cast<double>(it) / opt.iterations)) return cancelled();
  }
  vertex_normals(pa, za, za.normal);
  vertex_normals(pb, zb, zb.normal);
  {
    const Stats st = match_stats(pa, za, pb, zb, opt, scales, edge);
    r.mean_after = st.mean, r.max_after = st.max;
  }
  // Points outside the zones take their part's global transform.
  for (auto* pz : {&za, &zb}) {
    Part& p = pz == &za ? pa : pb;
    for_blocks(p.size(), 4096, [&](std::size_t begin, std::size_t end) {
      for (std::size_t v = begin; v < end; ++v)
        if (pz->local[v] == none) p.pos[v] = pz->global(p.rest[v]);
    });
  }
  // How far each part moved from where it was put, against how far apart the parts were.
  for (auto* pp : {&pa, &pb}) {
    const SurfaceMesh& m = pp == &pa ? a : b;
    double moved = 0;
    std::size_t i = 0;
    for (auto v : m.vertices()) {
      const auto& q = m.point(v);
      moved = std::max(moved, dist(pp->pos[i++], V3{q.x(), q.y(), q.z()}));
    }
    (pp == &pa ? r.moved_a : r.moved_b) = moved;
  }
  r.rigid_a = to_transform(pre_a.then(za.global));
  r.rigid_b = to_transform(pre_b.then(zb.global));
  // The deformed parts are written while the merge runs (it reads the parts, not the outputs).
  t = std::chrono::steady_clock::now();
  MergeFlaws flaws;
  if (opt.merge && merged)
    both(
        [&] {
          to_mesh(a, pa, out_a);
          to_mesh(b, pb, out_b);
        },
        [&] { flaws = merge(pa, za, pb, zb, opt, held, refined, *merged, r); });
  else
    both([&] { to_mesh(a, pa, out_a); }, [&] { to_mesh(b, pb, out_b); });
  if (opt.merge && merged) {
    r.ms_merge = ms_since(t);
    if (flaws.flawed) {
      r.status = SnapStatus::merge_flawed;
      r.message = flaws.message;
    }
    // Soft-ICP brings the regions onto each other; when it closed less than 70% of the gap
    // they had as placed (and they are still a tenth of an edge apart) the merge has bridged
    // a gap the snap left, and the result is not where either part says. A shared join (the
    // parts lie on each other to rounding where they overlap, and no triangle is added)
    // bridges nothing: there the regions' distances measure matches between other sheets.
    const double edge = 0.5 * (pa.mean_edge + pb.mean_edge);
    if (r.mean_after > 0.3 * r.mean_before && r.mean_after > 0.1 * edge && r.shared_triangles == 0) {
      r.status = SnapStatus::merge_flawed;
      r.message = "the snap closed only " + std::to_string(static_cast<int>(100 * (1 - r.mean_after / r.mean_before))) +
                  "% of the gap between the regions (mean " + std::to_string(r.mean_before) + " -> " +
                  std::to_string(r.mean_after) + "), so the merged mesh bridges what is left" +
                  (flaws.flawed ? "; and " + flaws.message : std::string(": try a wider overlap"));
    }
    progress.report("merge", 1);
  }
  r.ms_total = ms_since(t0);
  return r;
}

}  // namespace internal

const char* to_string(SnapStatus s) noexcept {
  switch (s) {
    case SnapStatus::snapped:
      return "snapped";
    case SnapStatus::not_enough_overlap:
      return "not_enough_overlap";
    case SnapStatus::no_boundary_loop:
      return "no_boundary_loop";
    case SnapStatus::cancelled:
      return "cancelled";
    case SnapStatus::merge_flawed:
      return "merge_flawed";
  }
  return "unknown";
}

}  // namespace graft
