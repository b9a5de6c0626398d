// SPDX-License-Identifier: GPL-3.0-or-later
// The model database and its search (database.h).
#include <graft/applications/database.h>
#include <graft/composition/rasterize.h>
#include <graft/core/error.h>
#include <graft/core/internal/parallel.h>
#include <graft/core/internal/timing.h>
#include <graft/core/mesh_report.h>
#include <graft/io/atomic_file.h>
#include <graft/io/read_mesh.h>
#include <graft/registration/internal/surface_fit.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>
#include <unordered_map>
#include <unordered_set>

namespace graft {
namespace {

using P3 = std::array<double, 3>;
using Box = std::array<double, 6>;

using internal::capped_distance;
using internal::rigid_inverse;
using internal::trimmed_mean;
using Triangle = internal::SampleTriangle;
constexpr auto sub = internal::sub3;
constexpr auto dot = internal::dot3;
constexpr auto mix = internal::mix64;
bool in_box(const P3& p, const Box& b) {
  return p[0] >= b[0] && p[0] <= b[3] && p[1] >= b[1] && p[1] <= b[4] && p[2] >= b[2] && p[2] <= b[5];
}
double box_diagonal(const Box& b) {
  return std::sqrt((b[3] - b[0]) * (b[3] - b[0]) + (b[4] - b[1]) * (b[4] - b[1]) + (b[5] - b[2]) * (b[5] - b[2]));
}
Box grown(const Box& b, double factor) {  // about its centre
  Box g{};
  for (int k = 0; k < 3; ++k) {
    const double c = 0.5 * (b[k] + b[k + 3]), h = 0.5 * factor * (b[k + 3] - b[k]);
    g[k] = c - h, g[k + 3] = c + h;
  }
  return g;
}

// The triangles of `m` (all, or those whose bounding box meets `near`), with their areas.
std::vector<Triangle> triangles(const SurfaceMesh& m, const Box* near = nullptr) {
  std::vector<Triangle> t;
  t.reserve(near ? 0 : m.number_of_faces());
  for (auto f : m.faces()) {
    Triangle tr;
    P3* c[3] = {&tr.a, &tr.b, &tr.c};
    int i = 0;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) {
      if (i == 3) break;
      const auto& p = m.point(v);
      *c[i++] = {p.x(), p.y(), p.z()};
    }
    if (i < 3) continue;
    if (near) {
      bool meets = true;
      for (int k = 0; k < 3 && meets; ++k)
        meets = std::max({tr.a[k], tr.b[k], tr.c[k]}) >= (*near)[k] && std::min({tr.a[k], tr.b[k], tr.c[k]}) <= (*near)[k + 3];
      if (!meets) continue;
    }
    if (internal::make_triangle(tr.a, tr.b, tr.c, tr)) t.push_back(tr);
  }
  return t;
}

// About `target` points of the triangles' surface that `keep` accepts (a box, a ring): sampled
// again, denser, while too few land there. The area they stand for goes to `area`.
template <class Keep>
PointCloud sample_region(const std::vector<Triangle>& tris, std::size_t target, std::uint64_t seed, Keep&& keep,
                         double& area) {
  area = 0;
  const double all = internal::total_area(tris);
  std::size_t n = target;
  PointCloud c;
  for (int round = 0; round < 4; ++round) {
    c = internal::sample_surface(tris, n, seed, keep);
    if (c.size() >= target * 9 / 10 || n >= 64 * target) break;
    n = c.points.empty() ? 8 * n : std::min<std::size_t>(64 * target, static_cast<std::size_t>(1.1 * n * target / c.size()) + 1);
  }
  area = all * static_cast<double>(c.size()) / static_cast<double>(n);
  return c;
}

constexpr std::uint64_t model_seed = 0x67726166742d6462ull;  // the same samples for the same mesh

PointCloud subset(const PointCloud& c, std::size_t n) {  // n points spread through c's order
  if (c.size() <= n) return c;
  PointCloud s;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = i * c.size() / n;
    s.points.push_back(c.points[j]);
    if (!c.normals.empty()) s.normals.push_back(c.normals[j]);
  }
  return s;
}

PointCloud joined(const PointCloud& a, const PointCloud& b) {
  PointCloud c = a;
  c.points.insert(c.points.end(), b.points.begin(), b.points.end());
  c.normals.insert(c.normals.end(), b.normals.begin(), b.normals.end());
  return c;
}

