// SPDX-License-Identifier: GPL-3.0-or-later
// Hole filling, restoration and rigid deformation (repair.h).
#include <graft/applications/repair.h>
#include <graft/core/error.h>
#include <graft/core/internal/timing.h>
#include <graft/core/mesh_report.h>
#include <graft/core/selection.h>
#include <graft/core/transform_mesh.h>
#include <graft/registration/align.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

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

// The input's constraints: faces whose corners are all outside the box or within `band` of a
// side (whole faces: a long face reaching into the box is not constrained).
std::vector<std::size_t> near_sides(const SurfaceMesh& m, const std::array<double, 6>& b, double band) {
  std::vector<std::size_t> keep;
  for (auto f : m.faces()) {
    const double depth = worst_corner(m, f, [&](const std::array<double, 3>& c) {
      double d = std::numeric_limits<double>::infinity();
      for (int k = 0; k < 3; ++k) d = std::min({d, c[k] - b[k], b[k + 3] - c[k]});
      return d;  // negative outside the box
    });
    if (depth < band) keep.push_back(f.idx());
  }
  return keep;
}

// Squared Euclidean distance transform along one line (Felzenszwalb and Huttenlocher): f
// holds 0 at sites and `far` (larger than any squared distance in the grid) elsewhere; the
// result replaces it.
void edt_line(std::vector<double>& f, std::size_t n, std::vector<double>& d, std::vector<long>& v,
              std::vector<double>& z) {
  const double inf = std::numeric_limits<double>::infinity();
  long k = 0;
  v[0] = 0;
  z[0] = -inf;
  z[1] = inf;
  auto meet = [&](long q, long p) { return ((f[q] + double(q) * q) - (f[p] + double(p) * p)) / (2.0 * (q - p)); };
  for (long q = 1; q < static_cast<long>(n); ++q) {
    double s = meet(q, v[k]);
    while (s <= z[k]) s = meet(q, v[--k]);  // z[0] = -inf stops it
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = inf;
  }
  k = 0;
  for (long q = 0; q < static_cast<long>(n); ++q) {
    while (z[k + 1] < q) ++k;
    const double dq = double(q - v[k]);
    d[q] = dq * dq + f[v[k]];
  }
  for (std::size_t q = 0; q < n; ++q) f[q] = d[q];
}

// The distance (model units) from each voxel of `g` to the nearest voxel `input`'s surface
// meets (the distance transform of the query's rasterization).
std::vector<double> surface_distance(const SurfaceMesh& input, const VoxelGrid& g) {
  const OccupancyGrid occ = rasterize_occupancy(input, g);
  const double far =
      4.0 * (double(g.dims[0]) * g.dims[0] + double(g.dims[1]) * g.dims[1] + double(g.dims[2]) * g.dims[2]);
  std::vector<double> dist(g.size(), far);
  for (std::uint32_t z = 0; z < g.dims[2]; ++z)
    for (std::uint32_t y = 0; y < g.dims[1]; ++y)
      for (std::uint32_t x = 0; x < g.dims[0]; ++x)
        if (occ.test(x, y, z)) dist[g.index(x, y, z)] = 0;
  const std::size_t longest = std::max({g.dims[0], g.dims[1], g.dims[2]});
  std::vector<double> f(longest), d(longest), zz(longest + 2);
  std::vector<long> v(longest);
  for (int axis = 0; axis < 3; ++axis) {
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    for (std::uint32_t j = 0; j < g.dims[a1]; ++j)
      for (std::uint32_t i = 0; i < g.dims[a2]; ++i) {
        std::array<std::uint32_t, 3> c{};
        c[a1] = j;
        c[a2] = i;
        for (std::uint32_t t = 0; t < g.dims[axis]; ++t) {
          c[axis] = t;
          f[t] = dist[g.index(c[0], c[1], c[2])];
        }
        edt_line(f, g.dims[axis], d, v, zz);
        for (std::uint32_t t = 0; t < g.dims[axis]; ++t) {
          c[axis] = t;
          dist[g.index(c[0], c[1], c[2])] = f[t];
        }
      }
  }
  for (auto& x : dist) x = x >= far ? std::numeric_limits<double>::infinity() : std::sqrt(x) * g.h;
  return dist;
}

enum class Mode { fill, restore };

