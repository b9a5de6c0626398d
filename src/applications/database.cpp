// SPDX-License-Identifier: GPL-3.0-or-later
// The model database and its coarse-to-fine search (database.h).
#include <graft/applications/database.h>
#include <graft/composition/rasterize.h>
#include <graft/core/error.h>
#include <graft/core/internal/parallel.h>
#include <graft/core/internal/timing.h>
#include <graft/core/mesh_report.h>
#include <graft/io/atomic_file.h>
#include <graft/io/read_mesh.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <numeric>

namespace graft {
namespace {

inline int popcount(std::uint64_t x) {  // portable (no -mpopcnt): a few shifts and masks
  x = x - ((x >> 1) & 0x5555555555555555ull);
  x = (x & 0x3333333333333333ull) + ((x >> 2) & 0x3333333333333333ull);
  x = (x + (x >> 4)) & 0x0f0f0f0f0f0f0f0full;
  return static_cast<int>((x * 0x0101010101010101ull) >> 56);
}

// The 64 bits of a row starting at bit `start` (may be negative or past the end: zeros there).
inline std::uint64_t row_bits(const std::uint64_t* row, long words, long start) {
  const long w = start >= 0 ? start / 64 : -((63 - start) / 64);
  const int s = static_cast<int>(start - 64 * w);
  const std::uint64_t lo = (w >= 0 && w < words) ? row[w] : 0;
  const std::uint64_t hi = (w + 1 >= 0 && w + 1 < words) ? row[w + 1] : 0;
  return s ? (lo >> s) | (hi << (64 - s)) : lo;
}

// The query at one level: its occupancy on the models' lattice, of which only the voxels
// whose centres lie in the query box count (`lo`..`hi`, and `xmask` per word of a row).
struct Query {
  OccupancyGrid occ;  // bits outside the box cleared
  std::array<long, 3> lo{}, hi{};
  std::vector<std::uint64_t> xmask;
  std::vector<int> row_bits;  // per row (y, z): its voxels set
};

// The score of the query placed with its voxel (0, 0, 0) on voxel `o` of the model `m`.
double site_score(const Query& q, const OccupancyGrid& m, const std::array<long, 3>& o) {
  const long qw = static_cast<long>(q.occ.words_per_row), mw = static_cast<long>(m.words_per_row);
  const long ny = m.grid.dims[1], nz = m.grid.dims[2], qy = q.occ.grid.dims[1];
  long differ = 0, model = 0;
  for (long z = q.lo[2]; z <= q.hi[2]; ++z) {
    const long mz = o[2] + z;
    for (long y = q.lo[1]; y <= q.hi[1]; ++y) {
      const std::size_t qr = static_cast<std::size_t>(y + qy * z);
      const long my = o[1] + y;
      if (mz < 0 || mz >= nz || my < 0 || my >= ny) {
        differ += q.row_bits[qr];
        continue;
      }
      const std::uint64_t* qrow = &q.occ.words[qr * q.occ.words_per_row];
      const std::uint64_t* mrow = &m.words[static_cast<std::size_t>(my + ny * mz) * m.words_per_row];
      for (long i = 0; i < qw; ++i) {
        const std::uint64_t b = row_bits(mrow, mw, o[0] + 64 * i) & q.xmask[i];
        differ += popcount(b ^ qrow[i]);
        model += popcount(b);
      }
    }
  }
  const long occupied = static_cast<long>(q.occ.occupied) + model;
  return occupied > 0 ? static_cast<double>(differ) / static_cast<double>(occupied) : 1.0;
}

// The best site of `q` on `m` among lo..hi (inclusive, per axis); ties go to the first in
// z, y, x order.
SiteScore best_site(const Query& q, const OccupancyGrid& m, const std::array<long, 3>& lo,
                    const std::array<long, 3>& hi) {
  SiteScore best;
  best.score = 2;
  for (long z = lo[2]; z <= hi[2]; ++z)
    for (long y = lo[1]; y <= hi[1]; ++y)
      for (long x = lo[0]; x <= hi[0]; ++x) {
        const double s = site_score(q, m, {x, y, z});
        if (s < best.score) best.score = s, best.site = {x, y, z};
      }
  return best;
}

constexpr const char* cache_magic = "graft-database-cache 1";

struct FileStamp {
  std::string path;
  std::uintmax_t size = 0;
  long long mtime = 0;
  bool operator==(const FileStamp& o) const { return path == o.path && size == o.size && mtime == o.mtime; }
};

FileStamp stamp(const std::filesystem::path& p) {
  std::error_code ec;
  FileStamp s;
  s.path = std::filesystem::absolute(p, ec).lexically_normal().string();
  s.size = std::filesystem::file_size(p, ec);
  s.mtime = static_cast<long long>(std::filesystem::last_write_time(p, ec).time_since_epoch().count());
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
  if (o.levels < 1 || o.levels > 6) throw Error(ErrorCategory::invalid_argument, "model database: levels must be 1..6");
  if (!(o.finest_voxel >= 0) || !std::isfinite(o.finest_voxel) || !(o.finest_divisions >= 1) ||
      !std::isfinite(o.finest_divisions))
    throw Error(ErrorCategory::invalid_argument,
                "model database: finest_voxel must be finite and >= 0, finest_divisions finite and >= 1");
}

// Voxels along each axis for `extent` at side h, or an Error(resource_limit) when the grid
// would exceed 4e8 voxels (checked in floating point, before any integer conversion).
std::array<std::uint32_t, 3> grid_dims(const std::array<double, 3>& extent, double h, const std::string& what) {
  std::array<std::uint32_t, 3> d{};
  double total = 1;
  for (int k = 0; k < 3; ++k) {
    const double n = std::max(1.0, std::ceil(extent[k] / h));
    total *= n;
    if (!std::isfinite(n) || n > 4e8 || !(total <= 4e8))
      throw Error(ErrorCategory::resource_limit, what + " would need more than 4e8 voxels",
                  "use a smaller box or a coarser finest voxel");
    d[k] = static_cast<std::uint32_t>(n);
  }
  return d;
}

// `fine` with each 2x2x2 block of voxels or-ed into one voxel of `coarse` (same origin, twice
// the side; fine voxels beyond the coarse grid are dropped).
OccupancyGrid coarsened(const OccupancyGrid& fine, const VoxelGrid& coarse) {
  OccupancyGrid c;
  c.grid = coarse;
  c.words_per_row = (std::size_t(coarse.dims[0]) + 63) / 64;
  c.words.assign(c.words_per_row * coarse.dims[1] * coarse.dims[2], 0);
  const auto& fd = fine.grid.dims;
  for (std::uint32_t z = 0; z < fd[2]; ++z)
    for (std::uint32_t y = 0; y < fd[1]; ++y) {
      if (z / 2 >= coarse.dims[2] || y / 2 >= coarse.dims[1]) continue;
      const std::uint64_t* row = &fine.words[(y + std::size_t(fd[1]) * z) * fine.words_per_row];
      std::uint64_t* out = &c.words[(y / 2 + std::size_t(coarse.dims[1]) * (z / 2)) * c.words_per_row];
      for (std::size_t w = 0; w < fine.words_per_row; ++w)
        for (std::uint64_t bits = row[w]; bits; bits &= bits - 1) {
          const std::size_t x = (64 * w + static_cast<std::size_t>(__builtin_ctzll(bits))) / 2;
          if (x < coarse.dims[0]) out[x / 64] |= std::uint64_t(1) << (x % 64);
        }
    }
  for (auto w : c.words) c.occupied += popcount(w);
  return c;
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

ModelDatabase::ModelDatabase(std::vector<SurfaceMesh> models, std::vector<std::string> names,
                             const DatabaseOptions& options)
    : names_(std::move(names)), meshes_(std::move(models)), options_(options) {
  if (meshes_.empty()) throw Error(ErrorCategory::invalid_argument, "model database: no models", "give at least one");
  if (names_.size() != meshes_.size())
    throw Error(ErrorCategory::invalid_argument, "model database: " + std::to_string(names_.size()) + " names for " +
                                                     std::to_string(meshes_.size()) + " models");
  std::vector<const SurfaceMesh*> ptrs;
  for (const auto& m : meshes_) ptrs.push_back(&m);
  rasterize_all(ptrs);
}

void ModelDatabase::rasterize_all(const std::vector<const SurfaceMesh*>& models) {
  check_options(options_);
  MeshRequirements needs;
  needs.manifold = false;
  std::vector<std::array<double, 6>> boxes;
  std::vector<double> diagonals;
  for (std::size_t i = 0; i < models.size(); ++i) {
    const MeshReport rep = inspect_mesh(*models[i]);
    require(rep, needs, "database model '" + names_[i] + "'");
    boxes.push_back(
        {rep.bbox_min[0], rep.bbox_min[1], rep.bbox_min[2], rep.bbox_max[0], rep.bbox_max[1], rep.bbox_max[2]});
    diagonals.push_back(rep.bbox_diagonal);
  }
  std::vector<double> sorted = diagonals;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double finest =
      options_.finest_voxel > 0 ? options_.finest_voxel : sorted[sorted.size() / 2] / options_.finest_divisions;
  if (!(finest > 0)) throw Error(ErrorCategory::invalid_mesh, "model database: the models have no extent");
  voxel_.clear();
  for (int l = 0; l < options_.levels; ++l) voxel_.push_back(finest * std::ldexp(1.0, options_.levels - 1 - l));
  // Each model's grids share one origin (its box less one coarsest voxel, on the coarsest
  // lattice through 0), so that a site at one level is twice that site at the next, and every
  // grid is on the finest lattice, as the query's grid is: at the finest level a site is an
  // exact shift of the model's voxels.
  origin_.assign(models.size(), {0, 0, 0});
  rasters_.assign(models.size(), std::vector<OccupancyGrid>(voxel_.size()));
  for (std::size_t i = 0; i < models.size(); ++i) {
    for (int k = 0; k < 3; ++k) origin_[i][k] = (std::floor(boxes[i][k] / voxel_[0]) - 1) * voxel_[0];
    // The finest level is rasterized; each coarser one is the one below with every 2x2x2
    // block or-ed into a voxel (a face meets a closed voxel exactly when it meets one of its
    // eight halves, and the model lies well inside the finest grid).
    std::array<double, 3> extent{};
    for (int k = 0; k < 3; ++k) extent[k] = boxes[i][k + 3] + voxel_[0] - origin_[i][k];
    for (std::size_t l = voxel_.size(); l-- > 0;) {
      VoxelGrid g;
      g.origin = origin_[i];
      g.h = voxel_[l];
      g.dims = grid_dims(extent, voxel_[l], "model database: model '" + names_[i] + "'");
      rasters_[i][l] = l + 1 == voxel_.size() ? rasterize_occupancy(*models[i], g) : coarsened(rasters_[i][l + 1], g);
    }
  }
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
    if (!e.is_regular_file(fec)) continue;
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext == ".off" || ext == ".obj" || ext == ".ply" || ext == ".stl") files.push_back(e.path());
  }
  if (ec) throw Error(ErrorCategory::io, "model database: cannot list '" + folder.string() + "': " + ec.message());
  if (files.empty())
    throw Error(ErrorCategory::io, "model database: no mesh files (.off .obj .ply .stl) in '" + folder.string() + "'");
  std::sort(files.begin(), files.end());
  return open_files(std::move(files), options, cache);
}

ModelDatabase ModelDatabase::open_files(std::vector<std::filesystem::path> files, const DatabaseOptions& options,
                                        const std::filesystem::path& cache) {
  if (files.empty()) throw Error(ErrorCategory::invalid_argument, "model database: no files");
  check_options(options);
  ModelDatabase db;
  db.options_ = options;
  db.files_ = files;
  for (const auto& f : files) db.names_.push_back(f.stem().string());
  std::vector<FileStamp> stamps;
  for (const auto& f : files) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(f, ec))
      throw Error(ErrorCategory::io, "model database: '" + f.string() + "' is not a readable file");
    stamps.push_back(stamp(f));
  }
  // The cache: the options, then per model its stamp and every level's grid and words.
  if (!cache.empty()) {
    std::ifstream is(cache, std::ios::binary);
    std::string magic;
    bool ok = is && get_string(is, magic) && magic == cache_magic;
    int levels = 0;
    double finest = 0, divisions = 0;
    std::uint64_t n = 0;
    ok = ok && get(is, levels) && get(is, finest) && get(is, divisions) && get(is, n) && levels == options.levels &&
         finest == options.finest_voxel && divisions == options.finest_divisions && n == files.size();
    std::vector<double> voxel(ok ? levels : 0);
    for (auto& v : voxel) ok = ok && get(is, v);
    std::vector<std::array<double, 3>> origins;
    std::vector<std::vector<OccupancyGrid>> rasters;
    for (std::uint64_t i = 0; ok && i < n; ++i) {
      FileStamp s;
      ok = get_string(is, s.path) && get(is, s.size) && get(is, s.mtime) && s == stamps[i];
      std::array<double, 3> o{};
      for (auto& c : o) ok = ok && get(is, c);
      origins.push_back(o);
      rasters.emplace_back(static_cast<std::size_t>(levels));
      for (auto& g : rasters.back()) {
        std::uint64_t words = 0, occupied = 0;
        ok = ok && get(is, g.grid.origin) && get(is, g.grid.h) && get(is, g.grid.dims) && get(is, occupied) &&
             get(is, words);
        if (!ok) break;
        g.occupied = occupied;
        // A corrupt cache is a miss, never a crash: sizes as in rasterize_all, checked in
        // floating point first.
        const double voxels = double(g.grid.dims[0]) * g.grid.dims[1] * g.grid.dims[2];
        const std::size_t l = static_cast<std::size_t>(&g - rasters.back().data());
        ok = voxels >= 1 && voxels <= 4e8 && g.grid.h == voxel[l] && g.grid.origin == o && occupied <= voxels;
        if (!ok) break;
        g.words_per_row = (std::size_t(g.grid.dims[0]) + 63) / 64;
        ok = words == g.words_per_row * g.grid.dims[1] * g.grid.dims[2];
        if (!ok) break;
        g.words.resize(words);
        ok = static_cast<bool>(is.read(reinterpret_cast<char*>(g.words.data()),
                                       static_cast<std::streamsize>(words * sizeof(std::uint64_t))));
      }
    }
    if (ok) {
      db.voxel_ = voxel;
      db.origin_ = origins;
      db.rasters_ = std::move(rasters);
      db.from_cache_ = true;
      return db;
    }
  }
  {
    std::vector<SurfaceMesh> meshes(files.size());
    std::vector<const SurfaceMesh*> ptrs;
    for (std::size_t i = 0; i < files.size(); ++i) {
      read_mesh(files[i], meshes[i]);
      ptrs.push_back(&meshes[i]);
    }
    db.rasterize_all(ptrs);
  }
  if (!cache.empty()) try {
      io::write_file_atomically(
          cache,
          [&](std::ostream& os) {
            put_string(os, cache_magic);
            put(os, options.levels);
            put(os, options.finest_voxel);
            put(os, options.finest_divisions);
            put(os, static_cast<std::uint64_t>(files.size()));
            for (double v : db.voxel_) put(os, v);
            for (std::size_t i = 0; i < files.size(); ++i) {
              put_string(os, stamps[i].path);
              put(os, stamps[i].size);
              put(os, stamps[i].mtime);
              for (double c : db.origin_[i]) put(os, c);
              for (const auto& g : db.rasters_[i]) {
                put(os, g.grid.origin);
                put(os, g.grid.h);
                put(os, g.grid.dims);
                put(os, static_cast<std::uint64_t>(g.occupied));
                put(os, static_cast<std::uint64_t>(g.words.size()));
                os.write(reinterpret_cast<const char*>(g.words.data()),
                         static_cast<std::streamsize>(g.words.size() * sizeof(std::uint64_t)));
              }
            }
          },
          files, true);
    } catch (const Error&) {
      // A cache that cannot be written (a read-only folder) only costs time next run.
    }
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
  double shortest = 1e300;
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(query[k]) || !std::isfinite(query[k + 3]) || !(query[k + 3] > query[k]))
      throw Error(ErrorCategory::invalid_argument, "database search: the query box is empty, inverted or not finite",
                  "give x0,y0,z0,x1,y1,z1 with x0 < x1, y0 < y1, z0 < z1");
    shortest = std::min(shortest, query[k + 3] - query[k]);
  }
  if (options.radius < 1 || options.radius > 16)
    throw Error(ErrorCategory::invalid_argument, "database search: radius must be 1..16");
  if (!(options.min_query_voxels > 0) || !std::isfinite(options.min_query_voxels))
    throw Error(ErrorCategory::invalid_argument, "database search: min_query_voxels must be a positive number");
  MeshRequirements needs;
  needs.manifold = false;
  require_mesh(input, needs, "the query mesh");
  const std::size_t finest = voxel_.size() - 1;
  std::size_t first = finest;
  if (options.coarse_to_fine) {
    first = 0;
    while (first < finest && voxel_[first] * options.min_query_voxels > shortest) ++first;
  }
  SearchResult r;
  std::vector<std::size_t> candidates(size());
  std::iota(candidates.begin(), candidates.end(), std::size_t(0));
  std::vector<std::array<long, 3>> previous(size(), {0, 0, 0});
  // The query's grids start on the lattice of the first level searched, as the models' grids
  // do: at every level a site is an exact shift of the model's voxels.
  std::array<double, 3> q0{};
  for (int k = 0; k < 3; ++k) q0[k] = std::floor(query[k] / voxel_[first]) * voxel_[first];
  Progress progress(options.progress);
  for (std::size_t l = first; l <= finest; ++l) {
    if (!progress.report("search", static_cast<double>(l - first) / static_cast<double>(finest - first + 1)))
      progress.throw_if_cancelled("the database search");
    VoxelGrid qg;
    qg.h = voxel_[l];
    qg.origin = q0;
    Query q;
    std::array<double, 3> extent{};
    for (int k = 0; k < 3; ++k) extent[k] = query[k + 3] - q0[k];
    grid_dims(extent, qg.h, "database search: the query box");  // throws when too large
    for (int k = 0; k < 3; ++k) {                               // the voxels whose centres are in the box
      q.lo[k] = static_cast<long>(std::ceil((query[k] - q0[k]) / qg.h - 0.5));
      q.hi[k] = std::max(q.lo[k], static_cast<long>(std::floor((query[k + 3] - q0[k]) / qg.h - 0.5)));
      qg.dims[k] = static_cast<std::uint32_t>(q.hi[k] + 1);
    }
    q.occ = rasterize_occupancy(input, qg);
    q.xmask.assign(q.occ.words_per_row, 0);
    for (long x = q.lo[0]; x <= q.hi[0]; ++x) q.xmask[x / 64] |= std::uint64_t(1) << (x % 64);
    q.row_bits.assign(std::size_t(qg.dims[1]) * qg.dims[2], 0);
    q.occ.occupied = 0;
    for (std::uint32_t z = 0; z < qg.dims[2]; ++z)
      for (std::uint32_t y = 0; y < qg.dims[1]; ++y) {
        const std::size_t row = y + std::size_t(qg.dims[1]) * z;
        const bool in = z >= q.lo[2] && y >= q.lo[1];
        for (std::size_t i = 0; i < q.occ.words_per_row; ++i) {
          std::uint64_t& w = q.occ.words[row * q.occ.words_per_row + i];
          w = in ? w & q.xmask[i] : 0;
          q.row_bits[row] += popcount(w);
        }
        q.occ.occupied += q.row_bits[row];
      }
    if (q.occ.occupied == 0)
      throw Error(ErrorCategory::empty_selection, "database search: no surface of the input lies in the query box",
                  "draw the box around the part of the model to restore or fill");
    std::vector<SiteScore> scores(candidates.size());
    internal::for_blocks(candidates.size(), 1, [&](std::size_t b, std::size_t e) {
      for (std::size_t c = b; c < e; ++c) {
        const std::size_t m = candidates[c];
        const OccupancyGrid& mg = rasters_[m][l];
        std::array<long, 3> lo{}, hi{};
        for (int k = 0; k < 3; ++k) {
          if (l == first) {  // every site whose centre is on the model's grid
            lo[k] = -static_cast<long>(qg.dims[k] / 2);
            hi[k] = static_cast<long>(mg.grid.dims[k]) - 1 - static_cast<long>(qg.dims[k] / 2);
          } else {  // around the previous level's best site
            lo[k] = 2 * previous[m][k] - options.radius;
            hi[k] = 2 * previous[m][k] + options.radius;
          }
        }
        scores[c] = best_site(q, mg, lo, hi);
        scores[c].model = m;
      }
    });
    std::sort(scores.begin(), scores.end(), [](const SiteScore& a, const SiteScore& b) {
      return a.score != b.score ? a.score < b.score : a.model < b.model;
    });
    for (const auto& s : scores) previous[s.model] = s.site;
    r.levels.push_back({voxel_[l], scores});
    candidates.clear();
    const std::size_t keep = l == finest ? scores.size() : (scores.size() + 1) / 2;
    for (std::size_t c = 0; c < keep; ++c) candidates.push_back(scores[c].model);
  }
  const SiteScore& best = r.levels.back().scores.front();
  r.model = best.model;
  r.name = names_[best.model];
  std::array<double, 3> t{};
  for (int k = 0; k < 3; ++k) t[k] = q0[k] - (origin_[best.model][k] + best.site[k] * voxel_[finest]);
  r.placement = Transform::translation(t[0], t[1], t[2]);
  r.ms = internal::ms_since(t0);
  return r;
}

}  // namespace graft