// The query, sampled once per search.
struct Query {
  Box box{}, ring_box{};
  double diagonal = 0;
  PointCloud inside, ring;        // the input's surface in the box, and around it
  PointCloud coarse;              // a few of both, for the coarse scores
  PointCloud few;                 // fewer still, for the first look at every site
  P3 anchor{};                    // the point of `inside` nearest the box's centre
  std::shared_ptr<IcpTarget> near;  // inside and ring, for the model-to-input distances
  double near_spacing = 0;
  PointCloud whole;  // the whole input (when turned)
  PointCloud whole_few, whole_source;  // 128 and 512 of its points: scores, ICP
  PrincipalFrame whole_frame;
  double whole_diagonal = 0;
};

// How a candidate placement was found (ModelMatch::how), in the order the fine stage tries them.
enum class Kind { as_placed, site, turned };
const char* to_string(Kind k) { return k == Kind::as_placed ? "as placed" : k == Kind::site ? "site" : "turned"; }

struct Candidate {
  Transform placement;
  double coarse = 1;
  Kind kind = Kind::as_placed;
  double whole = 2;  // turned only: how well the turn fits the whole input (coarse, before ICP)
};

// How well `points` of the input, moved back by `back` (input -> model), lie on the model:
// the trimmed mean (best 80%) of their capped distances at scale tau. With a `bound`, the
// points stop as soon as the mean is sure to exceed it (the smallest of the distances seen so
// far, less the largest that the trim may still drop, already sum to more): the result is then
// +infinity, and otherwise exactly the trimmed mean.
double fit(const ModelDatabase::Model& m, const PointCloud& points, const Transform& back, double tau,
           double bound = std::numeric_limits<double>::infinity()) {
  const std::size_t n = points.size();
  const std::size_t k = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(0.8 * n)));
  const std::size_t drop = n > k ? n - k : 0;  // values the trim leaves out
  const bool bounded = std::isfinite(bound);
  std::vector<double> v, top;  // top: the `drop` largest so far, ascending
  v.reserve(n);
  top.reserve(drop);
  double sum = 0, top_sum = 0;
  for (const auto& p : points.points) {
    const double d = capped_distance(*m.target, m.spacing, back.apply(p), tau);
    v.push_back(d);
    if (!bounded) continue;
    sum += d;
    if (drop > 0 && (top.size() < drop || d > top.front())) {
      if (top.size() == drop) top_sum -= top.front(), top.erase(top.begin());
      top.insert(std::upper_bound(top.begin(), top.end(), d), d);
      top_sum += d;
    }
    // (1e-12: rounding; the distances are at most 1 and the points a few hundred)
    if (v.size() > drop && (sum - top_sum) / static_cast<double>(k) > bound + 1e-12)
      return std::numeric_limits<double>::infinity();
  }
  return trimmed_mean(v, 0.8);
}

// The `count` smallest scores seen so far: worst() is the one a new score must beat.
class Best {
 public:
  explicit Best(std::size_t count) : count_(count) {}
  double worst() const {
    return heap_.size() < count_ ? std::numeric_limits<double>::infinity() : heap_.front();
  }
  void add(double s) {
    if (!(s < worst()) && heap_.size() >= count_) return;
    heap_.push_back(s);
    std::push_heap(heap_.begin(), heap_.end());
    if (heap_.size() > count_) std::pop_heap(heap_.begin(), heap_.end()), heap_.pop_back();
  }

 private:
  std::size_t count_;
  std::vector<double> heap_;  // max-heap
};


// The coarse score of a placement on `points` (the query's coarse points, or fewer); above
// `bound`, possibly +infinity (see fit()).
double coarse_score(const Query& q, const ModelDatabase::Model& m, const Transform& placement,
                    const PointCloud* points = nullptr, double bound = std::numeric_limits<double>::infinity()) {
  return fit(m, points ? *points : q.coarse, rigid_inverse(placement), 0.25 * q.diagonal, bound);
}

double fine_score(const Query& q, const ModelDatabase::Model& m, const Transform& placement, double tolerance) {
  const Transform back = rigid_inverse(placement);
  const double tau = tolerance * q.diagonal;
  std::vector<double> in, out, ring;
  for (const auto& p : q.inside.points) in.push_back(capped_distance(*m.target, m.spacing, back.apply(p), tau));
  for (const auto& p : q.ring.points) ring.push_back(capped_distance(*m.target, m.spacing, back.apply(p), tau));
  for (const auto& s : m.target->cloud().points) {
    const P3 p = placement.apply(s);
    if (in_box(p, q.box)) out.push_back(capped_distance(*q.near, q.near_spacing, p, tau));
  }
  return (2 * trimmed_mean(in, 0.8) + trimmed_mean(out, 0.6) + trimmed_mean(ring, 0.9)) / 4;
}

