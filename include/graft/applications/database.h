// SPDX-License-Identifier: GPL-3.0-or-later
// A database of models for restoration and hole filling (composition paper, §5.1): every model
// sampled once, and a coarse-to-fine search for the model, and the rigid placement of it,
// whose surface looks most like a query box on another mesh (in any units and orientation).
//
// Declarations; the definitions are in src/applications/database.cpp (graft::instances).
#pragma once

#include <graft/composition/voxel_grid.h>
#include <graft/core/progress.h>
#include <graft/core/transform.h>
#include <graft/core/types.h>
#include <graft/registration/icp.h>

#include <CGAL/boost/graph/copy_face_graph.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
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

/// How a database samples its models. Fixed for the whole database, the same for every query.
struct DatabaseOptions {
  /// Surface samples per model, spread evenly by area (stratified, deterministic), each
  /// with its face's normal: 1024..1048576. What a search compares, whatever the model's units
  /// or tessellation.
  std::size_t samples = 8192;
  /// Stage "database", reported after each model is read and sampled (from the calling
  /// thread); a cancel makes the constructor or open() throw Error(cancelled). Not part of
  /// what the cache compares.
  ProgressCallback progress;
};

/// How search() looks.
struct SearchOptions {
  /// Also try each model turned: the placements that map the input's principal axes onto the
  /// model's (4 turns, 24 when two spreads are within 15% of each other); the turns of the
  /// 2 * finalists models they fit best are refined by ICP on the whole input (every model's
  /// without coarse_to_fine). false: the models as the paper's database holds them, in the input's
  /// orientation, searched by translation only.
  bool turned = true;
  /// true: every model's candidate placements are scored coarsely (a few points, a wide
  /// tolerance) and only the `finalists` best models are refined by ICP and scored finely;
  /// false: every model is refined and scored finely (the benchmark's baseline).
  bool coarse_to_fine = true;
  std::size_t finalists = 4;  ///< >= 1
  /// Points sampled from the input's surface in the query box (and as many around it); >= 32.
  std::size_t query_samples = 512;
  /// The fine score's distance scale, a fraction of the query box's diagonal (> 0): surface
  /// this far from the other counts as missing.
  double tolerance = 0.01;
  /// Stages "coarse" and "refine", reported from the calling thread. A cancel makes search()
  /// throw Error(cancelled) before the next stage.
  ProgressCallback progress;
};

/// One model's best placement.
struct ModelMatch {
  std::size_t model = 0;
  double coarse = 1;     ///< the coarse score of its best candidate, in [0, 1]
  double score = 1;      ///< the fine score, in [0, 1] (0: the surfaces agree); 1 when not refined
  bool refined = false;  ///< a finalist (see SearchOptions::coarse_to_fine)
  Transform placement;   ///< moves the model (its own coordinates) onto the input, rigidly
  /// How the placement was found: "as placed" (the model where it is), "site" (moved so that
  /// one of its surface points is the query's), "turned" (the whole input's principal axes).
  std::string how;
};

/// What search() found.
struct SearchResult {
  std::size_t model = 0;  ///< index of the chosen model
  std::string name;
  double score = 1;  ///< the chosen model's fine score
  /// Every model: the finalists by fine score, then the others by coarse score (ties: the
  /// smaller index).
  std::vector<ModelMatch> models;
  /// Moves the chosen model (in its own coordinates) so that its surface lies on the input's
  /// in and around the query box: a rotation and a translation.
  Transform placement;
  double ms = 0;
};

/// A set of models with their surface samples. Build it once; search it many times.
///
/// The query is the input's surface in an axis-aligned box, sampled evenly by area, with a
/// ring of the surface around it (in the box grown to twice its size) as context. Every
/// model is tried at candidate placements (as placed; by translation, each of its surface
/// points put on the query's point nearest the box centre; turned, see SearchOptions), and
/// each placement is scored by truncated distances (point to plane, at the nearest sample,
/// scaled by a tolerance and capped at 1):
///  - the query's points to the model (the best 80%: a flaw or a dent in the box is not on the model),
///  - the model's points in the box to the input (the best 60%: a hole in the input is not on it),
///  - the ring's points to the model (the best 90%),
/// weighted 2 : 1 : 1. The score does not depend on the units, the tessellation or the
/// orientation of either mesh; a re-meshed copy of the input scores near 0 and an unrelated
/// model near 1. Everything is relative to the query box: its size sets the tolerances and
/// the spacing of the translation sites.
class ModelDatabase {
 public:
  ModelDatabase() = default;

  /// A database of the given models (copied; names are for results and messages).
  /// Throws Error(invalid_argument) for no models, a name list of another length or bad
  /// options, Error(invalid_mesh) for a model that is empty, not made of triangles or without
  /// area. O(sum of the models' faces + samples log samples), parallel.
  ModelDatabase(std::vector<SurfaceMesh> models, std::vector<std::string> names, const DatabaseOptions& options = {});

  /// A database of the mesh files (.off .obj .ply .stl) in `folder` (sorted by file name), or
  /// of the given files. With `cache` set, the samples are read from that file when it holds
  /// those of exactly these files (same paths and the same content, by a 64-bit hash of the
  /// bytes) and options, and written there otherwise (atomically; a cache that cannot be
  /// written is skipped). The meshes stay on disk until mesh() asks for one.
  /// Throws Error(io) for a missing folder, an unreadable file or a folder without meshes,
  /// Error(invalid_argument) for a cache path that is one of the files or names a mesh file
  /// (.off .obj .ply .stl): a cache never replaces a mesh.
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
  /// Model i's samples (points on its surface with their faces' normals), in the kd-tree's
  /// order.
  const PointCloud& samples(std::size_t i) const { return models_.at(i).target->cloud(); }
  /// The area of model i's surface and the diagonal of its bounding box.
  double area(std::size_t i) const { return models_.at(i).area; }
  double diagonal(std::size_t i) const { return models_.at(i).diagonal; }
  /// True when open() read the samples from its cache instead of reading every mesh.
  bool from_cache() const { return from_cache_; }

  /// The model, and the rigid placement of it, whose surface best matches `input`'s surface
  /// inside the closed box `query` (x0, y0, z0, x1, y1, z1): see the class comment.
  /// Requires a non-empty database, a triangle mesh, a box with positive extents and input
  /// surface in it: Error(invalid_argument) / Error(empty_selection) otherwise; bad options
  /// are Error(invalid_argument). Deterministic, also in parallel (ties go to the smaller
  /// model index, then the earlier candidate). Complexity: O(F) to sample the input, then
  /// per model O(sites * 128 log S) coarsely (sites: the model's area over a quarter of the
  /// box's shortest side squared, at most 256), and for each finalist ICP runs on 256 points
  /// from up to 2 candidates and fine scores on 2 * query_samples points; S = samples per model.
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

  /// What the search keeps of one model (an implementation detail, public for the search's helpers).
  struct Model {
    std::shared_ptr<const IcpTarget> target;  // the samples and their kd-tree
    PrincipalFrame frame;                     // of the samples
    double area = 0, diagonal = 0, spacing = 0;
  };

 private:
  void add_sampled(std::vector<PointCloud> clouds, const std::vector<double>& areas, const std::vector<double>& diagonals);
  std::vector<std::string> names_;
  std::vector<SurfaceMesh> meshes_;           // in memory, or empty (then from files_)
  std::vector<std::filesystem::path> files_;  // per model, when opened from files
  std::vector<Model> models_;
  DatabaseOptions options_;
  bool from_cache_ = false;
};

}  // namespace graft
