// SPDX-License-Identifier: GPL-3.0-or-later
// Holes closed with a placed model's surface, zipped at their rims (rim_patch.h).
#include <graft/applications/rim_patch.h>
#include <graft/composition/internal/corefine_visitor.h>
#include <graft/composition/stitch.h>
#include <graft/core/error.h>
#include <graft/core/internal/new_crossings.h>
#include <graft/core/internal/soup_mesh.h>
#include <graft/registration/kd_tree.h>

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Polygon_mesh_processing/compute_normal.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/repair.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/boost/graph/Euler_operations.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <vector>

namespace graft {
namespace {

using V = SurfaceMesh::Vertex_index;
using F = SurfaceMesh::Face_index;
using H = SurfaceMesh::Halfedge_index;

bool inside(const Point_3& p, const std::array<double, 6>& b) {
  return p.x() >= b[0] && p.x() <= b[3] && p.y() >= b[1] && p.y() <= b[4] && p.z() >= b[2] && p.z() <= b[5];
}

Point_3 centroid(const SurfaceMesh& m, F f) {
  double c[3] = {0, 0, 0};
  int n = 0;
  for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) {
    for (int k = 0; k < 3; ++k) c[k] += m.point(v)[k];
    ++n;
  }
  n = std::max(n, 1);
  return {c[0] / n, c[1] / n, c[2] / n};
}

// The border loops of `m` with every vertex in `box` grown by a quarter of its size on each
// side (a coarse mesh's hole drawn round tightly pokes out of it), as vertex cycles.
std::vector<std::vector<V>> rims_in(const SurfaceMesh& m, std::array<double, 6> box) {
  for (int k = 0; k < 3; ++k) {
    const double grow = 0.25 * (box[k + 3] - box[k]);
    box[k] -= grow, box[k + 3] += grow;
  }
  std::vector<char> seen(m.num_halfedges() + m.number_of_removed_halfedges(), 0);
  std::vector<std::vector<V>> rims;
  for (auto h : m.halfedges()) {
    if (!m.is_border(h) || seen[h.idx()]) continue;
    std::vector<V> loop;
    bool all_in = true;
    for (H x = h; !seen[x.idx()]; x = m.next(x)) {
      seen[x.idx()] = 1;
      all_in = all_in && inside(m.point(m.target(x)), box);
      loop.push_back(m.target(x));
    }
    if (all_in) rims.push_back(std::move(loop));
  }
  return rims;
}

// The rims' vertices that share their point with another rim vertex: where a hole is pinched
// (its rim passing twice through one place, the mesh's vertex there duplicated).
std::vector<V> pinch_points(const SurfaceMesh& mesh, const std::vector<std::vector<V>>& rims) {
  std::vector<std::pair<std::array<double, 3>, V>> at;
  for (const auto& loop : rims)
    for (V v : loop) at.push_back({{mesh.point(v).x(), mesh.point(v).y(), mesh.point(v).z()}, v});
  std::sort(at.begin(), at.end());
  std::vector<V> out;
  for (std::size_t i = 0; i < at.size(); ++i)
    if ((i > 0 && at[i].first == at[i - 1].first) || (i + 1 < at.size() && at[i].first == at[i + 1].first))
      out.push_back(at[i].second);
  return out;
}

// The curtain join's result as a soup (see curtain_join()).
struct CurtainSoup {
  std::vector<std::array<double, 3>> points;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<std::uint8_t> source;  // 0 the mesh, 1 the model, kUnknownSource the strip and split faces
  std::vector<char> unchanged;       // the corners are those of a face of its source
  std::size_t first_patch = 0, first_strip = 0;
  double strip_height = 0;  // the strip's largest distance from the model (at the rims' points)
};

// The model's faces in the region (by centroid), made pinch-free (close_face_set() with the
// faces in the region grown by a tenth), as a mesh of their own. False with `why` when that
// cannot be made a manifold.
bool crop_of(const SurfaceMesh& model, const std::array<double, 6>& region, SurfaceMesh& crop, std::string& why) {
  std::vector<std::uint32_t> number(model.number_of_vertices() + model.number_of_removed_vertices(),
                                    std::numeric_limits<std::uint32_t>::max());
  std::vector<std::array<double, 3>> pts;
  std::vector<std::array<std::uint32_t, 3>> tris;
  std::vector<std::size_t> from;
  std::array<double, 6> wider = region;
  for (int k = 0; k < 3; ++k) {
    const double grow = 0.1 * (region[k + 3] - region[k]);
    wider[k] -= grow, wider[k + 3] += grow;
  }
  const std::size_t nf = model.number_of_faces() + model.number_of_removed_faces();
  std::vector<char> allowed(nf, 0), keep(nf, 0);
  for (auto f : model.faces()) {
    const Point_3 c = centroid(model, f);
    allowed[f.idx()] = inside(c, wider), keep[f.idx()] = inside(c, region);
  }
  if (!close_face_set(model, allowed, keep)) {
    why = "the model's surface in the region stays pinched at a vertex";
    return false;
  }
  internal::append_faces(
      model, [&](F f) { return keep[f.idx()] != 0; }, number, pts, tris, from);
  std::vector<Point_3> points;
  points.reserve(pts.size());
  for (const auto& p : pts) points.emplace_back(p[0], p[1], p[2]);
  if (tris.empty() || !internal::build_oriented_manifold(points, tris, crop)) {
    why = "the model's surface in the region is not a manifold";
    return false;
  }
  return true;
}

// The curtain join. Round each rim stands a curtain: a band of triangles along the rim, up
// and down the mesh's normal by 2.5 times the model's distance there, the rim itself one of
// its polylines. CGAL's corefinement cuts the model's crop and the curtain along the curve C
// where the model passes through it (exact points, the same in both). The patch is the
// model's surface inside C; the strip is the curtain between the rim and C, so that the
// mesh, the strip and the patch share their borders point for point: nothing is zipped, and
// where the model passes through the rim (noise) the strip narrows to that point. The mesh's
// faces along the rim are split where C meets it. Returns false with `why` when any step
// cannot be done cleanly (a curtain crossing itself or the model, a curve C that does not
// close round a rim, a patch that leaks out of the region); `soup` holds the result
// otherwise: the mesh's points first (vertex i is point i), its faces, then
// the patch's, then the strip's (`first_patch`, `first_strip`).
// `taller` (one factor per rim vertex, 1 at first) scales the curtain's heights; on a failure
// where the model passes beyond the curtain's top or bottom, the vertices there are marked
// in `short_at` (for a taller try).
bool curtain_join(const SurfaceMesh& mesh, const std::vector<std::vector<V>>& rims, const SurfaceMesh& model,
                  const std::array<double, 6>& region, const std::vector<std::vector<double>>& taller,
                  std::vector<std::vector<char>>& short_at, CurtainSoup& soup, std::string& why) {
  namespace PMP = CGAL::Polygon_mesh_processing;
  SurfaceMesh crop;
  if (!crop_of(model, region, crop, why)) return false;
  using Primitive = CGAL::AABB_face_graph_triangle_primitive<SurfaceMesh>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
  Tree tree(faces(crop).first, faces(crop).second, crop);
  tree.accelerate_distance_queries();

  // A hole pinched at a point would make the curtain touch itself there.
  if (!pinch_points(mesh, rims).empty()) {
    why = "a hole's rim passes twice through one point (a pinched hole)";
    return false;
  }
  // The curtain: per rim vertex r, r itself and r +- h n (n the mesh's normal there); per rim
  // edge two triangles above (tag 1, holding r_i -> r_i+1, the border's direction) and two
  // below (tag 2).
  double soup_height = 0;  // the rims' largest distance from the model
  SurfaceMesh curtain;
  std::vector<std::uint32_t> rim_vertex;  // curtain vertex -> mesh vertex (none for the others)
  constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
  SurfaceMesh::Property_map<F, std::uint32_t> tag;  // added with each curtain (clear() drops it)
  auto build_curtain = [&](bool capped) {
    for (std::size_t ri = 0; ri < rims.size(); ++ri) {
      const auto& loop = rims[ri];
      const std::size_t n = loop.size();
      if (n < 3) {
        why = "a rim has fewer than three edges";
        return false;
      }
      // Per rim vertex: its direction, the mesh's normal smoothed along the rim (a jagged rim's
      // normals twist the curtain), and its height, 2.5 times the model's distance there (at
      // least a tenth of the rim's mean edge), the larger of each vertex's and its neighbours'.
      std::vector<Kernel::Vector_3> normal(n);
      std::vector<double> dist(n), height(n);
      double edges = 0;
      for (std::size_t i = 0; i < n; ++i) {
        normal[i] = PMP::compute_vertex_normal(loop[i], mesh);
        dist[i] = std::sqrt(tree.squared_distance(mesh.point(loop[i])));
        soup_height = std::max(soup_height, dist[i]);
        edges += std::sqrt(CGAL::squared_distance(mesh.point(loop[i]), mesh.point(loop[(i + 1) % n])));
      }
      if (capped && n > 4000) {  // the clearance is O(n^2): not for a rim this long
        why = "the curtain round a rim crosses itself (a rim of " + std::to_string(n) + " edges)";
        return false;
      }
      for (std::size_t i = 0; i < n; ++i) {
        const std::size_t a = (i + n - 1) % n, c = (i + 1) % n;
        const double h = std::max({dist[a], dist[i], dist[c]});
        double clear = std::numeric_limits<double>::infinity();
        for (std::size_t j = 0; capped && j < n; ++j) {
          const std::size_t steps = std::min((i + n - j) % n, (j + n - i) % n);
          if (steps <= 2 || (j + 1) % n == i) continue;
          const Kernel::Segment_3 e(mesh.point(loop[j]), mesh.point(loop[(j + 1) % n]));
          clear = std::min(clear, std::sqrt(CGAL::squared_distance(mesh.point(loop[i]), e)));
        }
        height[i] = std::min(taller[ri][i] * std::max(2.5 * h, 0.1 * edges / static_cast<double>(n)), 0.45 * clear);
      }
      std::vector<V> r(n), up(n), down(n);
      for (std::size_t i = 0; i < n; ++i) {
        const Point_3& p = mesh.point(loop[i]);
        Kernel::Vector_3 nv = normal[(i + n - 1) % n] + 2 * normal[i] + normal[(i + 1) % n];
        if (!(nv.squared_length() > 1e-6)) {
          why = "a rim vertex has no normal";
          return false;
        }
        nv = nv / std::sqrt(nv.squared_length());
        const double h = height[i];
        r[i] = curtain.add_vertex(p), up[i] = curtain.add_vertex(p + h * nv), down[i] = curtain.add_vertex(p - h * nv);
      }
      rim_vertex.resize(curtain.number_of_vertices(), none);
      for (std::size_t i = 0; i < n; ++i) rim_vertex[r[i].idx()] = static_cast<std::uint32_t>(loop[i].idx());
      for (std::size_t i = 0; i < n; ++i) {
        const std::size_t j = (i + 1) % n;
        const F f[4] = {curtain.add_face(r[i], r[j], up[j]), curtain.add_face(r[i], up[j], up[i]),
                        curtain.add_face(r[j], r[i], down[i]), curtain.add_face(r[j], down[i], down[j])};
        for (int k = 0; k < 4; ++k) {
          if (f[k] == F()) {
            why = "a rim passes twice through a vertex";
            return false;
          }
          tag[f[k]] = k < 2 ? 1 : 2;
        }
      }
    }
    return true;
  };
  // Two tries: the heights as they come, then, when that curtain crosses itself (where the
  // rim comes back near itself: a narrow part of the hole), each kept below 0.45 of its
  // distance to the rim's other edges (more than two edges away; O(n^2) per rim).
  for (int attempt = 0; attempt < 2; ++attempt) {
    curtain.clear();
    rim_vertex.clear();
    tag = curtain.add_property_map<F, std::uint32_t>("f:graft_tag", 0).first;
    soup_height = 0;
    if (!build_curtain(attempt == 1)) return false;
    if (!PMP::does_self_intersect(curtain)) break;
    if (attempt == 1) {
      why = "the curtain round a rim crosses itself";
      return false;
    }
  }

  // The corefinement (exact; throws when the crop crosses itself near the curtain).
  const std::size_t crop_vertices = crop.number_of_vertices();
  auto ecm_crop = crop.add_property_map<SurfaceMesh::Edge_index, bool>("e:graft_cut", false).first;
  auto ecm_curtain = curtain.add_property_map<SurfaceMesh::Edge_index, bool>("e:graft_cut", false).first;
  {
    internal::SeamVisitor<SurfaceMesh>::State state;
    state.model = &curtain;
    state.src = tag;
    try {
      PMP::corefine(crop, curtain,
                    CGAL::parameters::throw_on_self_intersection(true).edge_is_constrained_map(ecm_crop).visitor(
                        internal::SeamVisitor<SurfaceMesh>(&state)),
                    CGAL::parameters::edge_is_constrained_map(ecm_curtain));
    } catch (const std::exception&) {
      why = "the model's surface crosses itself near a rim";
      return false;
    }
  }
  auto face_of = [](const SurfaceMesh& m, H h) { return m.is_border(h) ? F() : m.face(h); };
  auto on_rim = [&](SurfaceMesh::Edge_index e) {  // between a face above and one below
    const H h = curtain.halfedge(e);
    const F f = face_of(curtain, h), g = face_of(curtain, curtain.opposite(h));
    return f != F() && g != F() && tag[f] != tag[g];
  };

  // The strip: pieces of the curtain bounded by the rim and C, never reaching the curtain's
  // own border. Faces below are turned over so that each holds the rim's direction.
  std::vector<int> piece(curtain.number_of_faces(), -1);
  std::vector<char> strip_piece;
  for (auto f0 : curtain.faces()) {
    if (piece[f0.idx()] >= 0) continue;
    const int id = static_cast<int>(strip_piece.size());
    bool border = false, rim = false;
    std::vector<F> stack{f0};
    piece[f0.idx()] = id;
    while (!stack.empty()) {
      const F f = stack.back();
      stack.pop_back();
      for (auto h : CGAL::halfedges_around_face(curtain.halfedge(f), curtain)) {
        const auto e = curtain.edge(h);
        const F g = face_of(curtain, curtain.opposite(h));
        if (g == F()) {
          border = true;
          continue;
        }
        if (on_rim(e)) {
          rim = true;
          continue;
        }
        if (ecm_curtain[e] || piece[g.idx()] >= 0) continue;
        piece[g.idx()] = id, stack.push_back(g);
      }
    }
    strip_piece.push_back(rim && !border);
  }
  auto in_strip = [&](F f) { return f != F() && strip_piece[piece[f.idx()]]; };
  // A rim edge with the strip on neither side (and C not along it): the model passes beyond
  // the curtain's top or bottom there; the nearest rim vertex is marked for a taller try.
  {
    short_at.assign(rims.size(), {});
    for (std::size_t ri = 0; ri < rims.size(); ++ri) short_at[ri].assign(rims[ri].size(), 0);
    bool any = false;
    std::vector<KdTree::Point> at;  // the rims' vertices, for the nearest one
    std::vector<std::pair<std::size_t, std::size_t>> which;
    for (std::size_t ri = 0; ri < rims.size(); ++ri)
      for (std::size_t i = 0; i < rims[ri].size(); ++i) {
        const Point_3& p = mesh.point(rims[ri][i]);
        at.push_back({p.x(), p.y(), p.z()}), which.emplace_back(ri, i);
      }
    const KdTree rim_tree(at, false);
    for (auto e : curtain.edges()) {
      if (!on_rim(e) || ecm_curtain[e]) continue;
      const H h = curtain.halfedge(e);
      if (in_strip(face_of(curtain, h)) || in_strip(face_of(curtain, curtain.opposite(h)))) continue;
      const Point_3 mid = CGAL::midpoint(curtain.point(curtain.source(h)), curtain.point(curtain.target(h)));
      double d2 = 0;
      const std::uint32_t k = rim_tree.nearest({mid.x(), mid.y(), mid.z()}, std::numeric_limits<double>::infinity(), d2);
      if (k != KdTree::none) short_at[which[k].first][which[k].second] = 1;
      any = true;
    }
    if (any) {
      why = "the model passes beyond the curtain's height round a rim";
      return false;
    }
  }

  // Points: the mesh's, then the others by their coordinates (the corefinement gives a point
  // on C the same coordinates in the crop and in the curtain).
  soup = CurtainSoup{};
  soup.strip_height = soup_height;  // the strip's other points are on the model
  const std::size_t nv = mesh.number_of_vertices() + mesh.number_of_removed_vertices();
  for (std::size_t i = 0; i < nv; ++i) {
    const Point_3& p = mesh.point(V(static_cast<SurfaceMesh::size_type>(i)));
    soup.points.push_back({p.x(), p.y(), p.z()});
  }
  std::map<std::array<double, 3>, std::uint32_t> by_point;
  for (const auto& loop : rims)
    for (V v : loop) by_point.emplace(soup.points[v.idx()], static_cast<std::uint32_t>(v.idx()));
  auto point_index = [&](const Point_3& p) {
    const std::array<double, 3> a{p.x(), p.y(), p.z()};
    auto [it, added] = by_point.emplace(a, static_cast<std::uint32_t>(soup.points.size()));
    if (added) soup.points.push_back(a);
    return it->second;
  };
  // A curtain vertex's point in the soup, numbered when first asked for (only the strip's
  // and the rims' vertices are).
  std::vector<std::uint32_t> curtain_index(curtain.number_of_vertices() + curtain.number_of_removed_vertices(), none);
  auto curtain_point = [&](V v) {
    auto& x = curtain_index[v.idx()];
    if (x == none)
      x = v.idx() < rim_vertex.size() && rim_vertex[v.idx()] != none ? rim_vertex[v.idx()] : point_index(curtain.point(v));
    return x;
  };

  // The points the curve C puts on each rim edge, in the rim's direction: walk the rim's
  // polyline in the curtain from r_i (its halfedges that have a face above on their left).
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> on_edge;  // (r_i, r_i+1) -> points
  for (auto v0 : curtain.vertices()) {
    if (v0.idx() >= rim_vertex.size() || rim_vertex[v0.idx()] == none) continue;
    std::vector<std::uint32_t> between;
    V v = v0;
    for (std::size_t guard = 0; guard <= curtain.number_of_vertices(); ++guard) {
      H next;
      for (auto h : CGAL::halfedges_around_source(v, curtain)) {
        const F f = face_of(curtain, h);
        if (f != F() && tag[f] == 1 && on_rim(curtain.edge(h))) next = h;
      }
      if (next == H()) {
        why = "the rim's polyline in the curtain is broken";
        return false;
      }
      v = curtain.target(next);
      if (v.idx() < rim_vertex.size() && rim_vertex[v.idx()] != none) break;
      between.push_back(curtain_point(v));
    }
    if (!between.empty()) on_edge[{rim_vertex[v0.idx()], rim_vertex[v.idx()]}] = std::move(between);
  }

  // The mesh's faces; one with points on a rim edge is split: a fan from its third corner, or,
  // with points on two or three of its edges, a fan from its centre.
  for (auto f : mesh.faces()) {
    std::array<std::uint32_t, 3> t{};
    int k = 0;
    for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh))
      if (k < 3) t[k++] = static_cast<std::uint32_t>(v.idx());
    // The face holds t[e] -> t[e+1]; the border the other way.
    const std::vector<std::uint32_t>* on[3];
    int splits = 0, last = 0;
    for (int e = 0; e < 3; ++e) {
      const auto it = on_edge.find({t[(e + 1) % 3], t[e]});
      on[e] = it == on_edge.end() ? nullptr : &it->second;
      if (on[e]) ++splits, last = e;
    }
    if (splits == 0) {
      soup.triangles.push_back(t), soup.source.push_back(0), soup.unchanged.push_back(1);
      continue;
    }
    std::vector<std::uint32_t> ring;  // the face's border with the points on its edges
    for (int i = 0; i < 3; ++i) {
      const int e = (last + i) % 3;
      ring.push_back(t[e]);
      if (on[e]) ring.insert(ring.end(), on[e]->rbegin(), on[e]->rend());
    }
    std::uint32_t apex = t[(last + 2) % 3];
    std::size_t count = ring.size() - 1;  // one edge split: the fan from its third corner
    if (splits > 1) {
      std::array<double, 3> c{0, 0, 0};
      for (int i = 0; i < 3; ++i)
        for (int d = 0; d < 3; ++d) c[d] += soup.points[t[i]][d] / 3;
      apex = static_cast<std::uint32_t>(soup.points.size());
      soup.points.push_back(c);
      count = ring.size();
    }
    for (std::size_t i = 0; i < count; ++i) {
      const std::uint32_t x = ring[i % ring.size()], y = ring[(i + 1) % ring.size()];
      if (x == apex || y == apex) continue;
      soup.triangles.push_back({x, y, apex});
      soup.source.push_back(internal::kUnknownSource), soup.unchanged.push_back(0);
    }
  }

  // The patch: the crop's faces across C from the strip (each strip edge on C, a -> b, has
  // the patch face holding b -> a), flooded up to C; a flood that reaches the crop's border
  // or a face on the strip's side has found no inside.
  std::vector<char> cut_vertex(crop.number_of_vertices() + crop.number_of_removed_vertices(), 0);
  for (auto e : crop.edges())
    if (ecm_crop[e]) cut_vertex[crop.vertex(e, 0).idx()] = cut_vertex[crop.vertex(e, 1).idx()] = 1;
  // The crop's vertices on C by their points (several where the model has coincident
  // vertices); an edge of C is the crop's halfedge between any two of them.
  std::multimap<std::array<double, 3>, V> crop_at;
  for (auto v : crop.vertices())
    if (cut_vertex[v.idx()]) crop_at.emplace(std::array<double, 3>{crop.point(v).x(), crop.point(v).y(), crop.point(v).z()}, v);
  auto crop_halfedge = [&](const Point_3& from, const Point_3& to) {
    const auto s0 = crop_at.equal_range({from.x(), from.y(), from.z()});
    const auto s1 = crop_at.equal_range({to.x(), to.y(), to.z()});
    for (auto i = s0.first; i != s0.second; ++i)
      for (auto j = s1.first; j != s1.second; ++j) {
        const H h = crop.halfedge(i->second, j->second);
        if (h != H()) return h;
      }
    return H();
  };
  std::vector<signed char> side(crop.number_of_faces() + crop.number_of_removed_faces(), 0);  // 1 inside, -1 outside
  std::vector<F> stack;
  auto mark_inside = [&](F f) {  // false when f was found outside
    if (side[f.idx()] < 0) {
      why = "the model's curve on the curtain does not separate a patch";
      return false;
    }
    if (!side[f.idx()]) side[f.idx()] = 1, stack.push_back(f);
    return true;
  };
  std::size_t strip_count = 0;
  for (auto f : curtain.faces()) {
    if (!in_strip(f)) continue;
    ++strip_count;
    const bool flip = tag[f] == 2;
    for (auto h : CGAL::halfedges_around_face(curtain.halfedge(f), curtain)) {
      if (!ecm_curtain[curtain.edge(h)] || on_rim(curtain.edge(h))) continue;
      const F g = face_of(curtain, curtain.opposite(h));
      if (in_strip(g)) continue;
      // The strip's edge in its final orientation: a -> b.
      V a = curtain.source(h), b = curtain.target(h);
      if (flip) std::swap(a, b);
      const H hc = crop_halfedge(curtain.point(b), curtain.point(a));
      if (hc == H() || crop.is_border(hc)) {
        why = "the model's surface ends at the curtain";
        return false;
      }
      if (!mark_inside(crop.face(hc))) return false;
      const H ho = crop.opposite(hc);
      if (!crop.is_border(ho)) {
        if (side[crop.face(ho).idx()] > 0) {
          why = "the model's curve on the curtain does not separate a patch";
          return false;
        }
        side[crop.face(ho).idx()] = -1;
      }
    }
  }
  if (strip_count == 0) {
    why = "the model does not pass through the curtain round the rims";
    return false;
  }
  while (!stack.empty()) {
    const F f = stack.back();
    stack.pop_back();
    for (auto h : CGAL::halfedges_around_face(crop.halfedge(f), crop)) {
      if (ecm_crop[crop.edge(h)]) continue;
      const H o = crop.opposite(h);
      if (crop.is_border(o)) {
        why = "the model's patch inside the curtain reaches the region's side (the curve does not close)";
        return false;
      }
      if (!mark_inside(crop.face(o))) return false;
    }
  }
  soup.first_patch = soup.triangles.size();
  std::vector<std::uint32_t> crop_index(crop.number_of_vertices() + crop.number_of_removed_vertices(), none);
  for (auto f : crop.faces()) {
    if (side[f.idx()] <= 0) continue;
    std::array<std::uint32_t, 3> t{};
    int k = 0;
    bool old = true;
    for (auto v : CGAL::vertices_around_face(crop.halfedge(f), crop)) {
      if (k >= 3) break;
      old = old && v.idx() < crop_vertices;
      auto& x = crop_index[v.idx()];
      if (x == none) {  // points on C are shared with the strip, the others are the patch's own
        if (cut_vertex[v.idx()]) {
          x = point_index(crop.point(v));
        } else {
          x = static_cast<std::uint32_t>(soup.points.size());
          soup.points.push_back({crop.point(v).x(), crop.point(v).y(), crop.point(v).z()});
        }
      }
      t[k++] = x;
    }
    soup.triangles.push_back(t), soup.source.push_back(1), soup.unchanged.push_back(old);
  }
  soup.first_strip = soup.triangles.size();
  for (auto f : curtain.faces()) {
    if (!in_strip(f)) continue;
    std::array<std::uint32_t, 3> t{};
    int k = 0;
    for (auto v : CGAL::vertices_around_face(curtain.halfedge(f), curtain))
      if (k < 3) t[k++] = curtain_point(v);
    if (tag[f] == 2) std::swap(t[1], t[2]);
    soup.triangles.push_back(t), soup.source.push_back(internal::kUnknownSource), soup.unchanged.push_back(0);
  }
  return true;
}

