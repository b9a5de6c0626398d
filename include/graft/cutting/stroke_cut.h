// SPDX-License-Identifier: GPL-3.0-or-later
// Stroke-based mesh cutting (SnapPaste §7): one rough stroke drawn across one side of a neck or
// a limb cuts the mesh in two, the cut following the surface's concave creases.
//
// Declarations; the definitions are in stroke_cut_impl.h, compiled once into graft::instances.
#pragma once

#include <graft/core/progress.h>
#include <graft/core/types.h>

#include <CGAL/boost/graph/copy_face_graph.h>
#include <CGAL/boost/graph/helpers.h>

#include <array>
#include <memory>
#include <type_traits>
#include <string>
#include <vector>

namespace graft {

/// How a stroke is turned into a cut.
struct StrokeCutOptions {
  /// The fuzzy band: the completed loop widened by this many rings of faces to each side
  /// (the paper's stroke width n). The cut runs inside the band. >= 1.
  int width = 4;
  /// Stroke points farther than this from the surface do not count (model units; 0: 2% of the
  /// bounding-box diagonal).
  double max_distance = 0;
  /// Loop completion, per step from face to face: length / mean edge length h, plus
  /// `inverse_distance_weight` times the paper's ID term (the sum over the stroke's faces of
  /// h / distance: large beside the stroke, so the loop goes round the far side) and
  /// `normal_weight` times its ND term (facing the stroke's way, in [0, 1]).
  double inverse_distance_weight = 10.0;
  double normal_weight = 1.0;
  /// How strongly the cut prefers concave creases: an edge's capacity is its length divided
  /// by 1 + crease_weight * max(0, concavity / mean band concavity - 3), so that only edges well
  /// above the band's typical bend count as creases (mesh noise does not make the cut zig-zag).
  /// Concavity: 1 - cos of the angle between the face normals; a tenth of that for convex edges.
  double crease_weight = 1.0;
  /// How much longer than the shortest cut in the band the crease-following cut may be (a
  /// fraction): a cut along creases that is longer than that takes a detour, and the shortest
  /// cut is made instead. >= 0.
  double crease_detour = 0.05;
  /// Passes of the smoothing that moves a band face to the side of two of its three neighbours.
  int smoothing_passes = 3;
  /// Build the two parts as meshes (O(F)). Without them the result has the side of every face,
  /// the loop and the cut's length (for a preview); StrokeCutter::split() builds them later.
  bool make_parts = true;
  ProgressCallback progress;  ///< stages "stroke", "loop", "cut", "split"
};

enum class StrokeCutStatus {
  cut,                 ///< two parts
  stroke_off_surface,  ///< no stroke point lies within max_distance of the surface
  stroke_too_short,    ///< the stroke covers fewer than three faces in a row
  no_loop,             ///< the stroke's ends cannot be joined around the surface
  not_separating,      ///< the loop does not cut the surface in two (it lies on a handle or a single open patch)
  cancelled
};
const char* to_string(StrokeCutStatus s);

/// What cut() produced.
struct StrokeCutResult {
  StrokeCutStatus status = StrokeCutStatus::stroke_off_surface;
  std::string message;                    ///< what happened, for a status other than `cut`
  SurfaceMesh parts[2];                   ///< the two parts (part 0 holds the stroke's left side); see make_parts
  std::vector<int> side;                  ///< per input face (by index in faces(mesh)): 0 or 1
  std::vector<std::size_t> stroke_faces;  ///< the longest run of consecutive stroke faces
  std::vector<std::size_t> loop_faces;    ///< the completed loop of faces
  std::size_t band_faces = 0;
  /// How the loop was completed: 0 the paper's way (anywhere), 1 along the line where the
  /// stroke's banks meet, 2 along the section by the stroke's plane (when clearly shorter).
  int loop_way = 0;
  double cut_length = 0;                   ///< total length of the edges between the parts
  std::size_t boundary_loops[2] = {0, 0};  ///< border loops of each part (one more than the input's for a clean cut)
  struct Timings {
    double stroke_ms = 0;
    double loop_ms = 0;  ///< loop completion and the band with its sides (tried together)
    /// The band's min cut (made within loop_ms instead when two loops' cuts were compared).
    double cut_ms = 0;
    double smooth_ms = 0, split_ms = 0, total_ms = 0;
  } timings;
};

/// Cuts one triangle mesh along strokes, keeping what does not depend on the stroke: face
/// adjacency, centroids, normals, edge lengths and the AABB tree for projecting stroke points.
///
/// Method (SnapPaste §7), a row of stages (cutting/internal/, each with its CutStages test):
/// 1. the stroke's faces: the stroke sampled at half the mean edge, each sample on its nearest
///    face, and the longest run S of edge-adjacent faces, made taut (no winding round a vertex);
/// 2. the banks: the faces beside S, left and right of its drawing direction, grown over the
///    surface (S a wall) as far as six stroke lengths; then the loop from S's last face back to
///    its first, among the banks' faces: the paper's Dijkstra (length + ID + ND, see
///    StrokeCutOptions), or the shortest path along the line where the banks meet, or along the
///    section by the stroke's plane (a stroke drawn on a screen lies in a plane through the eye;
///    a straight stroke's plane holds its line and the surface's normal);
/// 3. the fuzzy band: the loop widened by `width` rings (narrowed when it would swallow a side);
///    the pieces outside it, each given to the side of the bank most of it joined (a face's say
///    fading with its distance from the stroke); a loop whose pieces the banks do not tell
///    apart (one that came back beside the stroke, or lies on a handle) is not used;
/// 4. Boost's Boykov-Kolmogorov min cut of the band's face graph, capacities favouring short
///    edges on concave creases (kept when at most `crease_detour` longer than the band's
///    shortest cut, which is made otherwise); 5. smoothing; 6. the split.
/// The policy: the paper's loop; if its band fails, the banks' line; then the plane's loop
/// when it is no longer than the loop chosen, or at most 1.5 times as long with a shorter cut.
/// A vertex that both parts would touch in two separate fans is resolved by moving the
/// smaller fan, so that both parts are manifold.
///
/// The mesh must be a triangle mesh without non-manifold vertices (Error(invalid_mesh)
/// otherwise). It is copied; the cutter does not refer to it afterwards. Deterministic.
class StrokeCutter {
 public:
  explicit StrokeCutter(const SurfaceMesh& mesh);
  /// Any other CGAL FaceGraph (e.g. Polyhedron_3): copied into a SurfaceMesh with its faces
  /// in the order of faces(mesh), so that `side` follows that order.
  template <class FaceGraph, std::enable_if_t<!std::is_same_v<FaceGraph, SurfaceMesh>, int> = 0>
  explicit StrokeCutter(const FaceGraph& mesh) : StrokeCutter(copy_of(mesh)) {}
  ~StrokeCutter();
  StrokeCutter(StrokeCutter&&) noexcept;
  StrokeCutter& operator=(StrokeCutter&&) noexcept;