// ICP of `source` (input points) onto the model from `placement` (model -> input), at the
// given reaches; the better of the start and the result by `score`.
template <class Score>
std::pair<Transform, double> refined(const IcpTarget& target, const PointCloud& source, const Transform& placement,
                                     std::initializer_list<double> reaches, int iterations, Score&& score) {
  Transform best = placement;
  double best_score = score(placement);
  Transform step = rigid_inverse(placement);  // input -> model
  IcpOptions io;
  io.trim_fraction = 0.8;
  io.max_iterations = iterations;
  io.max_normal_angle = 75;
  for (double reach : reaches) {
    io.max_correspondence_distance = reach;
    const IcpResult r = icp(target, source, step, io);
    if (r.fitness > 0) step = r.transform;
  }
  const Transform moved = rigid_inverse(step);
  const double s = score(moved);
  if (s < best_score) best = moved, best_score = s;
  return {best, best_score};
}

// The turned candidate of `c` (if any) refined by ICP on the whole input and scored again;
// the list sorted again by coarse score.
void refine_turned(const Query& q, const ModelDatabase::Model& m, std::vector<Candidate>& c) {
  for (auto& cand : c) {
    if (cand.kind != Kind::turned) continue;
    auto whole_score = [&](const Transform& t) {
      return fit(m, q.whole_few, rigid_inverse(t), 0.05 * q.whole_diagonal);
    };
    cand.placement = refined(*m.target, q.whole_source, cand.placement,
                             {0.2 * q.whole_diagonal, 0.05 * q.whole_diagonal}, 10, whole_score)
                         .first;
    cand.coarse = coarse_score(q, m, cand.placement);
  }
  std::stable_sort(c.begin(), c.end(), [](const Candidate& a, const Candidate& b) { return a.coarse < b.coarse; });
}

// Every candidate placement of model `m`, with its coarse score, best first (at most 5:
// as placed, the 3 best sites, the best turn).
std::vector<Candidate> candidates(const Query& q, const ModelDatabase::Model& m, const SearchOptions& o) {
  std::vector<Candidate> out;
  out.push_back({Transform(), coarse_score(q, m, Transform()), Kind::as_placed});
  // Sites: the model's samples, one per cell of a grid a quarter of the box's shortest side
  // wide (wider when that gives more than 256), each put on the query's anchor.
  const double shortest = std::min({q.box[3] - q.box[0], q.box[4] - q.box[1], q.box[5] - q.box[2]});
  const auto& pts = m.target->cloud().points;
  double h = 0.25 * shortest;
  std::vector<std::size_t> sites;
  // The first sample of each cell, cells in (x, y, z) order: a sort of (cell, sample) keys, the
  // cell packed into 63 bits (21 a coordinate, order kept); a model 2^20 cells wide or more
  // takes wider cells.
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (const auto& p : pts)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
  // A round that meets more than 256 cells stops counting there and widens them (a hash set
  // of the cells met); the round that keeps its cells lists each with its first sample.
  std::unordered_set<std::uint64_t> met;
  std::unordered_map<std::uint64_t, std::uint32_t> first;
  for (int round = 0; round < 8; ++round, h *= 1.5) {
    sites.clear();
    long long base[3];
    bool packable = true;
    for (int k = 0; k < 3; ++k) {
      base[k] = static_cast<long long>(std::floor(lo[k] / h));
      packable = packable && std::floor(hi[k] / h) - static_cast<double>(base[k]) < double(1 << 20);
    }
    if (!packable) continue;  // a model a million cells wide: wider cells
    auto key_of = [&](const P3& p) {
      std::uint64_t key = 0;
      for (int k = 0; k < 3; ++k)
        key = (key << 21) | static_cast<std::uint64_t>(static_cast<long long>(std::floor(p[k] / h)) - base[k]);
      return key;
    };
    const bool last = round == 7;
    if (!last) {
      met.clear();
      bool over = false;
      for (const auto& p : pts)
        if (met.insert(key_of(p)).second && met.size() > 256) {
          over = true;
          break;
        }
      if (over) continue;
    }
    first.clear();
    for (std::size_t i = 0; i < pts.size(); ++i) first.emplace(key_of(pts[i]), static_cast<std::uint32_t>(i));
    std::vector<std::pair<std::uint64_t, std::uint32_t>> cells(first.begin(), first.end());
    std::sort(cells.begin(), cells.end());
    for (const auto& c : cells) sites.push_back(c.second);
    break;
  }
  // Every site on a few points; the best 12 again on the coarse points; the best 3 go on.
  // A site that cannot be among the 12 (then the 3) best stops early (fit()'s bound): the
  // same sites win as when every one is scored on every point.
  std::vector<Candidate> by_site;
  Best twelve(12), three(3);
  for (auto i : sites) {
    const Transform t = Transform::translation(q.anchor[0] - pts[i][0], q.anchor[1] - pts[i][1], q.anchor[2] - pts[i][2]);
    by_site.push_back({t, coarse_score(q, m, t, &q.few, twelve.worst()), Kind::site});
    twelve.add(by_site.back().coarse);
  }
  auto by_score = [](const Candidate& a, const Candidate& b) { return a.coarse < b.coarse; };
  std::stable_sort(by_site.begin(), by_site.end(), by_score);
  if (by_site.size() > 12) by_site.resize(12);
  for (auto& c : by_site) {
    c.coarse = coarse_score(q, m, c.placement, nullptr, three.worst());
    three.add(c.coarse);
  }
  std::stable_sort(by_site.begin(), by_site.end(), by_score);
  for (std::size_t i = 0; i < std::min<std::size_t>(3, by_site.size()); ++i) out.push_back(by_site[i]);
  if (o.turned && !q.whole.points.empty()) {
    // The best of the turns on the whole input (its score kept in `whole`); refine_turned()
    // refines it by ICP for the models whose turn fits the whole input best.
    Transform best;
    double best_score = 2;
    for (const Transform& t : internal::frame_placements(m.frame, q.whole_frame)) {
      const double s = fit(m, q.whole_few, rigid_inverse(t), 0.1 * q.whole_diagonal, best_score);
      if (s < best_score) best_score = s, best = t;
    }
    out.push_back({best, coarse_score(q, m, best), Kind::turned, best_score});
  }
  std::stable_sort(out.begin(), out.end(), [](const Candidate& a, const Candidate& b) { return a.coarse < b.coarse; });
  return out;
}

