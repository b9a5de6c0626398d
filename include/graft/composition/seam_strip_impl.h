// SPDX-License-Identifier: GPL-3.0-or-later
// Definitions for seam_strip.h (compiled into graft::instances).
#pragma once

#include <graft/composition/internal/zip.h>
#include <graft/composition/seam_strip.h>
#include <graft/core/internal/new_crossings.h>
#include <graft/core/internal/vec3.h>

#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/box_intersection_d.h>

#include <algorithm>
#include <limits>
#include <set>
#include <unordered_map>
#include <unordered_set>

namespace graft {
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
  std::vector<int> tried(regions.size(), 0);                // triangulations tried (see try_next)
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
          if (const double d = internal::dot3(internal::sub3(P[la[i]], P[lb[j]]), internal::sub3(P[la[i]], P[lb[j]])); d < best) best = d, sa = i, sb = j;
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
  // The region's own triangles with as many of its own points taken out as can be: each
  // point is moved onto a neighbour (a half-edge collapse) when the two share no neighbour but
  // the corners across their edge, no moved triangle turns over (by more than about 80
  // degrees) or becomes degenerate, and none crosses a triangle of the soup near it (a grid
  // of the triangles whose boxes meet the region's). Up to four passes over the points.
  auto decimate_region = [&](std::size_t id) {
    std::vector<Tri> tris;
    for (auto t : regions[id]) tris.push_back(s.triangles[t]);
    std::vector<char> alive(tris.size(), 1);
    std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> around;  // point -> region triangles
    for (std::uint32_t i = 0; i < tris.size(); ++i)
      for (auto v : tris[i]) around[v].push_back(i);
    std::vector<std::uint32_t> own;
    for (const auto& [v, ts] : around)
      if (!model_point[v] && (!opt.must_go || opt.must_go(P[v]))) own.push_back(v);
    std::sort(own.begin(), own.end());
    if (own.empty()) return std::vector<Tri>();
    // The grid: region triangles by index, other triangles of the soup as nt + their index.
    CGAL::Bbox_3 span;
    double edge = 0;
    for (const auto& t : tris)
      for (int k = 0; k < 3; ++k) {
        span += CGAL::Bbox_3(P[t[k]][0], P[t[k]][1], P[t[k]][2], P[t[k]][0], P[t[k]][1], P[t[k]][2]);
        edge += internal::norm3(internal::sub3(P[t[k]], P[t[(k + 1) % 3]]));
      }
    // Cells of about two edges, at most 2^18 of them; what reaches out of the region's box is
    // clipped to it (the moved triangles stay inside it).
    const double side = std::max({span.xmax() - span.xmin(), span.ymax() - span.ymin(), span.zmax() - span.zmin()});
    double cell = std::max({2 * edge / (3.0 * static_cast<double>(tris.size())), side / 256, 1e-12});
    auto cell_count = [&] {
      return ((span.xmax() - span.xmin()) / cell + 1) * ((span.ymax() - span.ymin()) / cell + 1) *
             ((span.zmax() - span.zmin()) / cell + 1);
    };
    while (cell_count() > double(1 << 18)) cell *= 1.25;
    const std::array<std::int64_t, 3> dims{static_cast<std::int64_t>((span.xmax() - span.xmin()) / cell) + 1,
                                           static_cast<std::int64_t>((span.ymax() - span.ymin()) / cell) + 1,
                                           static_cast<std::int64_t>((span.zmax() - span.zmin()) / cell) + 1};
    auto box_of = [&](const Tri& t) {
      CGAL::Bbox_3 b;
      for (auto v : t) b += CGAL::Bbox_3(P[v][0], P[v][1], P[v][2], P[v][0], P[v][1], P[v][2]);
      return b;
    };
    std::vector<std::vector<std::uint32_t>> grid(static_cast<std::size_t>(dims[0] * dims[1] * dims[2]));
    auto cells = [&](const CGAL::Bbox_3& b, auto&& visit) {
      const double o[3] = {span.xmin(), span.ymin(), span.zmin()};
      std::int64_t lo[3], hi[3];
      for (int c = 0; c < 3; ++c) {
        lo[c] = std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor((b.min(c) - o[c]) / cell)), 0, dims[c] - 1);
        hi[c] = std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor((b.max(c) - o[c]) / cell)), 0, dims[c] - 1);
      }
      for (auto i = lo[0]; i <= hi[0]; ++i)
        for (auto j = lo[1]; j <= hi[1]; ++j)
          for (auto k = lo[2]; k <= hi[2]; ++k) visit(static_cast<std::size_t>((k * dims[1] + j) * dims[0] + i));
    };
    auto insert = [&](std::uint32_t ref, const Tri& t) { cells(box_of(t), [&](std::size_t c) { grid[c].push_back(ref); }); };
    for (std::uint32_t t = 0; t < nt; ++t)
      if (region_of[t] != id && CGAL::do_overlap(box_of(s.triangles[t]), span)) insert(static_cast<std::uint32_t>(nt) + t, s.triangles[t]);
    for (std::uint32_t i = 0; i < tris.size(); ++i) insert(i, tris[i]);
    std::vector<std::uint32_t> stamp(2 * nt, 0);  // per grid reference: the query that saw it last
    std::uint32_t query = 0;
    auto crosses = [&](const Tri& t, const std::vector<std::uint32_t>& skip) {
      bool hit = false;
      ++query;
      cells(box_of(t), [&](std::size_t c) {
        if (hit) return;
        for (auto ref : grid[c]) {
          if (stamp[ref] == query) continue;
          stamp[ref] = query;
          const bool ours = ref < nt;  // a region triangle (else nt + a soup triangle)
          if (ours && (!alive[ref] || std::find(skip.begin(), skip.end(), ref) != skip.end())) continue;
          const Tri& u = ours ? tris[ref] : s.triangles[ref - nt];
          if (internal::triangles_cross(P, t, u)) {
            hit = true;
            return;
          }
        }
      });
      return hit;
    };
    auto normal = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
      return internal::cross3(internal::sub3(P[b], P[a]), internal::sub3(P[c], P[a]));
    };
    auto neighbours = [&](std::uint32_t v) {  // in the region and beyond it
      std::vector<std::uint32_t> n;
      if (const auto it = around.find(v); it != around.end())
        for (auto i : it->second)
          if (alive[i])
            for (auto w : tris[i])
              if (w != v) n.push_back(w);
      for (std::uint32_t e = first[v]; e < first[v + 1]; ++e) {
        const std::uint32_t t = out_edges[e].second;
        if (region_of[t] == id) continue;
        for (auto w : s.triangles[t])
          if (w != v) n.push_back(w);
      }
      std::sort(n.begin(), n.end());
      n.erase(std::unique(n.begin(), n.end()), n.end());
      return n;
    };
    bool moved = true;
    for (int pass = 0; moved && pass < 4; ++pass) {  // a point that cannot move now may later
      moved = false;
      for (auto& v : own) {
        if (v == none) continue;
        const std::vector<std::uint32_t> nv = neighbours(v);
        std::vector<std::uint32_t> ring;  // v's live triangles
        for (auto i : around[v])
          if (alive[i]) ring.push_back(i);
        // The neighbours onto which v can move, by how little its triangles turn; the first
        // whose moved triangles cross nothing.
        std::vector<std::pair<double, std::uint32_t>> options;
        for (auto u : nv) {
          std::vector<std::uint32_t> opposite;
          for (auto i : ring)
            if (std::find(tris[i].begin(), tris[i].end(), u) != tris[i].end())
              for (auto w : tris[i])
                if (w != u && w != v) opposite.push_back(w);
          std::sort(opposite.begin(), opposite.end());
          const std::vector<std::uint32_t> nu = neighbours(u);
          std::vector<std::uint32_t> common;
          std::set_intersection(nv.begin(), nv.end(), nu.begin(), nu.end(), std::back_inserter(common));
          if (opposite.size() != 2 || common != opposite) continue;
          double turn = 2;  // the least cosine between a moved triangle's normals
          for (auto i : ring) {
            Tri t = tris[i];
            if (std::find(t.begin(), t.end(), u) != t.end()) continue;
            const auto before = normal(t[0], t[1], t[2]);
            for (auto& w : t)
              if (w == v) w = u;
            const auto after = normal(t[0], t[1], t[2]);
            const double lb = internal::norm3(before), la = internal::norm3(after);
            const Point_3 q[3] = {{P[t[0]][0], P[t[0]][1], P[t[0]][2]}, {P[t[1]][0], P[t[1]][1], P[t[1]][2]},
                                  {P[t[2]][0], P[t[2]][1], P[t[2]][2]}};
            if (!(la > 0 && lb > 0) || CGAL::collinear(q[0], q[1], q[2])) {
              turn = -2;
              break;
            }
            turn = std::min(turn, internal::dot3(before, after) / (la * lb));
          }
          if (turn > 0.2) options.emplace_back(-turn, u);
        }
        std::sort(options.begin(), options.end());
        std::uint32_t best = none;
        for (const auto& [turn, u] : options) {
          // The moved triangles must cross nothing (but the ones they replace).
          std::vector<Tri> moved_tris;
          for (auto i : ring) {
            Tri t = tris[i];
            if (std::find(t.begin(), t.end(), u) != t.end()) continue;
            for (auto& w : t)
              if (w == v) w = u;
            moved_tris.push_back(t);
          }
          bool clean = true;
          for (const auto& t : moved_tris) clean = clean && !crosses(t, ring);
          for (std::size_t x = 0; x < moved_tris.size() && clean; ++x)
            for (std::size_t y = x + 1; y < moved_tris.size() && clean; ++y)
              clean = !internal::triangles_cross(P, moved_tris[x], moved_tris[y]);
          if (clean) {
            best = u;
            break;
          }
        }
        if (best == none) continue;
        for (auto i : ring) {
          Tri& t = tris[i];
          if (std::find(t.begin(), t.end(), best) != t.end()) {
            alive[i] = 0;
            continue;
          }
          for (auto& w : t)
            if (w == v) w = best;
          around[best].push_back(i);
          insert(i, t);
        }
        v = none;
        moved = true;
      }
    }
    std::vector<Tri> out;
    for (std::uint32_t i = 0; i < tris.size(); ++i)
      if (alive[i]) out.push_back(tris[i]);
    if (std::none_of(own.begin(), own.end(), [&](std::uint32_t v) { return v == none; })) out.clear();  // nothing moved
    return out;
  };
  // The next triangulation of a region that is valid: the strip, CGAL's patch, then the
  // region's own triangles with fewer points.
  auto try_next = [&](std::size_t id) {
    rebuilt[id].clear();
    while (tried[id] < 3) {
      const int kind = tried[id]++;
      std::vector<Tri> tris = kind == 0 ? zip_region(id) : kind == 1 ? patch_region(id) : decimate_region(id);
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
  std::vector<FaceOrigin> tri_origin;     // per triangle of `tris`
  // A region's own triangles, each turned to start at its least corner: a thinned region's
  // triangles that no point moved are the join's (tested like the soup's others).
  auto turned = [](Tri t) {
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    return t;
  };
  std::vector<std::set<Tri>> own_tris(regions.size());
  auto is_own = [&](std::size_t id, const Tri& t) {
    if (own_tris[id].empty())
      for (auto x : regions[id]) own_tris[id].insert(turned(s.triangles[x]));
    return own_tris[id].count(turned(t)) > 0;
  };
  // The old triangles first (the soup's, in order, then the kept ones of rebuilt regions), the
  // new ones after them.
  auto assemble = [&] {
    tris.clear(), tri_region.clear(), is_new.clear(), tri_origin.clear();
    for (std::size_t t = 0; t < nt; ++t) {
      if (region_of[t] != none && !rebuilt[region_of[t]].empty()) continue;
      tris.push_back(s.triangles[t]), tri_region.push_back(region_of[t]), is_new.push_back(0);
      tri_origin.push_back(s.origin[t]);
    }
    for (int fresh = 0; fresh < 2; ++fresh)
      for (std::size_t id = 0; id < regions.size(); ++id)
        for (const auto& t : rebuilt[id])
          if (is_own(id, t) != (fresh == 1)) {
            tris.push_back(t), tri_region.push_back(static_cast<std::uint32_t>(id)), is_new.push_back(static_cast<char>(fresh));
            tri_origin.push_back(FaceOrigin::seam);
          }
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
  std::vector<FaceOrigin> origin = tri_origin;
  r.first_new = static_cast<std::size_t>(std::find(is_new.begin(), is_new.end(), 1) - is_new.begin());
  for (std::size_t id = 0; id < regions.size(); ++id) {
    if (rebuilt[id].empty()) continue;
    ++r.rebuilt;
    r.thinned += tried[id] == 3;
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