// The mesh with its faces taken off where a hole is pinched (round the pinch) and, with
// `ears`, where an ear sticks into a hole (faces with two rim edges), while any are left and
// for at most three rounds; `rims` become the trimmed mesh's rims in the box. Returns the mesh
// to join (`mesh` itself when nothing was taken off) and sets `took_ears`.
const SurfaceMesh& trim_rims(const SurfaceMesh& mesh, const std::array<double, 6>& box, bool ears,
                             SurfaceMesh& trimmed, std::vector<std::vector<V>>& rims, bool& took_ears) {
  const SurfaceMesh* base = &mesh;
  took_ears = false;
  for (int round = 0; round < 3; ++round) {
    const std::vector<V> pinch = pinch_points(*base, rims);
    std::vector<F> gone;
    if (ears)
      for (const auto& loop : rims)
        for (V v : loop)
          for (auto h : CGAL::halfedges_around_target(base->halfedge(v), *base)) {
            if (base->is_border(h)) continue;
            int borders = 0;
            for (auto x : CGAL::halfedges_around_face(h, *base)) borders += base->is_border(base->opposite(x));
            if (borders >= 2) gone.push_back(base->face(h));
          }
    if (pinch.empty() && gone.empty()) break;
    took_ears = took_ears || !gone.empty();
    if (base == &mesh) trimmed = mesh, base = &trimmed;
    for (V v : pinch)
      for (auto h : CGAL::halfedges_around_target(trimmed.halfedge(v), trimmed))
        if (!trimmed.is_border(h)) gone.push_back(trimmed.face(h));
    std::sort(gone.begin(), gone.end());
    gone.erase(std::unique(gone.begin(), gone.end()), gone.end());
    for (F f : gone) CGAL::Euler::remove_face(trimmed.halfedge(f), trimmed);
    CGAL::Polygon_mesh_processing::duplicate_non_manifold_vertices(trimmed);
    rims = rims_in(trimmed, box);
  }
  return *base;
}