constexpr const char* cache_magic = "graft-database-cache 2";

struct FileStamp {
  std::string path;
  std::uintmax_t size = 0;
  std::uint64_t hash = 0;
  bool operator==(const FileStamp& o) const { return path == o.path && size == o.size && hash == o.hash; }
};

// The file's absolute path, size and a 64-bit hash of its bytes (8 at a time, mixed).
FileStamp stamp(const std::filesystem::path& p) {
  std::error_code ec;
  FileStamp s;
  s.path = std::filesystem::absolute(p, ec).lexically_normal().string();
  std::ifstream is(p, std::ios::binary);
  if (!is) throw Error(ErrorCategory::io, "model database: cannot read '" + p.string() + "'");
  std::vector<char> buf(1 << 20);
  std::uint64_t h = 0x6a09e667f3bcc908ull;
  while (is) {
    is.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    const std::size_t n = static_cast<std::size_t>(is.gcount());
    s.size += n;
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8) {
      std::uint64_t w = 0;
      for (int b = 0; b < 8; ++b) w |= std::uint64_t(static_cast<unsigned char>(buf[i + b])) << (8 * b);
      h = mix(h ^ w);
    }
    std::uint64_t w = 0;
    for (int b = 0; i < n; ++i, ++b) w |= std::uint64_t(static_cast<unsigned char>(buf[i])) << (8 * b);
    if (n % 8) h = mix(h ^ w ^ (std::uint64_t(n % 8) << 60));
  }
  s.hash = mix(h ^ s.size);
  return s;
}

template <class T>
void put(std::ostream& os, const T& v) {
  os.write(reinterpret_cast<const char*>(&v), sizeof v);
}
template <class T>
bool get(std::istream& is, T& v) {
  return static_cast<bool>(is.read(reinterpret_cast<char*>(&v), sizeof v));
}
void put_string(std::ostream& os, const std::string& s) {
  put(os, static_cast<std::uint64_t>(s.size()));
  os.write(s.data(), static_cast<std::streamsize>(s.size()));
}
bool get_string(std::istream& is, std::string& s) {
  std::uint64_t n = 0;
  if (!get(is, n) || n > (1u << 20)) return false;
  s.resize(n);
  return static_cast<bool>(is.read(s.data(), static_cast<std::streamsize>(n)));
}

