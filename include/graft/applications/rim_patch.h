// SPDX-License-Identifier: GPL-3.0-or-later
// A stage of hole filling and restoration: the holes of a mesh closed with the part of a
// placed model that lies over them, joined at the holes' rims by a strip of new triangles.
// Where the model and the mesh lie on each other (a copy placed on its original, off by
// noise and tessellation) no transition volume can tell them apart; the rims can.
//
// Declarations; the definitions are in src/applications/rim_patch.cpp (graft::instances).
#pragma once

#include <graft/core/types.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace graft {

struct RimPatchOptions {
  /// How far the model may lie from the mesh where both have surface (model units, > 0): a
  /// model point farther than this from the mesh is over a hole.
  double gap = 0;
  /// How far inside the rims the patch's border stays (model units, > 0; at least 2 * gap is
  /// sensible): the strip between the rim and the patch's border is this wide, so that it
  /// runs along the two surfaces instead of across the noise between them.
  double offset = 0;
  /// How far the strip may stray from the model (model units, > 0), measured at its
  /// triangles' centres and edges' midpoints.
  double follow = 0;
};

struct RimPatchResult {
  bool ok = false;
  std::string failure;            ///< when !ok: why (no rim in the box, a rim without a patch, ...)
  std::size_t rims = 0;           ///< the mesh's border loops closed (those inside the box)
  /// How the patch was joined when ok: "curtain" (the strip is the curtain between the rims
  /// and the model's curve on it, see patch_holes()) or "zip" (the optimal zip).
  std::string join;
  std::string curtain_failure;    ///< why the curtain join was not taken ("" when it was)
  std::size_t mesh_faces = 0;     ///< faces of `out` from the mesh (first; rim faces split where the patch meets them)
  std::size_t patch_faces = 0;    ///< faces taken from the model
  std::size_t strip_faces = 0;    ///< new faces between the rims and the patch
  std::size_t new_crossings = 0;  ///< pairs of faces of `out` that cross and did not in the mesh
  double strip_deviation = 0;     ///< the strip's largest distance from the model (see follow)
};

/// Makes the set of faces `keep` of `m` (one flag per face index) a union of disks and
/// annuli with simple borders, adding only faces flagged `allowed`: pieces of allowed faces
/// outside the set that meet neither a border of `m` nor a face that is not allowed (gaps
/// enclosed by the set) are added, then every vertex where the set's faces form two fans or
/// more, all of whose faces are allowed, takes all its faces (repeated while that makes new
/// pinches, at most 20 rounds). Returns false when a pinch is left. O(F) a round.
bool close_face_set(const SurfaceMesh& m, const std::vector<char>& allowed, std::vector<char>& keep);

/// Closes the border loops of `mesh` that lie in `box` grown by a quarter of its size on each
/// side (its holes there, also those of a coarse mesh that poke out of a box drawn tightly; a
/// loop reaching farther out is left) with `model`'s surface over them, in one of two ways (`join`):
///  - "curtain", tried first: round each rim a curtain is stood up, a band of triangles along
///    the rim, up and down the mesh's (smoothed) normal by 2.5 times the model's distance there;
///    CGAL's corefinement cuts the model's faces in `region` and the curtain along the curve
///    where the model passes through it. The patch is the model's surface inside that curve,
///    the strip the curtain between the rim and the curve: mesh, strip and patch share their
///    borders point for point (nothing is zipped), and where the model passes through the rim
///    (noise, another meshing) the strip narrows to that point and the mesh's face along the
///    rim is split there. Where a hole is pinched at a point (its rim passing twice through
///    one place) the mesh's faces round the pinch are taken off first (the patch covers them);
///    a second try also takes off ears (faces with two rim edges); a curtain that crosses
///    itself is stood again with each height below 0.45 of the rim's distance to its own
///    other edges; where the model passes beyond the curtain it is made twice as tall there
///    (three tries). Not taken (`curtain_failure` says why) when it still crosses itself, the
///    model crosses itself near a rim, or the model's curve does not close round a rim.
///  - "zip": the model's faces in `region` (which holds the box) whose corners are all farther
///    than options.gap from the mesh and than options.offset from every rim, in pieces that
///    reach a rim (pieces pinched at a vertex are made whole, small gaps inside filled),
///    zipped to the rims (stitch(), no smoothing).
/// `out` is the mesh's faces in order (`mesh_faces` of them: unchanged, but for the curtain's
/// split rim faces, each replaced in place by the triangles that cover it, and the faces taken
/// off round a pinch or an ear), then the patch's, then the strip's.
///
/// Requires triangle meshes, `model` placed on `mesh`. Guarantees with ok: every such rim is
/// closed, no border edge of the patch or strip is left open, the strip lies within
/// options.follow of the model, `out` is manifold, and no pair of its faces crosses that did
/// not in the mesh (`new_crossings` 0: the mesh's own crossings are not counted; CGAL's exact
/// self-intersection test on every face whose box meets a new one's or the other part's).
/// Otherwise ok is false with `failure` and `out` holds what was made (or is empty).
/// Deterministic. Complexity: O((F_mesh + F_model) log F_mesh) for the distances and the
/// crossing test; per curtain try (at most six), the corefinement of the model's faces in
/// `region` with the curtains (4 triangles per rim edge), plus O(|rim|^2) when a curtain is
/// stood below its clearance (not tried for a rim of more than 4000 edges); O(|rim| *
/// |patch loop|) per zipped pair.
namespace internal {
/// Appends the faces f of `m` with keep(f) to a soup (`points`, `triangles`, and `from`, the
/// face index of each), numbering each vertex once: number[v] is its point, and vertices that
/// already have one (not uint32 max) keep it. `number` has one entry per vertex index.
/// Triangle meshes only (a face's first three corners). O(F).
void append_faces(const SurfaceMesh& m, const std::function<bool(SurfaceMesh::Face_index)>& keep,
                  std::vector<std::uint32_t>& number, std::vector<std::array<double, 3>>& points,
                  std::vector<std::array<std::uint32_t, 3>>& triangles, std::vector<std::size_t>& from);
}  // namespace internal

RimPatchResult patch_holes(const SurfaceMesh& mesh, const SurfaceMesh& model, const std::array<double, 6>& box,
                           const std::array<double, 6>& region, const RimPatchOptions& options, SurfaceMesh& out);

}  // namespace graft