// curtain_join() up to three times, the curtain made twice as tall round the rim vertices
// where the model passed beyond it.
bool curtain_with_retries(const SurfaceMesh& mesh, const std::vector<std::vector<V>>& rims, const SurfaceMesh& model,
                          const std::array<double, 6>& region, CurtainSoup& soup, std::string& why) {
  std::vector<std::vector<double>> taller(rims.size());
  for (std::size_t i = 0; i < rims.size(); ++i) taller[i].assign(rims[i].size(), 1.0);
  std::vector<std::vector<char>> short_at;
  for (int round = 0; round < 3; ++round) {
    if (curtain_join(mesh, rims, model, region, taller, short_at, soup, why)) return true;
    bool marked = false;
    for (std::size_t ri = 0; ri < short_at.size(); ++ri) {
      const std::size_t n = short_at[ri].size();
      for (std::size_t i = 0; i < n; ++i)
        if (short_at[ri][i]) {
          marked = true;
          for (std::size_t k : {(i + n - 1) % n, i, (i + 1) % n}) taller[ri][k] *= 2;
        }
    }
    if (!marked) return false;
  }
  return false;
}

// The curtain join's soup made the result, if it keeps the join's promise: no degenerate
// triangle, manifold, nothing left open on a rim or the patch, the strip within
// options.follow of the model, no new crossing. True with `out` and `r` set; `why` otherwise.
bool curtain_result(CurtainSoup& soup, std::size_t mesh_points, const std::vector<std::vector<V>>& rims,
                    const RimPatchOptions& opt, SurfaceMesh& out, RimPatchResult& r, std::string& why) {
  // Only the points the triangles use, in order.
  constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> to(soup.points.size(), none);
  std::vector<std::uint32_t> old_of;
  std::vector<Point_3> points;
  for (auto& t : soup.triangles)
    for (auto& v : t) {
      if (to[v] == none) {
        to[v] = static_cast<std::uint32_t>(points.size());
        old_of.push_back(v);
        points.emplace_back(soup.points[v][0], soup.points[v][1], soup.points[v][2]);
      }
      v = to[v];
    }
  for (std::size_t t = 0; t < soup.triangles.size(); ++t) {
    const auto& x = soup.triangles[t];
    if (!soup.unchanged[t] && CGAL::collinear(points[x[0]], points[x[1]], points[x[2]])) {
      why = "the strip has a degenerate triangle";
      return false;
    }
  }
  SurfaceMesh m;
  if (!internal::build_oriented_manifold(points, soup.triangles, m)) {
    why = "the curtain's strip does not make a manifold";
    return false;
  }
  std::vector<char> rim_point(mesh_points, 0);
  for (const auto& loop : rims)
    for (V v : loop) rim_point[v.idx()] = 1;
  std::size_t open = 0;
  for (auto h : m.halfedges())
    if (m.is_border(h)) {
      const std::uint32_t o = old_of[m.target(h).idx()];
      open += o >= mesh_points || rim_point[o];
    }
  if (open > 0) {
    why = "the curtain join left " + std::to_string(open) + " edges open";
    return false;
  }
  if (soup.strip_height > opt.follow) {
    why = "the curtain's strip is " + std::to_string(soup.strip_height) + " high (more than " +
          std::to_string(opt.follow) + ")";
    return false;
  }
  const std::size_t fresh = internal::count_new_crossings(m, soup.source, soup.unchanged, true);
  if (fresh > 0) {
    why = std::to_string(fresh) + " pairs of faces cross where the curtain's patch meets the mesh";
    return false;
  }
  out = std::move(m);
  r.ok = true;
  r.join = "curtain";
  r.mesh_faces = soup.first_patch;
  r.patch_faces = soup.first_strip - soup.first_patch;
  r.strip_faces = soup.triangles.size() - soup.first_strip;
  r.strip_deviation = soup.strip_height;
  return true;
}