  /// Cuts along `stroke` (points on or near the surface, in drawing order). Throws
  /// Error(invalid_argument) for bad options or a non-finite point; an unusable stroke comes
  /// back as a status. Safe to call from several threads at once (each call takes its own
  /// scratch memory from the cutter's pool: about 110 bytes per face for each call that ran
  /// at the same time as another, kept until the cutter goes; the first call sizes it). Time: the stages touch only what they reach: the
  /// banks (within 6 stroke lengths), the loop's Dijkstra (stopped when it closes; O(F log F)
  /// at worst), the band, and the smaller side (the pieces outside the band are flooded in
  /// turn until one is left); then O(F) to write `side` and, with make_parts, O(F) for the
  /// parts. The stages are in cutting/internal/ (CutStages tests). Measured:
  /// benchmarks/bench_cutting.cpp.
  StrokeCutResult cut(const std::vector<std::array<double, 3>>& stroke, const StrokeCutOptions& options = {}) const;

  /// Builds `result.parts` and `result.boundary_loops` from `result.side` (a result of this
  /// cutter's cut(), made without make_parts, or sides of one's own). Throws
  /// Error(invalid_argument) when `side` does not have a side, 0 or 1, for every face. O(F).
  void split(StrokeCutResult& result) const;
  /// The two parts of a cut as meshes of the input's type (or any FaceGraph): `part0` holds
  /// side 0. From `result.side` (built by split() first when the result has no parts). O(F).
  template <class FaceGraph>
  void split(const StrokeCutResult& result, FaceGraph& part0, FaceGraph& part1) const {
    StrokeCutResult r;
    const StrokeCutResult* with_parts = &result;
    if (result.parts[0].is_empty() && result.parts[1].is_empty()) {
      r.side = result.side;
      split(r);
      with_parts = &r;
    }
    clear(part0);
    clear(part1);
    CGAL::copy_face_graph(with_parts->parts[0], part0);
    CGAL::copy_face_graph(with_parts->parts[1], part1);
  }

  /// The point where the ray from `origin` along `direction` first meets the surface, or
  /// false. For projecting a screen stroke (see project_screen_stroke()).
  bool cast(const std::array<double, 3>& origin, const std::array<double, 3>& direction,
            std::array<double, 3>& hit) const;

  const SurfaceMesh& mesh() const;

 private:
  template <class FaceGraph>
  static SurfaceMesh copy_of(const FaceGraph& mesh) {
    SurfaceMesh m;
    CGAL::copy_face_graph(mesh, m);
    return m;
  }
  struct Data;
  std::unique_ptr<Data> d_;
};

/// A pinhole camera for projecting screen strokes.
struct Camera {
  std::array<double, 3> eye{0, 0, 1}, target{0, 0, 0}, up{0, 1, 0};
  double fov_y_degrees = 40;
  int width = 800, height = 800;  ///< the screen in pixels
};

/// The points where rays through the screen points (pixels, origin top left) meet the mesh;
/// screen points whose ray misses it are left out. An empty result means the stroke missed.
std::vector<std::array<double, 3>> project_screen_stroke(const StrokeCutter& cutter, const Camera& camera,
                                                         const std::vector<std::array<double, 2>>& screen);

}  // namespace graft
