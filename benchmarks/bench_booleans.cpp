// SPDX-License-Identifier: GPL-3.0-or-later
// Compose_vs_booleans: graft's composition of two 6k-face sample models (CGAL's cow, 5804
// faces, and a copy turned by 20 degrees about a transverse axis: the cow's head from one, the
// body and legs from the other) beside what a CGAL user does instead: clip each model by a
// plane between the two kept parts (PMP::clip, closed by clip_volume) and unite the two
// halves with PMP::corefine_and_compute_union. The union runs on Epeck meshes (with Epick the
// union of two clipped models fails on such pairs, the planar caps being coplanar); converting
// the models to Epeck is part of what is timed. Same process, same run, no file I/O.
// Counters: the result's faces, whether it is closed, `far_pct`, the share of its area farther
// than graft's voxel side from both inputs (where a seam is a cap, not a join), and `far_max`,
// the farthest point from both in voxel sides (how wide the step a plane cut leaves is),
// measured once after the timed loop.
#include <graft/composition/compose.h>
#include <graft/core/selection.h>
#include <graft/core/transform_mesh.h>
#include <graft/io/read_mesh.h>

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/bbox.h>
#include <CGAL/Polygon_mesh_processing/clip.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Surface_mesh.h>
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <vector>
#include <cmath>
#include <string>