// The curtain join's stages: trim the rims (pinches; ears with `ears`), the curtain with its
// retries, the result checked. `took_ears` says whether ears were taken off; with `ears` and
// none to take off, nothing is tried (the first try was this one).
bool join_by_curtain(const SurfaceMesh& mesh, const std::vector<std::vector<V>>& rims, const SurfaceMesh& model,
                     const std::array<double, 6>& box, const std::array<double, 6>& region,
                     const RimPatchOptions& opt, bool ears, SurfaceMesh& out, RimPatchResult& r, std::string& why,
                     bool& took_ears) {
  SurfaceMesh trimmed;
  std::vector<std::vector<V>> base_rims = rims;
  const SurfaceMesh& base = trim_rims(mesh, box, ears, trimmed, base_rims, took_ears);
  if (ears && !took_ears) return false;
  if (base_rims.empty()) {
    why = "no rim is left in the box after taking the faces round a pinch off";
    return false;
  }
  CurtainSoup soup;
  return curtain_with_retries(base, base_rims, model, region, soup, why) &&
         curtain_result(soup, base.number_of_vertices() + base.number_of_removed_vertices(), base_rims, opt, out, r,
                        why);
}

}  // namespace

namespace internal {
void append_faces(const SurfaceMesh& m, const std::function<bool(SurfaceMesh::Face_index)>& keep,
                  std::vector<std::uint32_t>& number, std::vector<std::array<double, 3>>& points,
                  std::vector<std::array<std::uint32_t, 3>>& triangles, std::vector<std::size_t>& from) {
  for (auto f : m.faces()) {
    if (!keep(f)) continue;
    std::array<std::uint32_t, 3> t{};
    int k = 0;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) {
      if (k == 3) break;
      auto& n = number[v.idx()];
      if (n == std::numeric_limits<std::uint32_t>::max()) {
        n = static_cast<std::uint32_t>(points.size());
        const Point_3& p = m.point(v);
        points.push_back({p.x(), p.y(), p.z()});
      }
      t[k++] = n;
    }
    triangles.push_back(t);
    from.push_back(f.idx());
  }
}
}  // namespace internal