RepairResult repair(const SurfaceMesh& input, const std::array<double, 6>& box, const ModelDatabase& db,
                    const RepairOptions& opt, SurfaceMesh& out, Mode mode) {
  const auto t0 = std::chrono::steady_clock::now();
  out.clear();
  MeshRequirements needs;
  require_mesh(input, needs, "the input mesh");
  if (!(opt.side_band > 0 && opt.side_band < 0.5) || !(opt.centre_radius >= 0) || !(opt.hole_distance >= 0) ||
      !(opt.max_score >= 0))
    throw Error(ErrorCategory::invalid_argument,
                "repair: side_band must be in (0, 0.5), centre_radius, hole_distance and max_score >= 0");
  RepairResult r;
  r.match = db.search(input, box, opt.search);  // checks the box and the database
  r.ms_search = r.match.ms;
  const double score = r.match.levels.back().scores.front().score;
  if (score > opt.max_score) {
    r.status = RepairStatus::no_match;
    r.message = "the best model, '" + r.match.name + "', matches the box with score " + std::to_string(score) +
                " (above max_score " + std::to_string(opt.max_score) +
                "): add a model of this shape to the database, check the box, or raise max_score";
    r.placement = r.match.placement;
    r.ms_total = internal::ms_since(t0);
    return r;
  }
  const double s = shortest_side(box);

  // Place the model, then refine on the two surfaces in the box.
  auto t = std::chrono::steady_clock::now();
  r.placement = r.match.placement;
  SurfaceMesh model = transformed_copy(db.mesh(r.match.model), r.placement);
  const BoxSelection in_query{{box[0], box[1], box[2]}, {box[3], box[4], box[5]}};
  if (opt.refine) {
    std::vector<std::size_t> part_input, part_model;
    try {
      part_input = select_faces(input, in_query, {}, "the input");
      part_model = select_faces(model, in_query, {}, "the database model");
    } catch (const Error&) {
      part_model.clear();
    }
    if (!part_input.empty() && !part_model.empty()) {
      const IcpTarget target(part_cloud(input, part_input));
      const PointCloud source = part_cloud(model, part_model);
      IcpOptions io;
      io.trim_fraction = 0.8;  // a hole, or a flaw, is not on both
      io.max_iterations = 40;
      const double h = db.voxel_sizes().back();
      Transform step;
      for (double reach : {3.0 * h, 0.75 * h}) {
        io.max_correspondence_distance = reach;
        const IcpResult ir = icp(target, source, step, io);
        if (ir.fitness > 0) step = ir.transform, r.refinement = ir;
      }
      r.placement = r.placement.then(step);
      transform_mesh(model, step);
    }
  }
  r.ms_refine = internal::ms_since(t);

  // Constraints (§5.1-5.2).
  std::vector<std::size_t> keep_input = near_sides(input, box, opt.side_band * s), keep_model;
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
    const double longest = std::max({box[3] - box[0], box[4] - box[1], box[5] - box[2]});
    g.h = longest / 64;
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
  }
  std::sort(keep_model.begin(), keep_model.end());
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

  t = std::chrono::steady_clock::now();
  ComposeOptions co = opt.compose;
  co.volume = box;
  const bool chosen_grid = co.resolution != 0 || co.voxel_size != 0;
  if (!chosen_grid) co.resolution = 64;
  r.compose = compose(input, keep_input, model, keep_model, co, out);
  // A seam that folds or stays open at one grid is often clean at another (the cut moves by
  // a voxel or two): without a grid chosen by the caller, try two more before giving up.
  for (std::uint32_t res : {80u, 48u}) {
    if (chosen_grid || !is_flawed(r.compose.status)) break;
    ComposeOptions again = co;
    again.resolution = res;
    SurfaceMesh other;
    ComposeResult c = compose(input, keep_input, model, keep_model, again, other);
    if (c.status == ComposeStatus::composed || c.status == ComposeStatus::cancelled) {
      r.compose = std::move(c);
      out = std::move(other);
    }
  }
  r.ms_compose = internal::ms_since(t);
  if (is_flawed(r.compose.status)) {
    r.status = RepairStatus::flawed;
    r.message = r.compose.message;
  } else if (r.compose.status != ComposeStatus::composed) {
    r.status = RepairStatus::not_composed;
    r.message = r.compose.message;
    out.clear();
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