void check_options(const DatabaseOptions& o) {
  if (o.samples < 1024 || o.samples > (std::size_t(1) << 20))
    throw Error(ErrorCategory::invalid_argument, "model database: samples must be 1024..1048576");
}

bool is_mesh_file(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".off" || ext == ".obj" || ext == ".ply" || ext == ".stl";
}

// A model's samples, area and bounding-box diagonal.
struct Sampled {
  PointCloud cloud;
  double area = 0, diagonal = 0;
};

Sampled sample_model(const SurfaceMesh& m, std::size_t n, const std::string& name) {
  MeshRequirements needs;
  needs.manifold = false;
  const MeshReport rep = inspect_mesh(m);
  require(rep, needs, "database model '" + name + "'");
  const std::vector<Triangle> tris = triangles(m);
  Sampled s;
  s.area = internal::total_area(tris);
  if (!(s.area > 0) || !std::isfinite(s.area))
    throw Error(ErrorCategory::invalid_mesh, "database model '" + name + "' has no area");
  s.cloud = internal::sample_surface(tris, n, model_seed, [](const P3&) { return true; });
  s.diagonal = rep.bbox_diagonal;
  return s;
}

}  // namespace

OccupancyGrid rasterize_occupancy(const SurfaceMesh& mesh, const VoxelGrid& grid) {
  VoxelRaster raster;
  raster.grid = grid;
  raster.bits.assign(grid.size(), 0);
  rasterize_surface(mesh, {}, 1, 0, raster);
  OccupancyGrid o;
  o.grid = grid;
  o.words_per_row = (grid.dims[0] + 63) / 64;
  o.words.assign(o.words_per_row * grid.dims[1] * grid.dims[2], 0);
  for (std::uint32_t z = 0; z < grid.dims[2]; ++z)
    for (std::uint32_t y = 0; y < grid.dims[1]; ++y) {
      std::uint64_t* row = &o.words[(y + std::size_t(grid.dims[1]) * z) * o.words_per_row];
      for (std::uint32_t x = 0; x < grid.dims[0]; ++x)
        if (raster.bits[grid.index(x, y, z)]) {
          row[x / 64] |= std::uint64_t(1) << (x % 64);
          ++o.occupied;
        }
    }
  return o;
}

void ModelDatabase::add_sampled(std::vector<PointCloud> clouds, const std::vector<double>& areas,
                                const std::vector<double>& diagonals) {
  models_.assign(clouds.size(), Model{});
  internal::for_blocks(clouds.size(), 1, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      Model& m = models_[i];
      m.frame = principal_frame(clouds[i]);
      m.target = std::make_shared<const IcpTarget>(std::move(clouds[i]));
      m.area = areas[i];
      m.diagonal = diagonals[i];
      m.spacing = std::sqrt(m.area / static_cast<double>(m.target->cloud().size()));
    }
  });
}

ModelDatabase::ModelDatabase(std::vector<SurfaceMesh> models, std::vector<std::string> names,
                             const DatabaseOptions& options)
    : names_(std::move(names)), meshes_(std::move(models)), options_(options) {
  if (meshes_.empty()) throw Error(ErrorCategory::invalid_argument, "model database: no models", "give at least one");
  if (names_.size() != meshes_.size())
    throw Error(ErrorCategory::invalid_argument, "model database: " + std::to_string(names_.size()) + " names for " +
                                                     std::to_string(meshes_.size()) + " models");
  check_options(options_);
  Progress progress(options_.progress);
  std::vector<PointCloud> clouds(meshes_.size());
  std::vector<double> areas(meshes_.size()), diagonals(meshes_.size());
  for (std::size_t i = 0; i < meshes_.size(); ++i) {
    Sampled s = sample_model(meshes_[i], options_.samples, names_[i]);
    clouds[i] = std::move(s.cloud), areas[i] = s.area, diagonals[i] = s.diagonal;
    if (!progress.report("database", static_cast<double>(i + 1) / static_cast<double>(meshes_.size())))
      progress.throw_if_cancelled("building the model database");
  }
  add_sampled(std::move(clouds), areas, diagonals);
}

