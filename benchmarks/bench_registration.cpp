// SPDX-License-Identifier: GPL-3.0-or-later
// ICP/50k: 30 point-to-plane iterations aligning 50k points sampled on armadillo.off onto 50k
// other points of the same surface, beside ICP_baseline/50k: the textbook loop that rebuilds
// the kd-tree every iteration, queries in input order without hints, rejects by sorting all
// distances, and accumulates sequentially.
// Align/camel_head_scaled: part-in-whole alignment with a scale, the camel's head (a ball of
// 0.2 round its tip) of a copy turned by 140 degrees and scaled by 1.6, found on the whole camel
// (no baseline: the search it replaced found no place at a scale other than 1).
#include <graft/core/selection.h>
#include <graft/core/transform_mesh.h>
#include <graft/io/read_mesh.h>
#include <graft/registration/align.h>
#include <graft/registration/icp.h>
#include <graft/registration/kd_tree.h>

#include <Eigen/Dense>
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

namespace {

// `n` points drawn on the mesh (area-weighted, seeded), with their faces' normals.
graft::PointCloud sample_surface(const graft::SurfaceMesh& m, std::size_t n, unsigned seed) {
  std::vector<graft::SurfaceMesh::Face_index> fs(m.faces().begin(), m.faces().end());
  std::vector<double> cumulative;
  double total = 0;
  for (auto f : fs) {
    auto h = m.halfedge(f);
    const auto a = m.point(m.source(h)), b = m.point(m.target(h)), c = m.point(m.target(m.next(h)));
    total += std::sqrt(CGAL::cross_product(b - a, c - a).squared_length());
    cumulative.push_back(total);
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  graft::PointCloud pc;
  for (std::size_t i = 0; i < n; ++i) {
    const auto f = fs[std::lower_bound(cumulative.begin(), cumulative.end(), u(rng) * total) - cumulative.begin()];
    auto h = m.halfedge(f);
    const auto a = m.point(m.source(h)), b = m.point(m.target(h)), c = m.point(m.target(m.next(h)));
    double r1 = std::sqrt(u(rng)), r2 = u(rng);
    const auto p = a + r1 * (1 - r2) * (b - a) + r1 * r2 * (c - a);
    auto nn = CGAL::cross_product(b - a, c - a);
    nn = nn / std::sqrt(nn.squared_length());
    pc.points.push_back({p.x(), p.y(), p.z()});
    pc.normals.push_back({nn.x(), nn.y(), nn.z()});
  }
  return pc;
}

struct Pair {
  graft::PointCloud target, source;
  graft::Transform start;
  double distance;
};

const Pair& pair50k() {
  static const Pair p = [] {
    graft::SurfaceMesh m;
    graft::read_mesh(std::string(GRAFT_SAMPLE_DATA_DIR) + "/armadillo.off", m);
    Pair q;
    q.target = sample_surface(m, 50000, 1);
    q.source = sample_surface(m, 50000, 2);
    q.start = graft::parse_transform("rotate:1,2,3,2;translate:0.5,-0.3,0.2");  // armadillo: diagonal 229
    q.distance = 8.0;
    return q;
  }();
  return p;
}

void ICP(benchmark::State& state) {
  const Pair& p = pair50k();
  const graft::IcpTarget target(p.target);  // built once, as a user aligning repeatedly would
  graft::IcpOptions opt;
  opt.max_correspondence_distance = p.distance;
  opt.max_iterations = 30;
  opt.ignore_convergence = true;
  double rms = 0;
  for (auto _ : state) rms = graft::icp(target, p.source, p.start, opt).rms;
  state.counters["per_icp_iteration"] =
      benchmark::Counter(state.iterations() * 30.0, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["rms"] = rms;
}

void ICP_baseline(benchmark::State& state) {
  const Pair& p = pair50k();
  double rms = 0;
  for (auto _ : state) {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) T(r, c) = p.start.matrix()[4 * r + c];
    for (int it = 0; it < 30; ++it) {
      const graft::KdTree tree(p.target.points, false);  // rebuilt every iteration, plain
      std::vector<std::pair<double, std::size_t>> d;     // (distance^2, source index)
      std::vector<std::uint32_t> match(p.source.size());
      std::vector<Eigen::Vector3d> moved(p.source.size());
      for (std::size_t i = 0; i < p.source.size(); ++i) {
        const auto& s = p.source.points[i];
        moved[i] = T.topLeftCorner<3, 3>() * Eigen::Vector3d(s[0], s[1], s[2]) + T.topRightCorner<3, 1>();
        double d2 = 0;
        match[i] = tree.nearest({moved[i][0], moved[i][1], moved[i][2]}, p.distance * p.distance, d2);
        if (match[i] != graft::KdTree::none) d.push_back({d2, i});
      }
      std::sort(d.begin(), d.end());  // rejection by a full sort: keep the closest 90%
      d.resize(static_cast<std::size_t>(0.9 * d.size()));
      Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
      double sum = 0;
      for (const auto& [d2, i] : d) {
        const auto& q = p.target.points[match[i]];
        const auto& n = p.target.normals[match[i]];
        const Eigen::Vector3d qq(q[0], q[1], q[2]), nn(n[0], n[1], n[2]);
        Eigen::Matrix<double, 6, 1> row;
        row << moved[i].cross(nn), nn;
        A += row * row.transpose();
        g += row * (qq - moved[i]).dot(nn);
        sum += d2;
      }
      rms = std::sqrt(sum / static_cast<double>(d.size()));
      const Eigen::Matrix<double, 6, 1> x = A.ldlt().solve(g);
      Eigen::Matrix4d step = Eigen::Matrix4d::Identity();
      step.topLeftCorner<3, 3>() = Eigen::AngleAxisd(x.head<3>().norm(), x.head<3>().normalized()).toRotationMatrix();
      step.topRightCorner<3, 1>() = x.tail<3>();
      T = step * T;
    }
    benchmark::DoNotOptimize(T.data());
  }
  state.counters["per_icp_iteration"] =
      benchmark::Counter(state.iterations() * 30.0, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["rms"] = rms;
}

void Align(benchmark::State& state) {
  static const auto scene = [] {
    struct Scene {
      graft::SurfaceMesh a, b;
      std::vector<std::size_t> head;
    } s;
    graft::read_mesh(std::string(GRAFT_SAMPLE_DATA_DIR) + "/camel.off", s.a);
    s.b = graft::transformed_copy(s.a, graft::parse_transform("rotate:1,2,3,140;scale:1.6;translate:0.3,-0.2,0.5"));
    s.head = graft::select_faces(s.a, graft::parse_selection("sphere:0,0.39,0.5,0.2"));  // same faces on B
    return s;
  }();
  graft::AlignOptions opt;
  opt.with_scale = true;
  graft::AlignResult r;
  for (auto _ : state) {
    r = graft::align_parts(scene.a, {}, scene.b, scene.head, opt);
    benchmark::DoNotOptimize(r.transform);
  }
  state.counters["aligned"] = r.status == graft::AlignStatus::aligned ? 1 : 0;
  state.counters["scale"] = r.scale;
  state.counters["ms_coarse"] = 1e3 * r.seconds_coarse;
  state.counters["ms_fine"] = 1e3 * r.seconds_fine;
}

}  // namespace

BENCHMARK(Align)->Name("Align/camel_head_scaled")->Unit(benchmark::kMillisecond);
BENCHMARK(ICP)->Name("ICP/50k")->Unit(benchmark::kMillisecond);
BENCHMARK(ICP_baseline)->Name("ICP_baseline/50k")->Unit(benchmark::kMillisecond);
