// SPDX-License-Identifier: GPL-3.0-or-later
// Definitions for seam_strip.h (compiled into graft::instances).
#pragma once

#include <graft/composition/internal/zip.h>
#include <graft/composition/seam_strip.h>
#include <graft/core/internal/new_crossings.h>

#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/box_intersection_d.h>

#include <algorithm>
#include <limits>
#include <unordered_map>
#include <unordered_set>

namespace graft {
namespace internal {
inline double squared_distance(const std::array<double, 3>& p, const std::array<double, 3>& q) {
  const double x = p[0] - q[0], y = p[1] - q[1], z = p[2] - q[2];
  return x * x + y * y + z * z;
}
}  // namespace internal

SeamStrips rebuild_seam_strips(StitchedMesh& s, const SeamStripOptions& opt) {
  SeamStrips r;
  using Tri = std::array<std::uint32_t, 3>;
  constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
  const std::size_t nt = s.triangles.size(), np = s.points.size();
  r.first_new = nt;
  auto key = [](std::uint32_t u, std::uint32_t v) { return (std::uint64_t(u) << 32) | v; };  // directed

  // Regions: seam triangles joined through their edges; only those with points of their own.
  std::vector<char> model_point(np, 0);
  bool any_seam = false;
  for (std::size_t t = 0; t < nt; ++t) {
    if (s.origin[t] != FaceOrigin::seam) {
      for (auto v : s.triangles[t]) model_point[v] = 1;
    } else {
      any_seam = true;
    }
  }
  if (!any_seam) return r;
  // The directed edges by their first point (u -> v of triangle t as (v, t) in u's range).
  std::vector<std::uint32_t> first(np + 1, 0);
  for (const auto& t : s.triangles)
    for (auto v : t) ++first[v + 1];
  for (std::size_t i = 0; i < np; ++i) first[i + 1] += first[i];
  std::vector<std::pair<std::uint32_t, std::uint32_t>> out_edges(first[np]);
  {
    std::vector<std::uint32_t> fill(first.begin(), first.end() - 1);
    for (std::uint32_t t = 0; t < nt; ++t)
      for (int k = 0; k < 3; ++k) out_edges[fill[s.triangles[t][k]]++] = {s.triangles[t][(k + 1) % 3], t};
  }
  auto tri_with = [&](std::uint32_t u, std::uint32_t v) {  // the triangle with the edge u -> v
    for (std::uint32_t i = first[u]; i < first[u + 1]; ++i)
      if (out_edges[i].first == v) return out_edges[i].second;
    return none;
  };
  for (std::uint32_t u = 0; u < np; ++u)  // not an oriented manifold: leave it as it is
    for (std::uint32_t i = first[u]; i < first[u + 1]; ++i)
      for (std::uint32_t j = i + 1; j < first[u + 1]; ++j)
        if (out_edges[i].first == out_edges[j].first) return r;
  auto across = [&](std::uint32_t u, std::uint32_t v) { return tri_with(v, u); };  // the triangle with v -> u
  std::vector<std::uint32_t> region_of(nt, none);
  std::vector<std::vector<std::uint32_t>> regions;
  for (std::uint32_t t0 = 0; t0 < nt; ++t0) {
    if (s.origin[t0] != FaceOrigin::seam || region_of[t0] != none) continue;
    const auto id = static_cast<std::uint32_t>(regions.size());
    std::vector<std::uint32_t> members{t0};
    region_of[t0] = id;
    for (std::size_t i = 0; i < members.size(); ++i) {
      const Tri& tr = s.triangles[members[i]];
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t o = across(tr[k], tr[(k + 1) % 3]);
        if (o != none && s.origin[o] == FaceOrigin::seam && region_of[o] == none) region_of[o] = id, members.push_back(o);
      }
    }
    regions.push_back(std::move(members));
  }

