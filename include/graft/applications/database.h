// SPDX-License-Identifier: GPL-3.0-or-later
// A database of models for restoration and hole filling (composition paper, §5.1): every model
// rasterized once at a few resolutions, and a coarse-to-fine search for the part of a model
// that looks most like a query box on another mesh.
//
// Declarations; the definitions are in src/applications/database.cpp (graft::instances).
#pragma once

#include <graft/composition/voxel_grid.h>
#include <graft/core/progress.h>
#include <graft/core/transform.h>
#include <graft/core/types.h>

#include <CGAL/boost/graph/copy_face_graph.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace graft {

/// Which voxels of a grid a surface meets, one bit a voxel, rows along x packed in 64-bit
/// words (bits past the row's end are 0).
struct OccupancyGrid {
  VoxelGrid grid;
  std::size_t words_per_row = 0;
  std::vector<std::uint64_t> words;  ///< row (y, z) starts at (y + ny * z) * words_per_row
  std::size_t occupied = 0;          ///< voxels set

  bool test(std::uint32_t x, std::uint32_t y, std::uint32_t z) const {
    return (words[(y + std::size_t(grid.dims[1]) * z) * words_per_row + x / 64] >> (x % 64)) & 1u;
  }
};

/// The occupancy of `mesh`'s surface in `grid` (exact triangle-box tests, as composition's
/// rasterization). Faces outside the grid are ignored. Requires a triangle mesh. Parallel,
/// deterministic. O(F + the voxels in the faces' bounding boxes).
OccupancyGrid rasterize_occupancy(const SurfaceMesh& mesh, const VoxelGrid& grid);

/// How a database is rasterized. Fixed for the whole database, the same for every query.
struct DatabaseOptions {
  int levels = 3;  ///< resolutions, each voxel half the side of the one before; 1..6
  /// The voxel side of the finest level, in model units; 0: the median of the models'
  /// bounding-box diagonals divided by `finest_divisions`.
  double finest_voxel = 0;
  double finest_divisions = 96;
};

/// How search() looks.
struct SearchOptions {
  /// true: the paper's coarse-to-fine search (every site at the coarsest level, then only
  /// around the last best site, keeping the better half of the models at each level);
  /// false: every site of every model at the finest level only (the benchmark's baseline).
  bool coarse_to_fine = true;
  int radius = 2;  ///< 1..16: sites searched around the previous best one, in voxels of the finer level
  /// Levels whose voxel is coarser than the query box's shortest side divided by this are
  /// skipped (too few voxels across the query to compare shapes).
  double min_query_voxels = 3;
  /// Stage "search", reported at each level (from the calling thread). A cancel makes
  /// search() throw Error(cancelled) before the next level.
  ProgressCallback progress;
};

/// One model's best site at one level.
struct SiteScore {
  std::size_t model = 0;
  double score = 1;                   ///< in [0, 1]: 0 is an exact match of the occupancies
  std::array<long, 3> site{0, 0, 0};  ///< the query's low corner, in the model grid's voxels
};

/// What search() found.
struct SearchResult {
  std::size_t model = 0;  ///< index of the chosen model
  std::string name;
  /// Per level searched, coarse to fine: the voxel side and every model searched there with
  /// its best score, best first (the chosen model is first at the last level).
  struct Level {
    double voxel = 0;
    std::vector<SiteScore> scores;
  };
  std::vector<Level> levels;
  /// Moves the chosen model (in its own coordinates) so that its best sub-volume sits on the
  /// query box: a translation.
  Transform placement;
  double ms = 0;
};

/// A set of models with their rasterizations. Build it once; search it many times.
///
/// Scores: at a site (a placement of the query box on the model's grid, by whole voxels) the
/// occupancies of the query and of the model are compared voxel by voxel; the score is the
/// number of voxels where they differ (the sum of squared differences of 0/1 occupancies)
/// divided by the number of occupied voxels at the site, query and model together (the
/// weights of §5.1: sites with more surface count for more). 0 is a perfect match; a site
/// that holds surface in neither or in only one of the two scores 1.
/// Models are searched by translation only, in their own orientation and scale (as the
/// paper's database, whose models were aligned beforehand): part-in-whole alignment refines
/// the placement afterwards (see repair.h).
class ModelDatabase {
 public:
  ModelDatabase() = default;