ModelDatabase ModelDatabase::open(const std::filesystem::path& folder, const DatabaseOptions& options,
                                  const std::filesystem::path& cache) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    throw Error(ErrorCategory::io, "model database: '" + folder.string() + "' is not a folder",
                "give the folder that holds the database's meshes");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    std::error_code fec;
    if (e.is_regular_file(fec) && is_mesh_file(e.path())) files.push_back(e.path());
  }
  if (ec) throw Error(ErrorCategory::io, "model database: cannot list '" + folder.string() + "': " + ec.message());
  if (files.empty())
    throw Error(ErrorCategory::io, "model database: no mesh files (.off .obj .ply .stl) in '" + folder.string() + "'");
  std::sort(files.begin(), files.end());
  return open_files(std::move(files), options, cache);
}

ModelDatabase ModelDatabase::open_files(std::vector<std::filesystem::path> files, const DatabaseOptions& options,
                                        const std::filesystem::path& cache) {
  namespace fs = std::filesystem;
  if (files.empty()) throw Error(ErrorCategory::invalid_argument, "model database: no files");
  check_options(options);
  if (!cache.empty()) {
    std::error_code ec;
    for (const auto& f : files)
      if (fs::equivalent(f, cache, ec) ||
          fs::absolute(f, ec).lexically_normal() == fs::absolute(cache, ec).lexically_normal())
        throw Error(ErrorCategory::invalid_argument,
                    "model database: the cache '" + cache.string() + "' is one of the database's meshes",
                    "give the cache another name");
    if (is_mesh_file(cache))
      throw Error(ErrorCategory::invalid_argument,
                  "model database: the cache '" + cache.string() + "' has a mesh file's extension",
                  "give the cache another name (the default is .graft-database.cache in the folder)");
  }
  ModelDatabase db;
  db.options_ = options;
  db.files_ = files;
  for (const auto& f : files) db.names_.push_back(f.stem().string());
  std::vector<FileStamp> stamps;
  for (const auto& f : files) {
    std::error_code ec;
    if (!fs::is_regular_file(f, ec))
      throw Error(ErrorCategory::io, "model database: '" + f.string() + "' is not a readable file");
    stamps.push_back(stamp(f));
  }
  Progress progress(options.progress);
  // The cache: the options, then per model its stamp, area, diagonal and samples.
  if (!cache.empty()) {
    std::ifstream is(cache, std::ios::binary);
    std::string magic;
    std::uint64_t samples = 0, n = 0;
    bool ok = is && get_string(is, magic) && magic == cache_magic && get(is, samples) && get(is, n) &&
              samples == options.samples && n == files.size();
    std::vector<PointCloud> clouds;
    std::vector<double> areas, diagonals;
    for (std::uint64_t i = 0; ok && i < n; ++i) {
      FileStamp s;
      double area = 0, diagonal = 0;
      std::uint64_t count = 0;
      ok = get_string(is, s.path) && get(is, s.size) && get(is, s.hash) && s == stamps[i] && get(is, area) &&
           get(is, diagonal) && get(is, count) && count >= 1 && count <= samples && area > 0 && std::isfinite(area);
      if (!ok) break;
      PointCloud c;  // a corrupt cache is a miss, never a crash
      c.points.resize(count);
      c.normals.resize(count);
      ok = static_cast<bool>(is.read(reinterpret_cast<char*>(c.points.data()), static_cast<std::streamsize>(count * sizeof(P3)))) &&
           static_cast<bool>(is.read(reinterpret_cast<char*>(c.normals.data()), static_cast<std::streamsize>(count * sizeof(P3))));
      for (std::size_t k = 0; ok && k < count; ++k)
        ok = std::isfinite(c.points[k][0]) && std::isfinite(c.points[k][1]) && std::isfinite(c.points[k][2]);
      clouds.push_back(std::move(c));
      areas.push_back(area);
      diagonals.push_back(diagonal);
    }
    if (ok) {
      db.add_sampled(std::move(clouds), areas, diagonals);
      db.from_cache_ = true;
      progress.report("database", 1);
      return db;
    }
  }
  std::vector<PointCloud> clouds(files.size());
  std::vector<double> areas(files.size()), diagonals(files.size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    SurfaceMesh m;
    read_mesh(files[i], m);
    Sampled s = sample_model(m, options.samples, db.names_[i]);
    clouds[i] = s.cloud, areas[i] = s.area, diagonals[i] = s.diagonal;
    if (!progress.report("database", static_cast<double>(i + 1) / static_cast<double>(files.size())))
      progress.throw_if_cancelled("building the model database");
  }
  if (!cache.empty()) try {
      io::write_file_atomically(
          cache,
          [&](std::ostream& os) {
            put_string(os, cache_magic);
            put(os, static_cast<std::uint64_t>(options.samples));
            put(os, static_cast<std::uint64_t>(files.size()));
            for (std::size_t i = 0; i < files.size(); ++i) {
              put_string(os, stamps[i].path);
              put(os, static_cast<std::uintmax_t>(stamps[i].size));
              put(os, stamps[i].hash);
              put(os, areas[i]);
              put(os, diagonals[i]);
              put(os, static_cast<std::uint64_t>(clouds[i].size()));
              os.write(reinterpret_cast<const char*>(clouds[i].points.data()),
                       static_cast<std::streamsize>(clouds[i].size() * sizeof(P3)));
              os.write(reinterpret_cast<const char*>(clouds[i].normals.data()),
                       static_cast<std::streamsize>(clouds[i].size() * sizeof(P3)));
            }
          },
          files, true);
    } catch (const Error&) {
      // A cache that cannot be written (a read-only folder) only costs time next run.
    }
  db.add_sampled(std::move(clouds), areas, diagonals);
  return db;
}

