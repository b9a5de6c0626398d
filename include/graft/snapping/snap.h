// SPDX-License-Identifier: GPL-3.0-or-later
// SnapPaste (§3-6): two mesh parts with boundaries, loosely placed so that they overlap, are
// pulled onto each other by Soft-ICP (a rigid-to-elastic transform per point, from the
// correspondences in a geodesic neighbourhood that shrinks over the iterations) and, when
// asked, merged into one mesh: both cut in the middle of their overlap, zipped and re-meshed
// along the seam.
#pragma once

#include <graft/core/progress.h>
#include <graft/core/transform.h>
#include <graft/core/types.h>

#include <CGAL/boost/graph/copy_face_graph.h>

#include <array>
#include <cstddef>
#include <string>
#include <type_traits>
#include <vector>

namespace graft {

struct SnapOptions {
  /// The elasticity k of §5, in [1, 10]. Neighbourhoods shrink over the iterations as
  /// exp(-(u k / d)^2), u the progress from 0 to 1 and d a point's distance to its loop in
  /// units of the region size: with k = 1 points away from the loop keep large neighbourhoods
  /// (the parts move a lot, nearly rigidly); with k = 10 every neighbourhood becomes local
  /// at once (the parts stay where they were put and only the overlap bends).
  double elasticity = 2;
  int iterations = 12;  ///< t_max: Soft-ICP iterations, the parts taking turns to move
  /// Weights of the correspondence distance D (§4): Euclidean distance (in units of the
  /// snapping region's size), angle between normals (in units of pi) and difference of Gaussian
  /// curvature (in units of twice the regions' 90th percentile of |K|). The paper's values.
  std::array<double, 3> weights{0.6, 0.2, 0.2};
  bool merge = true;        ///< cut, zip and re-mesh the overlap into one mesh (§6)
  /// When the parts face each other but overlap by less than two edges (coarse parts), split
  /// the edges within six mean edges of both borders to half the mean edge (the surface
  /// is unchanged; the outputs then have more points there) and try once more. When that
  /// merge is flawed, or joined on what the refined parts share, and the user's parts, put
  /// where the snap put them, share their overlap exactly, they are joined on it instead
  /// (outputs with the user's vertices and faces).
  /// A flawed merge after a pair was refused as thin, or after a region fit that found fewer
  /// than a dozen pairs and did not move B, or any flawed merge of parts under 60000 faces
  /// together, is tried once more the same way; the retry is kept only when it is snapped and
  /// Soft-ICP met its tolerance before the iterations ran out.
  bool refine_thin_overlap = true;
  bool allow_scale = true;  ///< per-point transforms include a scale (§6); false: rigid
  /// false (the paper): A and B take turns to move. true: only B moves, A is the fixed target.
  bool anchor_a = false;
  /// Loops to snap, as indices into boundary_loops(): -1 for both pairs every loop of A with
  /// the loop of B facing it (several pairs snap at once; a loop without a partner stays as it
  /// is). Both >= 0: just that pair.
  int loop_a = -1, loop_b = -1;
  /// Two loops face each other when their mean distance is below this many times the larger
  /// loop's radius (mean distance of its vertices from its centroid).
  double pair_distance = 2.0;
  /// Not enough overlap when the median distance from a loop to the other part exceeds this
  /// many times the loop's radius where the region fit left the parts (the fit itself is
  /// tried on the pairs up to twice as far apart, and undone when it carries a pair's loops
  /// apart: a fit that slides along a surface that does not hold it), or when a snapping region is under two edges wide and the
  /// region fit did not lay B on A (at least 12 pairs, their median distance under a tenth of
  /// an edge), or when a snapping region is under an edge wide (a quarter of an edge when the
  /// fit laid B on A: the parts then share that overlap as they lie and are joined on it).
  double max_gap = 0.5;
  /// Where the other loop's closest points are looked for: within this many loop radii (the
  /// largest loop of the pairs) of the part's own loops, along the mesh's edges. The search
  /// starts at one radius and doubles until the closest points found lie within half of it.
  double search_distance = 4.0;
  /// Points farther than (1 + rigid_distance) R from their loop (R the snapping region's size)
  /// move with one transform per part, computed from all its correspondences (§9): rigid, or
  /// a similarity when allow_scale is on.
  double rigid_distance = 2.0;
  /// false: each point's transform from the correspondences of its whole neighbourhood, listed
  /// vertex by vertex (the paper's way, O(neighbourhood) per point; the benchmark's baseline).
  /// true: from per-patch sums in the GeoTree, at the centre of each GeoTree leaf of the region,
  /// blended over the leaves around each vertex.
  bool aggregate = true;
  int leaf_size = 24;  ///< GeoTree leaf size over the snapping regions
  /// Transforms are computed at the GeoTree leaves' centres: a region of more than
  /// leaf_size * max_samples points gets larger leaves, so that the snap's cost follows the
  /// region's extent rather than its point count (a denser mesh is not snapped more finely).
  int max_samples = 1024;
  /// Stop before t_max when the mean correspondence distance is below this many mean edge
  /// lengths.
  double tolerance = 0.02;
  /// Re-meshing of the seam band: this many rings of faces on each side of the zipped seam
  /// are re-meshed with CGAL's isotropic remeshing (band border kept), 0: none.
  int remesh_rings = 2;
  int remesh_iterations = 3;
  /// Rounds of local smoothing where faces near the overlap cross after the merge (each: three
  /// Laplacian steps on the crossing faces' vertices and two rings around them), until none
  /// cross. 0: report crossings only.
  int unfold_rounds = 6;
  ProgressCallback progress;  ///< stages "regions", "soft-icp", "merge"
};

enum class SnapStatus {
  snapped,             ///< the parts were snapped (and merged when asked)
  not_enough_overlap,  ///< the loops are too far apart or their parts do not overlap: nothing moved
  no_boundary_loop,    ///< a part has no boundary loop (or the given loop index is out of range)
  cancelled,           ///< the progress callback asked to stop: nothing moved
  /// The parts were snapped and merged, and the outputs hold the result, but the merged mesh
  /// breaks the guarantee below: more border loops than the parts' unjoined loops, or one open
  /// where both parts have surface (open_loops),
  /// more pieces than the joined parts make (pieces), or faces that cross
  /// (new_self_intersections). The message gives the counts.
  merge_flawed,
};
/// True for the status whose result is in the outputs but breaks the guarantee (merge_flawed).
inline bool is_flawed(SnapStatus s) noexcept { return s == SnapStatus::merge_flawed; }
const char* to_string(SnapStatus s) noexcept;

/// One pair of facing loops that was snapped.
struct SnapLoopPair {
  int loop_a = -1, loop_b = -1;       ///< indices into boundary_loops() of A and of B
  double region_a = 0, region_b = 0;  ///< R: the snapping regions' sizes (geodesic, from the loop)
  std::size_t region_vertices_a = 0, region_vertices_b = 0;
};

struct SnapResult {
  SnapStatus status = SnapStatus::snapped;
  std::string message;  ///< for a status other than snapped: what and what to do
  int iterations = 0;
  std::vector<SnapLoopPair> pairs;
  /// Euclidean distance of each snapping-region vertex to its correspondence (§4), both ways:
  /// mean and maximum before the first iteration and after the last.
  double mean_before = 0, max_before = 0, mean_after = 0, max_after = 0;
  /// The region fit, before Soft-ICP: median distance of B's snapping-region points to A's
  /// region before and after the rigid registration of the regions (equal when it did not
  /// bring them closer and was not applied). With anchor_a B takes the fit's motion, otherwise
  /// each part goes halfway.
  double fit_before = 0, fit_after = 0;
  std::size_t fit_pairs = 0;  ///< B's points that found a pair on A in the fit
  double moved_a = 0, moved_b = 0;  ///< the largest distance a point of A, of B moved
  /// The transforms that moved each part's points far from the seam (beyond
  /// (1 + rigid_distance) R): rigid, or similarities with allow_scale. Identity for a part
  /// that did not move.
  Transform rigid_a, rigid_b;
  std::size_t zone_vertices_a = 0, zone_vertices_b = 0;  ///< points that got their own transform
  // Merge (with merge = true and status snapped):
  std::size_t seam_loops = 0;              ///< pairs of borders zipped
  std::size_t open_loops = 0;              ///< border loops of the merged mesh
  std::size_t new_self_intersections = 0;  ///< pairs of intersecting faces near the seam, after unfolding
  std::size_t pieces = 0;                  ///< connected pieces of the merged mesh
  std::size_t lost_points = 0;             ///< points of the parts near the overlap farther from the merged mesh than from the other part, by more than a quarter edge
  double lost_distance = 0;                ///< the most any of those points lies farther from the merged mesh than from the other part
  std::size_t shared_triangles = 0;        ///< triangles of B that were triangles of A (parts sharing their overlap exactly), joined as one
  std::size_t welded_points = 0;           ///< cut points of B that coincided with cut points of A and were joined to them
  double added_distance = 0;               ///< the farthest point of the merged mesh near the overlap from both parts
  int unfold_rounds = 0;                   ///< smoothing rounds the merge needed to unfold crossings
  /// A pair of loops that face each other was refused because the parts overlap there by less
  /// than two edges: the status is not_enough_overlap when no pair was left, merge_flawed when
  /// that pair's loops stayed open (see SnapOptions::refine_thin_overlap).
  bool thin_overlap = false;
  std::size_t refined_points = 0;  ///< points added near the borders for a thin overlap (0: none)
  double mean_edge_a = 0, mean_edge_b = 0;  ///< the parts' mean edge lengths
  double ms_regions = 0, ms_correspondence = 0, ms_transforms = 0, ms_merge = 0, ms_total = 0;
};

/// A part's border loops, each a closed chain of vertex indices (in the order of
/// vertices(mesh)) following the border. Loops are ordered by their first vertex.
template <class FaceGraph>
std::vector<std::vector<std::size_t>> boundary_loops(const FaceGraph& mesh);

/// Snaps part `b` onto part `a` and part `a` onto part `b` (Soft-ICP, SnapPaste §3-6).
///
/// The loops snapped are the facing pairs (options.pair_distance), or the pair given. For each
/// pair and part, the snapping region is the part within R of its loop, R the largest geodesic
/// distance from the loop to the points of the part closest to the other part's loop
/// (geodesics: Dijkstra with fast-marching updates, see BoundedDijkstra; the paper used the heat
/// method, about 3x less accurate here and not boundable). Each iteration matches the moving
/// part's region to the other's by the weighted distance D, then moves every point by the
/// similarity (scale from the second moments, translation of the centroids, rotation by SVD)
/// that best maps the matches in its geodesic neighbourhood, a fraction t/t_max of the way
/// (rotation by quaternion interpolation). Points beyond the snapping region blend, over
/// (1 + rigid_distance) R, into one rigid transform per part.
///
/// Requires triangle meshes without non-manifold vertices and finite coordinates
/// (Error(invalid_mesh)), options in range and outputs that are distinct objects, none of them
/// an input (Error(invalid_argument)). Inputs are not modified.
/// With status snapped, `out_a` and `out_b` are the deformed parts (same connectivity, faces
/// and vertices in the input order); with merge, `merged` (when not null) is one mesh. Parts
/// that share their overlap exactly once snapped (B's points on A's to rounding, B's triangles
/// there A's triangles: two parts cut from one mesh) are joined on what they share, with no new
/// face (shared_triangles). Otherwise each point of the overlap is kept on the part it lies
/// deeper in (or, when that leaves flaws, the parts are cut in the middle of their snapping
/// regions), the borders zipped (welded where the two cut lines coincide: welded_points) and
/// the band around the seam re-meshed. It is manifold, consistently oriented, and closed when the parts' other borders
/// are closed (open_loops counts what is left open; if a zipped soup is not a clean manifold,
/// CGAL's soup orientation splits it, which can open it there). Faces that cross, among those the snap
/// made or bent (and between the two parts), are smoothed locally in up to unfold_rounds
/// rounds; new_self_intersections counts the pairs still crossing (0 in the tests; see the
/// README's limits). Status snapped with merge promises: the merged mesh has no more border
/// loops than the parts' loops the other part does not cover, no more pieces than the parts'
/// pieces joined where they lie on each other, no border loop most of whose points lie within
/// two mean edges of both snapped parts (a border left open in the overlap), no point of the
/// parts near the overlap farther from it than from the other part by more than a quarter edge
/// (lost_points: surface cut from both; lost_distance and added_distance say by how much the
/// merged mesh strays from the snapped parts there), and new_self_intersections is 0; a merge that breaks
/// this is merge_flawed, its result left in the outputs with the counts. Other statuses leave
/// the outputs empty.
/// Before Soft-ICP the parts' strips along their loops are registered rigidly (trimmed
/// point-to-plane ICP; fit_before, fit_after, fit_pairs): on two parts of one surface this puts
/// the far part back to rounding.
/// Complexity: O(n) to read and write the parts plus O(Z log Z + t_max (S + leaves * query))
/// for Z points within the rigid distance and S in the snapping regions.
/// Deterministic, with or without TBB.
template <class FaceGraph>
SnapResult snap(const FaceGraph& a, const FaceGraph& b, const SnapOptions& options, FaceGraph& out_a, FaceGraph& out_b,
                FaceGraph* merged = nullptr);

namespace internal {
// The pipeline on graft::SurfaceMesh (compiled into graft::instances).
SnapResult snap_surface_meshes(const SurfaceMesh& a, const SurfaceMesh& b, const SnapOptions& options,
                               SurfaceMesh& out_a, SurfaceMesh& out_b, SurfaceMesh* merged);
// `refined`: a and b are the inputs with edges split near their borders (snap_surface_meshes'
// retry), so their faces there are not the user's: the merge counts their crossings as new.
SnapResult snap_once(const SurfaceMesh& a, const SurfaceMesh& b, const SnapOptions& options, SurfaceMesh& out_a,
                     SurfaceMesh& out_b, SurfaceMesh* merged, bool refined = false);
std::vector<std::vector<std::size_t>> boundary_loops_of(const SurfaceMesh& mesh);
}  // namespace internal

template <class FaceGraph>
std::vector<std::vector<std::size_t>> boundary_loops(const FaceGraph& mesh) {
  if constexpr (std::is_same_v<FaceGraph, SurfaceMesh>) {
    return internal::boundary_loops_of(mesh);
  } else {
    SurfaceMesh m;
    CGAL::copy_face_graph(mesh, m);  // vertices keep their order
    return internal::boundary_loops_of(m);
  }
}

template <class FaceGraph>
SnapResult snap(const FaceGraph& a, const FaceGraph& b, const SnapOptions& options, FaceGraph& out_a, FaceGraph& out_b,
                FaceGraph* merged) {
  if constexpr (std::is_same_v<FaceGraph, SurfaceMesh>) {
    return internal::snap_surface_meshes(a, b, options, out_a, out_b, merged);
  } else {
    SurfaceMesh sa, sb, oa, ob, om;
    CGAL::copy_face_graph(a, sa);
    CGAL::copy_face_graph(b, sb);
    SnapResult r = internal::snap_surface_meshes(sa, sb, options, oa, ob, merged ? &om : nullptr);
    clear(out_a);
    clear(out_b);
    CGAL::copy_face_graph(oa, out_a);
    CGAL::copy_face_graph(ob, out_b);
    if (merged) {
      clear(*merged);
      CGAL::copy_face_graph(om, *merged);
    }
    return r;
  }
}

}  // namespace graft