namespace {

using ExactKernel = CGAL::Exact_predicates_exact_constructions_kernel;
using ExactMesh = CGAL::Surface_mesh<ExactKernel::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;

struct Scene {
  graft::SurfaceMesh a, b;             // the cow, and the cow turned
  std::vector<std::size_t> head, body;  // kept: A's head (x > 0.3), B's body (x < -0.1)
  double plane_x = 0.1;                 // the clip plane between them
};

const Scene& scene() {
  static const Scene s = [] {
    Scene q;
    graft::read_mesh(std::string(GRAFT_SAMPLE_DATA_DIR) + "/cow.off", q.a);
    q.b = q.a;
    graft::transform_mesh(q.b, graft::Transform::rotation(0, 0.6, 0.8, 20, {0, 0, 0}));
    q.head = graft::select_faces(q.a, graft::parse_selection("box:0.3,-1,-1,1,1,1"));
    q.body = graft::select_faces(q.b, graft::parse_selection("box:-1,-1,-1,-0.1,1,1"));
    return q;
  }();
  return s;
}

ExactMesh to_exact(const graft::SurfaceMesh& m) {
  ExactMesh e;
  std::vector<ExactMesh::Vertex_index> v(m.number_of_vertices());
  for (auto x : m.vertices()) {
    const auto& p = m.point(x);
    v[x.idx()] = e.add_vertex(ExactKernel::Point_3(p.x(), p.y(), p.z()));
  }
  for (auto f : m.faces()) {
    std::vector<ExactMesh::Vertex_index> c;
    for (auto x : CGAL::vertices_around_face(m.halfedge(f), m)) c.push_back(v[x.idx()]);
    e.add_face(c);
  }
  return e;
}

// How far a result leaves both models: the share of its area farther than `h` from both (each
// face split in 16 by its edges' quarter points, a piece counted by its centroid), in percent,
// and the farthest such centroid (in units of h). A plane cut's cap is large flat faces whose
// corners all lie on the models, so the faces are sampled, not the vertices.
struct Away {
  double pct = 0, max = 0;
};
Away away_from_both(const std::vector<std::array<graft::Point_3, 3>>& tris, const graft::SurfaceMesh& a,
                    const graft::SurfaceMesh& b, double h) {
  using Primitive = CGAL::AABB_face_graph_triangle_primitive<graft::SurfaceMesh>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<graft::Kernel, Primitive>>;
  Tree ta(faces(a).first, faces(a).second, a), tb(faces(b).first, faces(b).second, b);
  ta.accelerate_distance_queries();
  tb.accelerate_distance_queries();
  Away w;
  double far = 0, total = 0;
  constexpr int n = 4;
  for (const auto& t : tris) {
    const double area = std::sqrt(CGAL::squared_area(t[0], t[1], t[2])) / (n * n);
    auto at = [&](double u, double v) {  // barycentric (u, v, 1 - u - v)
      return graft::Point_3(u * t[0].x() + v * t[1].x() + (1 - u - v) * t[2].x(),
                            u * t[0].y() + v * t[1].y() + (1 - u - v) * t[2].y(),
                            u * t[0].z() + v * t[1].z() + (1 - u - v) * t[2].z());
    };
    for (int i = 0; i < n; ++i)
      for (int j = 0; i + j < n; ++j)
        for (int up = 0; up < (i + j + 1 < n ? 2 : 1); ++up) {  // the small triangles, up and down
          const double u = (i + (up ? 2.0 / 3 : 1.0 / 3)) / n, v = (j + (up ? 2.0 / 3 : 1.0 / 3)) / n;
          const graft::Point_3 p = at(u, v);
          const double d = std::sqrt(std::min(ta.squared_distance(p), tb.squared_distance(p)));
          total += area;
          if (d > h) far += area;
          w.max = std::max(w.max, d / h);
        }
  }
  w.pct = total > 0 ? 100.0 * far / total : 0;
  return w;
}

template <class Mesh>
std::vector<std::array<graft::Point_3, 3>> triangles_of(const Mesh& m) {
  std::vector<std::array<graft::Point_3, 3>> out;
  for (auto f : m.faces()) {
    std::array<graft::Point_3, 3> t;
    int i = 0;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) {
      const auto& p = m.point(v);
      if (i < 3) t[i++] = graft::Point_3(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
    }
    out.push_back(t);
  }
  return out;
}

void Compose_vs_booleans_graft(benchmark::State& state) {
  const Scene& s = scene();
  graft::ComposeResult r;
  graft::SurfaceMesh out;
  for (auto _ : state) {
    out.clear();
    r = graft::compose(s.a, s.head, s.b, s.body, graft::ComposeOptions(), out);
    benchmark::DoNotOptimize(out.number_of_faces());
  }
  state.SetLabel(std::string(graft::to_string(r.status)) + (r.exact_seam ? " exact" : " voxel clip"));
  state.counters["faces"] = static_cast<double>(out.number_of_faces());
  state.counters["closed"] = CGAL::is_closed(out);
  const Away w = away_from_both(triangles_of(out), s.a, s.b, r.grid.h);
  state.counters["far_pct"] = w.pct;
  state.counters["far_max"] = w.max;
  state.counters["ms_rasterize"] = r.ms_rasterize;
  state.counters["ms_cut"] = r.ms_cut;
  state.counters["ms_clip"] = r.ms_clip;
  state.counters["ms_stitch"] = r.ms_stitch;
}

void Compose_vs_booleans_clip_union(benchmark::State& state) {
  const Scene& s = scene();
  ExactMesh out;
  bool united = false;
  for (auto _ : state) {
    ExactMesh ea = to_exact(s.a), eb = to_exact(s.b);
    out.clear();
    // clip() keeps the side opposite to the plane's normal: A's head is x > plane_x, B's body x < plane_x.
    PMP::clip(ea, ExactKernel::Plane_3(-1, 0, 0, s.plane_x), PMP::parameters::clip_volume(true));
    PMP::clip(eb, ExactKernel::Plane_3(1, 0, 0, -s.plane_x), PMP::parameters::clip_volume(true));
    united = PMP::corefine_and_compute_union(ea, eb, out);
    benchmark::DoNotOptimize(out.number_of_faces());
  }
  // The far share with the voxel side of the grid graft's compose() uses on this pair.
  const CGAL::Bbox_3 box = PMP::bbox(s.a) + PMP::bbox(s.b);
  const double h =
      graft::composition_grid({box.xmin(), box.ymin(), box.zmin(), box.xmax(), box.ymax(), box.zmax()},
                              graft::ComposeOptions())
          .h;
  state.SetLabel(united ? "united" : "union failed");
  state.counters["faces"] = static_cast<double>(out.number_of_faces());
  state.counters["closed"] = CGAL::is_closed(out);
  const Away w = away_from_both(triangles_of(out), s.a, s.b, h);
  state.counters["far_pct"] = w.pct;
  state.counters["far_max"] = w.max;
}

}  // namespace

BENCHMARK(Compose_vs_booleans_graft)->Name("Compose_vs_booleans/graft")->Unit(benchmark::kMillisecond);
BENCHMARK(Compose_vs_booleans_clip_union)->Name("Compose_vs_booleans/clip_union")->Unit(benchmark::kMillisecond);