bool close_face_set(const SurfaceMesh& m, const std::vector<char>& allowed, std::vector<char>& keep) {
  const std::size_t nf = m.number_of_faces() + m.number_of_removed_faces();
  const std::size_t nv = m.number_of_vertices() + m.number_of_removed_vertices();
  auto neighbours = [&](F f, auto&& visit) {
    for (auto h : CGAL::halfedges_around_face(m.halfedge(f), m)) {
      const H o = m.opposite(h);
      visit(m.is_border(o) ? F() : m.face(o));
    }
  };
  // Gaps: pieces of allowed faces not in the set, meeting neither a border of the mesh nor a
  // face that is not allowed.
  {
    std::vector<char> done(nf, 0);
    for (auto f0 : m.faces()) {
      if (keep[f0.idx()] || done[f0.idx()] || !allowed[f0.idx()]) continue;
      std::vector<F> piece{f0}, stack{f0};
      done[f0.idx()] = 1;
      bool open = false;
      while (!stack.empty()) {
        const F f = stack.back();
        stack.pop_back();
        neighbours(f, [&](F g) {
          if (g == F() || !allowed[g.idx()]) {
            open = true;
          } else if (!keep[g.idx()] && !done[g.idx()]) {
            done[g.idx()] = 1, piece.push_back(g), stack.push_back(g);
          }
        });
      }
      if (!open)
        for (F f : piece) keep[f.idx()] = 1;
    }
  }
  // Pinches: vertices where the set's faces form two fans or more (and whose faces are all
  // allowed) take all their faces.
  for (int round = 0; round <= 20; ++round) {
    std::vector<F> add;
    std::vector<char> seen_v(nv, 0);
    for (auto f : m.faces()) {
      if (!keep[f.idx()]) continue;
      for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) {
        if (seen_v[v.idx()]) continue;
        seen_v[v.idx()] = 1;
        std::vector<char> ring;  // around v: is each face in the set
        bool all_allowed = true;
        for (auto h : CGAL::halfedges_around_target(m.halfedge(v), m)) {
          const bool border = m.is_border(h);
          if (border || !allowed[m.face(h).idx()]) all_allowed = false;
          ring.push_back(!border && keep[m.face(h).idx()]);
        }
        int runs = 0;
        for (std::size_t i = 0; i < ring.size(); ++i) runs += ring[i] && !ring[(i + ring.size() - 1) % ring.size()];
        if (runs > 1 && all_allowed)
          for (auto h : CGAL::halfedges_around_target(m.halfedge(v), m))
            if (!keep[m.face(h).idx()]) add.push_back(m.face(h));
      }
    }
    if (add.empty()) return true;
    for (F f : add) keep[f.idx()] = 1;
  }
  return false;
}