  /// A database of the given models (copied; names are for results and messages).
  /// Throws Error(invalid_argument) for no models, a name list of another length or bad
  /// options, Error(invalid_mesh) for a model that is empty or not made of triangles.
  /// O(sum of the models' faces + voxels), parallel.
  ModelDatabase(std::vector<SurfaceMesh> models, std::vector<std::string> names, const DatabaseOptions& options = {});

  /// A database of the mesh files (.off .obj .ply .stl) in `folder` (sorted by file name), or
  /// of the given files. With `cache` set, the rasterizations are read from that file when it
  /// holds those of exactly these files (same paths, sizes and modification times) and
  /// options, and written there (atomically; a cache that cannot be written is skipped)
  /// otherwise. The meshes stay on disk until
  /// mesh() asks for one. Throws Error(io) for a missing folder, an unreadable file or a
  /// folder without meshes.
  static ModelDatabase open(const std::filesystem::path& folder, const DatabaseOptions& options = {},
                            const std::filesystem::path& cache = {});
  static ModelDatabase open_files(std::vector<std::filesystem::path> files, const DatabaseOptions& options = {},
                                  const std::filesystem::path& cache = {});

  std::size_t size() const { return names_.size(); }
  const std::string& name(std::size_t i) const { return names_.at(i); }
  /// Model i, in its own coordinates (read from its file when the database was opened from
  /// files). Throws Error(io) when the file cannot be read any more.
  SurfaceMesh mesh(std::size_t i) const;
  const DatabaseOptions& options() const { return options_; }
  /// The voxel side of each level, coarsest first.
  const std::vector<double>& voxel_sizes() const { return voxel_; }
  /// Model i's occupancy at a level (0 = coarsest).
  const OccupancyGrid& occupancy(std::size_t model, std::size_t level) const { return rasters_.at(model).at(level); }
  /// True when open() read the rasterizations from its cache instead of making them.
  bool from_cache() const { return from_cache_; }

  /// The model and the translation whose surface best matches `input`'s surface inside the
  /// closed box `query` (x0, y0, z0, x1, y1, z1), coarse to fine (see the class comment).
  /// Requires a non-empty database, a box with positive extents and input surface in it:
  /// Error(invalid_argument) / Error(empty_selection) otherwise. Deterministic (ties go to
  /// the smaller model index, then the smaller site). Complexity: coarse to fine, the sites of
  /// the coarsest level times the query's rows there, plus a few sites per finer level;
  /// the baseline, every site of the finest level (8^(levels-1) times as many sites, each
  /// with 4^(levels-1) times as many rows).
  SearchResult search(const SurfaceMesh& input, const std::array<double, 6>& query,
                      const SearchOptions& options = {}) const;
  /// search() for any other CGAL FaceGraph (copied into a graft::SurfaceMesh first).
  template <class FaceGraph>
  SearchResult search(const FaceGraph& input, const std::array<double, 6>& query,
                      const SearchOptions& options = {}) const {
    SurfaceMesh m;
    CGAL::copy_face_graph(input, m);
    return search(m, query, options);
  }

 private:
  void rasterize_all(const std::vector<const SurfaceMesh*>& models);
  std::vector<std::string> names_;
  std::vector<SurfaceMesh> meshes_;            // in memory, or empty (then from files_)
  std::vector<std::filesystem::path> files_;   // per model, when opened from files
  std::vector<std::array<double, 3>> origin_;  // each model's grid origin (all levels)
  std::vector<std::vector<OccupancyGrid>> rasters_;
  std::vector<double> voxel_;
  DatabaseOptions options_;
  bool from_cache_ = false;
};

}  // namespace graft