SurfaceMesh ModelDatabase::mesh(std::size_t i) const {
  if (i >= size()) throw Error(ErrorCategory::invalid_argument, "model database: no model " + std::to_string(i));
  if (!meshes_.empty()) return meshes_[i];
  SurfaceMesh m;
  read_mesh(files_[i], m);
  return m;
}

SearchResult ModelDatabase::search(const SurfaceMesh& input, const std::array<double, 6>& query,
                                   const SearchOptions& options) const {
  const auto t0 = std::chrono::steady_clock::now();
  if (size() == 0) throw Error(ErrorCategory::invalid_argument, "database search: the database is empty");
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(query[k]) || !std::isfinite(query[k + 3]) || !(query[k + 3] > query[k]))
      throw Error(ErrorCategory::invalid_argument, "database search: the query box is empty, inverted or not finite",
                  "give x0,y0,z0,x1,y1,z1 with x0 < x1, y0 < y1, z0 < z1");
  if (options.finalists < 1) throw Error(ErrorCategory::invalid_argument, "database search: finalists must be >= 1");
  if (options.query_samples < 32 || options.query_samples > (std::size_t(1) << 20))
    throw Error(ErrorCategory::invalid_argument, "database search: query_samples must be 32..1048576");
  if (!(options.tolerance > 0) || !std::isfinite(options.tolerance))
    throw Error(ErrorCategory::invalid_argument, "database search: tolerance must be a positive number");
  MeshRequirements needs;
  needs.manifold = false;
  require_mesh(input, needs, "the query mesh");
  Progress progress(options.progress);
  if (!progress.report("coarse", 0)) progress.throw_if_cancelled("the database search");

  // The query: the input's surface in the box, and in the ring around it.
  Query q;
  q.box = query;
  q.ring_box = grown(query, 2);
  q.diagonal = box_diagonal(query);
  const std::uint64_t seed = 0x71756572792d3031ull;
  const std::vector<Triangle> near = triangles(input, &q.ring_box);
  double area_in = 0, area_ring = 0;
  q.inside = sample_region(near, options.query_samples, seed, [&](const P3& p) { return in_box(p, q.box); }, area_in);
  if (q.inside.size() < 8)
    throw Error(ErrorCategory::empty_selection, "database search: no surface of the input lies in the query box",
                "draw the box around the part of the model to restore or fill");
  q.ring = sample_region(near, options.query_samples, seed + 1,
                         [&](const P3& p) { return in_box(p, q.ring_box) && !in_box(p, q.box); }, area_ring);
  q.coarse = joined(subset(q.inside, 64), subset(q.ring, 64));
  q.few = joined(subset(q.inside, 16), subset(q.ring, 8));
  P3 centre{};
  for (int k = 0; k < 3; ++k) centre[k] = 0.5 * (query[k] + query[k + 3]);
  double nearest = 1e300;
  for (const auto& p : q.inside.points) {
    const P3 d = sub(p, centre);
    if (dot(d, d) < nearest) nearest = dot(d, d), q.anchor = p;
  }
  const PointCloud local = joined(q.inside, q.ring);
  q.near = std::make_shared<IcpTarget>(local);
  q.near_spacing = std::sqrt((area_in + area_ring) / static_cast<double>(local.size()));
  if (options.turned) {
    const std::vector<Triangle> all = triangles(input);
    q.whole = internal::sample_surface(all, 2048, seed + 2, [](const P3&) { return true; });
    q.whole_frame = principal_frame(q.whole);
    q.whole_few = subset(q.whole, 128);
    q.whole_source = subset(q.whole, 512);
    Box b{1e300, 1e300, 1e300, -1e300, -1e300, -1e300};
    for (const auto& p : q.whole.points)
      for (int k = 0; k < 3; ++k) b[k] = std::min(b[k], p[k]), b[k + 3] = std::max(b[k + 3], p[k]);
    q.whole_diagonal = box_diagonal(b);
  }

  // Coarse: every model's candidates.
  std::vector<std::vector<Candidate>> cands(size());
  internal::for_blocks(size(), 1, [&](std::size_t b, std::size_t e) {
    for (std::size_t m = b; m < e; ++m) cands[m] = candidates(q, models_[m], options);
  });
  // The turns that fit the whole input best (a few models, or all for the baseline) are
  // refined by ICP on it: the others' turns are far off and stay as they are.
  if (options.turned) {
    std::vector<std::pair<double, std::size_t>> by_whole;
    for (std::size_t m = 0; m < size(); ++m)
      for (const auto& c : cands[m])
        if (c.kind == Kind::turned) by_whole.push_back({c.whole, m});
    std::stable_sort(by_whole.begin(), by_whole.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    const std::size_t n = options.coarse_to_fine ? std::min(by_whole.size(), 2 * options.finalists) : by_whole.size();
    internal::for_blocks(n, 1, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) refine_turned(q, models_[by_whole[i].second], cands[by_whole[i].second]);
    });
  }
  SearchResult r;
  r.models.resize(size());
  for (std::size_t m = 0; m < size(); ++m) {
    r.models[m].model = m;
    r.models[m].coarse = cands[m].front().coarse;
    r.models[m].placement = cands[m].front().placement;
    r.models[m].how = to_string(cands[m].front().kind);
  }
  std::vector<std::size_t> order(size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return r.models[a].coarse < r.models[b].coarse; });
  const std::size_t finalists = options.coarse_to_fine ? std::min(options.finalists, size()) : size();
  if (!progress.report("refine", 0)) progress.throw_if_cancelled("the database search");

  // Fine: each finalist's candidates refined by ICP of the query (256 points of the box and
  // the ring) onto the model, then scored on all of them.
  const PointCloud source = joined(subset(q.inside, 160), subset(q.ring, 96));
  internal::for_blocks(finalists, 1, [&](std::size_t b, std::size_t e) {
    for (std::size_t f = b; f < e; ++f) {
      const std::size_t m = order[f];
      const Model& model = models_[m];
      ModelMatch& match = r.models[m];
      match.refined = true;
      match.score = 2;
      auto score = [&](const Transform& t) { return fine_score(q, model, t, options.tolerance); };
      // Candidates in a fixed order (as placed, the sites, turned): a later one must score
      // better by a clear margin, so that a model as placed is not traded for a turn that
      // fits the box about as well (a shape symmetric there).
      std::vector<Candidate> ordered = cands[m];
      std::stable_sort(ordered.begin(), ordered.end(),
                       [](const Candidate& a, const Candidate& b) { return a.kind < b.kind; });
      // Only candidates that may win: within 0.15 of the model's best coarse score.
      const double best_coarse = cands[m].front().coarse;
      const double second = cands[m].size() > 1 ? cands[m][1].coarse : best_coarse;  // the 2 best at most
      for (const Candidate& c : ordered) {
        if (c.coarse > best_coarse + 0.15 || c.coarse > second) continue;
        const auto [placed, s] =
            refined(*model.target, source, c.placement, {0.1 * q.diagonal, 0.03 * q.diagonal, 0.01 * q.diagonal}, 15, score);
        if (s < match.score - 0.01) match.score = s, match.placement = placed, match.how = to_string(c.kind);
      }
    }
  });
  std::stable_sort(r.models.begin(), r.models.end(), [](const ModelMatch& a, const ModelMatch& b) {
    if (a.refined != b.refined) return a.refined;
    if (a.refined) return a.score != b.score ? a.score < b.score : a.model < b.model;
    return a.coarse != b.coarse ? a.coarse < b.coarse : a.model < b.model;
  });
  const ModelMatch& best = r.models.front();
  r.model = best.model;
  r.name = names_[best.model];
  r.score = best.score;
  r.placement = best.placement;
  progress.end_stage();
  r.ms = internal::ms_since(t0);
  return r;
}

}  // namespace graft