RimPatchResult patch_holes(const SurfaceMesh& mesh, const SurfaceMesh& model, const std::array<double, 6>& box,
                           const std::array<double, 6>& region, const RimPatchOptions& opt, SurfaceMesh& out) {
  out.clear();
  if (!(opt.gap > 0) || !(opt.offset > 0) || !(opt.follow > 0) || !std::isfinite(opt.gap) ||
      !std::isfinite(opt.offset) || !std::isfinite(opt.follow))
    throw Error(ErrorCategory::invalid_argument, "patch_holes: gap, offset and follow must be finite and above 0");
  RimPatchResult r;
  const std::vector<std::vector<V>> rims = rims_in(mesh, box);
  r.rims = rims.size();
  if (rims.empty()) {
    r.failure = "the mesh has no hole's rim in the box";
    return r;
  }

  // First the curtain join (exact shared borders); when it cannot be made clean, the zip.
  {
    std::string why;
    bool ears = false;
    if (join_by_curtain(mesh, rims, model, box, region, opt, false, out, r, why, ears)) return r;
    std::string why_ears;
    if (join_by_curtain(mesh, rims, model, box, region, opt, true, out, r, why_ears, ears)) return r;
    if (ears) why += "; with the ears off: " + why_ears;
    r.curtain_failure = why;
  }

  // The rims, sampled a quarter of the offset apart, for the distance to the nearest rim.
  std::vector<KdTree::Point> samples;
  const double step = opt.offset / 4;
  for (const auto& loop : rims)
    for (std::size_t i = 0; i < loop.size(); ++i) {
      const Point_3 &p = mesh.point(loop[i]), &q = mesh.point(loop[(i + 1) % loop.size()]);
      const int n = std::max(1, static_cast<int>(std::ceil(std::sqrt(CGAL::squared_distance(p, q)) / step)));
      for (int k = 0; k < n; ++k) {
        const double t = static_cast<double>(k) / n;
        samples.push_back({p.x() + t * (q.x() - p.x()), p.y() + t * (q.y() - p.y()), p.z() + t * (q.z() - p.z())});
      }
    }
  const KdTree rim_tree(samples, false);
  auto rim_distance = [&](const Point_3& p, double reach) {
    double d2 = 0;
    return rim_tree.nearest({p.x(), p.y(), p.z()}, reach * reach, d2) == KdTree::none ? reach : std::sqrt(d2);
  };

  // The mesh's faces near the region, for the distance from the model to the mesh.
  std::array<double, 6> near = region;
  for (int k = 0; k < 3; ++k) {
    const double grow = 0.1 * (region[k + 3] - region[k]) + opt.gap;
    near[k] -= grow, near[k + 3] += grow;
  }
  std::vector<F> near_faces;
  for (auto f : mesh.faces())
    if (inside(centroid(mesh, f), near)) near_faces.push_back(f);
  using Primitive = CGAL::AABB_face_graph_triangle_primitive<SurfaceMesh>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
  Tree tree(near_faces.begin(), near_faces.end(), mesh);
  tree.accelerate_distance_queries();

  // Model vertices over a hole: farther than gap from the mesh and than offset from the rims.
  const std::size_t nv = model.number_of_vertices() + model.number_of_removed_vertices();
  const std::size_t nf = model.number_of_faces() + model.number_of_removed_faces();
  std::vector<signed char> over(nv, -1);
  auto is_over = [&](V v) {
    signed char& o = over[v.idx()];
    if (o < 0) {
      const Point_3& p = model.point(v);
      o = rim_distance(p, opt.offset) >= opt.offset &&
          (near_faces.empty() || tree.squared_distance(p) > opt.gap * opt.gap);
    }
    return o == 1;
  };
  std::vector<char> in_region(nf, 0), chosen(nf, 0);
  for (auto f : model.faces()) {
    in_region[f.idx()] = inside(centroid(model, f), region);
    if (!in_region[f.idx()]) continue;
    bool all = true;
    for (auto v : CGAL::vertices_around_face(model.halfedge(f), model)) all = all && is_over(v);
    chosen[f.idx()] = all;
  }
  auto neighbours = [&](F f, auto&& visit) {
    for (auto h : CGAL::halfedges_around_face(model.halfedge(f), model)) {
      const H o = model.opposite(h);
      visit(model.is_border(o) ? F() : model.face(o));
    }
  };
  // Pieces of the chosen faces (through edges); a piece that comes no nearer a rim than the
  // offset and three of its edges is not over one of these holes.
  std::vector<char> keep(nf, 0);
  {
    std::vector<char> done(nf, 0);
    for (auto f0 : model.faces()) {
      if (!chosen[f0.idx()] || done[f0.idx()]) continue;
      std::vector<F> piece{f0}, stack{f0};
      done[f0.idx()] = 1;
      double edges = 0, closest = std::numeric_limits<double>::infinity();
      std::size_t count = 0;
      while (!stack.empty()) {
        const F f = stack.back();
        stack.pop_back();
        for (auto h : CGAL::halfedges_around_face(model.halfedge(f), model)) {
          const Point_3 &p = model.point(model.source(h)), &q = model.point(model.target(h));
          edges += std::sqrt(CGAL::squared_distance(p, q)), ++count;
          closest = std::min(closest, rim_distance(p, 1e30));
        }
        neighbours(f, [&](F g) {
          if (g != F() && chosen[g.idx()] && !done[g.idx()]) done[g.idx()] = 1, piece.push_back(g), stack.push_back(g);
        });
      }
      const double mean_edge = edges / std::max<std::size_t>(count, 1);
      if (closest <= opt.offset + 3 * mean_edge)
        for (F f : piece) keep[f.idx()] = 1;
    }
  }
  // Gaps inside the patch are filled (the model's surface there lies near the mesh's other
  // side, not over its surface), and pinches made whole.
  if (!close_face_set(model, in_region, keep)) {
    r.failure = "the model's patch over the holes stays pinched at a vertex";
    return r;
  }

  // The mesh's faces (unchanged), then the patch's, zipped at the rims.
  ClippedPart a, b;
  auto add_faces = [](const SurfaceMesh& m, const std::vector<char>* take, ClippedPart& part) {
    std::vector<std::uint32_t> number(m.number_of_vertices() + m.number_of_removed_vertices(),
                                      std::numeric_limits<std::uint32_t>::max());
    internal::append_faces(
        m, [&](F f) { return !take || (*take)[f.idx()]; }, number, part.points, part.triangles, part.face_origin);
    part.on_cut.assign(part.points.size(), 0);
  };
  add_faces(mesh, nullptr, a);
  add_faces(model, &keep, b);
  r.patch_faces = b.triangles.size();
  if (b.triangles.empty()) {
    r.failure = "the model has no surface over the holes (farther than the gap from the mesh)";
    return r;
  }
  // Which loops are to be zipped: each rim and each loop of the patch must be paired.
  double longest = 0;
  for (const auto& t : b.triangles)
    for (int k = 0; k < 3; ++k) {
      const auto &p = b.points[t[k]], &q = b.points[t[(k + 1) % 3]];
      longest = std::max(longest, std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                                            (p[2] - q[2]) * (p[2] - q[2])));
    }
  // The strip, zipped with a penalty on folds first and then, if that one is not clean, by the
  // shortest edges across alone.
  std::vector<F> region_faces;
  for (auto f : model.faces())
    if (in_region[f.idx()]) region_faces.push_back(f);
  Tree model_tree(region_faces.begin(), region_faces.end(), model);
  model_tree.accelerate_distance_queries();
  for (const double fold : {4.0, 0.0}) {
    StitchOptions so;
    so.pair_distance = 2 * opt.offset + 2 * longest;
    so.fill_perimeter = 0;
    so.smooth_iterations = 0;
    so.optimal_zip = true;
    so.fold_weight = fold;
    const StitchedMesh s = stitch(a, b, so);
    r.strip_faces = s.triangles.size() - a.triangles.size() - b.triangles.size();
    r.new_crossings = 0;
    r.strip_deviation = 0;
    out.clear();
    std::vector<Point_3> points;
    points.reserve(s.points.size());
    for (const auto& p : s.points) points.emplace_back(p[0], p[1], p[2]);
    if (!internal::build_oriented_manifold(points, s.triangles, out)) {
      out.clear();
      internal::soup_to_mesh(s.points, s.triangles, out);
      r.failure = "the strip between the rims and the model's patch is not manifold";
      continue;
    }
    // Every rim and every loop of the patch zipped: no border vertex of the patch left, none
    // of the mesh's in the box (the patch's points follow the mesh's in `out`).
    const std::uint32_t patch_start = static_cast<std::uint32_t>(a.points.size());
    std::size_t open_patch = 0, open_rim = 0;
    for (auto h : out.halfedges()) {
      if (!out.is_border(h)) continue;
      if (out.target(h).idx() >= patch_start)
        ++open_patch;
      else if (inside(out.point(out.target(h)), box))
        ++open_rim;
    }
    if (open_patch || open_rim) {
      r.failure = "the zip left " + std::to_string(open_rim) + " rim edges and " + std::to_string(open_patch) +
                  " patch edges open (a loop without a partner)";
      return r;  // the same loops are paired whatever the path
    }
    // The strip must follow the model: its triangles' centres and edges' midpoints within
    // options.follow of the model's surface (a strip across a narrow part of a hole, where no
    // model point was over it, would cut the corner).
    double worst = 0;
    for (std::size_t t = a.triangles.size() + b.triangles.size(); t < s.triangles.size(); ++t) {
      const auto& tri = s.triangles[t];
      const auto &p = s.points[tri[0]], &q = s.points[tri[1]], &u = s.points[tri[2]];
      const Point_3 probes[4] = {{(p[0] + q[0] + u[0]) / 3, (p[1] + q[1] + u[1]) / 3, (p[2] + q[2] + u[2]) / 3},
                                 {(p[0] + q[0]) / 2, (p[1] + q[1]) / 2, (p[2] + q[2]) / 2},
                                 {(q[0] + u[0]) / 2, (q[1] + u[1]) / 2, (q[2] + u[2]) / 2},
                                 {(u[0] + p[0]) / 2, (u[1] + p[1]) / 2, (u[2] + p[2]) / 2}};
      for (const auto& x : probes) worst = std::max(worst, model_tree.squared_distance(x));
    }
    r.strip_deviation = std::sqrt(worst);
    if (r.strip_deviation > opt.follow) {
      r.failure = "the strip between the rims and the model's patch strays " + std::to_string(r.strip_deviation) +
                  " from the model (more than " + std::to_string(opt.follow) + ")";
      continue;
    }
    std::vector<std::uint8_t> source(out.number_of_faces(), internal::kUnknownSource);
    std::vector<char> unchanged(out.number_of_faces(), 0);
    for (std::size_t t = 0; t < s.origin.size() && t < source.size(); ++t)
      if (s.origin[t] != FaceOrigin::seam) source[t] = static_cast<std::uint8_t>(s.origin[t]), unchanged[t] = 1;
    r.new_crossings = internal::count_new_crossings(out, source, unchanged, true);
    if (r.new_crossings > 0) {
      r.failure = std::to_string(r.new_crossings) + " pairs of faces cross where the patch meets the mesh";
      continue;
    }
    r.ok = true;
    r.join = "zip";
    r.mesh_faces = a.triangles.size();
    r.failure.clear();
    return r;
  }
  return r;
}

}  // namespace graft