  // Each region's border: its loops (in the region's direction: u -> v of a region triangle
  // whose v -> u is not in the region) and the model beyond each border edge.
  struct Border {
    std::vector<std::vector<std::uint32_t>> loops;
    std::unordered_map<std::uint32_t, std::uint32_t> next;
    std::unordered_map<std::uint32_t, FaceOrigin> beyond;  // per border edge u -> next[u]
  };
  std::vector<Border> borders(regions.size());
  std::vector<std::vector<Tri>> rebuilt(regions.size());  // empty: the region keeps its own
  std::vector<int> tried(regions.size(), 0);                // 1: the strip, 2: also CGAL's patch
  const auto& P = s.points;
  auto third = [&](std::uint32_t u, std::uint32_t v, std::size_t id) {  // of the model triangle with u -> v
    const std::uint32_t o = tri_with(u, v);
    if (o == none || region_of[o] == id) return none;
    const Tri& t = s.triangles[o];
    for (int k = 0; k < 3; ++k)
      if (t[k] != u && t[k] != v) return t[k];
    return none;
  };
  // Valid: no repeated or collinear corners, no directed edge twice, no edge the rest of the
  // soup has (the region's own inner edges are replaced, its border edges kept).
  auto valid = [&](const std::vector<Tri>& tris, std::size_t id) {
    if (tris.empty()) return false;
    const auto& next = borders[id].next;
    std::unordered_set<std::uint64_t> made;
    for (const auto& t : tris) {
      const Point_3 p[3] = {{P[t[0]][0], P[t[0]][1], P[t[0]][2]},
                            {P[t[1]][0], P[t[1]][1], P[t[1]][2]},
                            {P[t[2]][0], P[t[2]][1], P[t[2]][2]}};
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || CGAL::collinear(p[0], p[1], p[2])) return false;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t u = t[k], v = t[(k + 1) % 3];
        if (!made.insert(key(u, v)).second) return false;
        const std::uint32_t same = tri_with(u, v), opposite = tri_with(v, u);
        if (same != none && region_of[same] != id) return false;
        const auto nt_u = next.find(u);
        if (opposite != none && region_of[opposite] != id && !(nt_u != next.end() && nt_u->second == v))
          return false;
      }
    }
    return true;
  };
  // The least-length strip (internal::zip_optimally) between A(0..na) and B(0..nb); A runs
  // against the region's border (the direction of the faces beyond it), B along it.
  auto strip = [&](std::size_t id, std::size_t na, std::size_t nb, auto A, auto B) {
    StitchedMesh zip;
    internal::zip_optimally(
        P, na, nb, A, B, [&](std::uint32_t u, std::uint32_t v) { return third(u, v, id); }, opt.fold_weight, zip);
    return zip.triangles;
  };
  // The strip over a region: round an annulus (two loops) from their closest points, or along
  // a lens (one loop whose border is one run of edges with A's faces beyond and one with B's,
  // meeting at the two points X and Y where the curves cross): between the runs' inner points,
  // closed by a triangle at each end.
  auto zip_region = [&](std::size_t id) {
    const Border& bd = borders[id];
    std::vector<Tri> tris;
    if (bd.loops.size() == 2) {
      std::vector<std::uint32_t> la(bd.loops[0].rbegin(), bd.loops[0].rend());
      const std::vector<std::uint32_t>& lb = bd.loops[1];
      std::size_t sa = 0, sb = 0;
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < la.size(); ++i)
        for (std::size_t j = 0; j < lb.size(); ++j)
          if (const double d = internal::squared_distance(P[la[i]], P[lb[j]]); d < best) best = d, sa = i, sb = j;
      const std::size_t na = la.size(), nb = lb.size();
      tris = strip(id, na, nb, [&](std::size_t i) { return la[(sa + i) % na]; },
                   [&](std::size_t j) { return lb[(sb + j) % nb]; });
    } else if (bd.loops.size() == 1) {
      const auto& l = bd.loops[0];
      const std::size_t n = l.size();
      std::vector<std::size_t> turns;  // positions where the model beyond changes
      for (std::size_t i = 0; i < n; ++i)
        if (bd.beyond.at(l[i]) != bd.beyond.at(l[(i + n - 1) % n])) turns.push_back(i);
      if (turns.size() != 2) return tris;
      const std::size_t x = turns[0], y = turns[1];
      const std::size_t k = y - x, m = n - k;  // edges of the run from X to Y, and of the other
      if (k < 2 || m < 2) return tris;
      auto a = [&](std::size_t i) { return l[(y + n - i) % n]; };  // Y back to X along the first run
      auto b = [&](std::size_t j) { return l[(y + j) % n]; };      // Y on to X along the second
      tris.push_back({a(1), a(0), b(1)});
      const auto inner = strip(id, k - 2, m - 2, [&](std::size_t i) { return a(i + 1); },
                               [&](std::size_t j) { return b(j + 1); });
      tris.insert(tris.end(), inner.begin(), inner.end());
      tris.push_back({a(k), a(k - 1), b(m - 1)});
    }
    return tris;
  };
  // CGAL's triangulation of a one-loop region (least area and dihedral angles).
  auto patch_region = [&](std::size_t id) {
    std::vector<Tri> tris;
    const Border& bd = borders[id];
    if (bd.loops.size() != 1 || bd.loops[0].size() < 3 || bd.loops[0].size() > opt.max_loop) return tris;
    const auto& l = bd.loops[0];
    std::vector<Point_3> poly;
    for (auto v : l) poly.emplace_back(P[v][0], P[v][1], P[v][2]);
    std::vector<CGAL::Triple<int, int, int>> patch;
    CGAL::Polygon_mesh_processing::triangulate_hole_polyline(poly, std::back_inserter(patch));
    bool flip = false;
    for (const auto& q : patch) {
      const int c[3] = {q.first, q.second, q.third};
      for (int k = 0; k < 3; ++k)
        if (c[k] == 1 && c[(k + 1) % 3] == 0) flip = true;
      tris.push_back({l[static_cast<std::size_t>(c[0])], l[static_cast<std::size_t>(c[1])],
                      l[static_cast<std::size_t>(c[2])]});
    }
    if (flip)
      for (auto& t : tris) std::swap(t[1], t[2]);
    if (tris.size() != l.size() - 2) tris.clear();
    return tris;
  };
  // The next triangulation of a region that is valid: the strip first, then CGAL's patch.
  auto try_next = [&](std::size_t id) {
    rebuilt[id].clear();
    while (tried[id] < 2) {
      std::vector<Tri> tris = tried[id]++ == 0 ? zip_region(id) : patch_region(id);
      if (valid(tris, id)) {
        rebuilt[id] = std::move(tris);
        return true;
      }
    }
    return false;
  };

  for (std::size_t id = 0; id < regions.size(); ++id) {
    const auto& members = regions[id];
    bool own = false;
    for (auto t : members)
      for (auto v : s.triangles[t]) own = own || !model_point[v];
    if (!own) continue;
    ++r.regions;
    Border& bd = borders[id];
    std::vector<std::uint32_t> starts;
    bool touches_a = false, touches_b = false, simple = true;
    for (auto t : members) {
      const Tri& tr = s.triangles[t];
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t u = tr[k], v = tr[(k + 1) % 3], o = across(u, v);
        if (o != none && region_of[o] == id) continue;
        if (o == none || !bd.next.emplace(u, v).second) {  // open, or pinched at u
          simple = false;
          continue;
        }
        bd.beyond[u] = s.origin[o];
        (s.origin[o] == FaceOrigin::a ? touches_a : touches_b) = true;
        starts.push_back(u);
      }
    }
    if (!simple) {
      ++r.other_shapes;
      continue;
    }
    if (!(touches_a && touches_b)) {
      ++r.caps;
      continue;
    }
    std::unordered_set<std::uint32_t> seen;
    for (auto u0 : starts) {
      if (seen.count(u0)) continue;
      std::vector<std::uint32_t> loop;
      for (std::uint32_t u = u0; seen.insert(u).second; u = bd.next.at(u)) loop.push_back(u);
      bd.loops.push_back(std::move(loop));
    }
    if (!try_next(id)) ++r.other_shapes;
  }

  // The soup with the rebuilt regions, then a crossing test of their new triangles; a region
  // whose triangles cross a face (or make an edge another region makes too) moves on to its
  // next triangulation or back to its own triangles, and the regions that changed are tested
  // again. Each round changes a region for good, so the rounds end.
  std::vector<Tri> tris;
  std::vector<std::uint32_t> tri_region;  // per triangle of `tris`: its region, or none
  std::vector<char> is_new;               // per triangle of `tris`: made by this stage
  auto assemble = [&] {
    tris.clear(), tri_region.clear(), is_new.clear();
    for (std::size_t t = 0; t < nt; ++t) {
      if (region_of[t] != none && !rebuilt[region_of[t]].empty()) continue;
      tris.push_back(s.triangles[t]), tri_region.push_back(region_of[t]), is_new.push_back(0);
    }
    for (std::size_t id = 0; id < regions.size(); ++id)
      for (const auto& t : rebuilt[id]) tris.push_back(t), tri_region.push_back(static_cast<std::uint32_t>(id)), is_new.push_back(1);
  };
  std::vector<char> changed(regions.size(), 0);
  for (std::size_t id = 0; id < regions.size(); ++id) changed[id] = !rebuilt[id].empty();
  for (;;) {
    if (std::none_of(changed.begin(), changed.end(), [](char c) { return c; })) break;
    assemble();
    std::vector<char> bad(regions.size(), 0);
    bool any_bad = false;
    // Two regions that made the same edge (between two points of both their borders).
    {
      std::unordered_map<std::uint64_t, std::uint32_t> maker;
      for (std::size_t t = 0; t < tris.size(); ++t) {
        if (!is_new[t]) continue;
        for (int k = 0; k < 3; ++k) {
          const auto [it, fresh_edge] = maker.emplace(key(tris[t][k], tris[t][(k + 1) % 3]), tri_region[t]);
          if (!fresh_edge && it->second != tri_region[t]) bad[it->second] = bad[tri_region[t]] = 1, any_bad = true;
        }
      }
    }
    // The triangles of the regions that changed against every triangle whose box meets
    // theirs (internal::triangles_cross, by the soup's corner indices); a pair of two old
    // triangles was there before.
    if (!any_bad) {
      using Box = CGAL::Box_intersection_d::Box_with_handle_d<double, 3, std::size_t, CGAL::Box_intersection_d::ID_EXPLICIT>;
      std::vector<Box> fresh, near;
      CGAL::Bbox_3 span;
      std::vector<CGAL::Bbox_3> box(tris.size());
      for (std::size_t t = 0; t < tris.size(); ++t) {
        for (auto v : tris[t]) box[t] += CGAL::Bbox_3(P[v][0], P[v][1], P[v][2], P[v][0], P[v][1], P[v][2]);
        if (tri_region[t] != none && changed[tri_region[t]]) fresh.emplace_back(box[t], t), span += box[t];
      }
      for (std::size_t t = 0; t < tris.size(); ++t)
        if (CGAL::do_overlap(box[t], span)) near.emplace_back(box[t], t);
      CGAL::box_intersection_d(
          fresh.begin(), fresh.end(), near.begin(), near.end(),
          [&](const Box& x, const Box& y) {
            const std::size_t i = x.handle(), j = y.handle();
            if (i == j || (!is_new[i] && !is_new[j])) return;
            if ((!is_new[i] || bad[tri_region[i]]) && (!is_new[j] || bad[tri_region[j]])) return;  // nothing to learn
            if (!internal::triangles_cross(P, tris[i], tris[j])) return;
            for (auto k : {i, j})
              if (is_new[k]) bad[tri_region[k]] = 1, any_bad = true;
          },
          std::ptrdiff_t(10), CGAL::Box_intersection_d::CLOSED, CGAL::Box_intersection_d::BIPARTITE);
    }
    std::fill(changed.begin(), changed.end(), 0);
    for (std::size_t id = 0; id < regions.size(); ++id) {
      if (!bad[id] || rebuilt[id].empty()) continue;
      changed[id] = 1;
      if (!try_next(id)) ++r.crossing;
    }
  }
  if (std::all_of(rebuilt.begin(), rebuilt.end(), [](const auto& x) { return x.empty(); })) return r;
  assemble();

  // Write the result back: triangles and their origins, the points in use in order.
  std::vector<FaceOrigin> origin;
  for (std::size_t t = 0; t < nt; ++t)
    if (region_of[t] == none || rebuilt[region_of[t]].empty()) origin.push_back(s.origin[t]);
  r.first_new = origin.size();
  for (std::size_t id = 0; id < regions.size(); ++id) {
    if (rebuilt[id].empty()) continue;
    ++r.rebuilt;
    origin.insert(origin.end(), rebuilt[id].size(), FaceOrigin::seam);
  }
  std::vector<std::uint32_t> number(np, none);
  std::vector<std::array<double, 3>> pts;
  for (auto& t : tris)
    for (auto& v : t) {
      if (number[v] == none) number[v] = static_cast<std::uint32_t>(pts.size()), pts.push_back(s.points[v]);
      v = number[v];
    }
  std::vector<char> used(np, 0);
  for (const auto& t : s.triangles)
    for (auto v : t) used[v] = 1;
  r.removed_points = static_cast<std::size_t>(std::count(used.begin(), used.end(), 1)) - pts.size();
  s.points.swap(pts), s.triangles.swap(tris), s.origin.swap(origin);
  s.smoothable.assign(s.points.size(), 0);
  return r;
}

}  // namespace graft
