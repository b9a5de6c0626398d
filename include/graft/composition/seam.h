// SPDX-License-Identifier: GPL-3.0-or-later
// Stages 4-5 of composition, exact: both models are cut on one transition surface and the
// seam is closed with the part of that surface between them (the paper's §4.4-4.5, made
// watertight by construction).
#pragma once

#include <graft/composition/stitch.h>
#include <graft/composition/voxel_grid.h>
#include <graft/core/types.h>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace graft {

/// The side of the transition surface a point is on: the cut's labels (0: A, 1: B) at the
/// voxel centres, interpolated linearly over the six tetrahedra of each cube of voxel centres
/// (Freudenthal's split); the surface is where this value is `transition_level`.
/// Points outside the centres' range take the value of the nearest point inside.
double transition_value(const VoxelGrid& grid, const std::vector<std::uint8_t>& labels, const std::array<double, 3>& p);

/// The level of transition_value() that is the transition surface. Not 1/2, so that the
/// surface's flat parts do not lie on the voxels' sides, where axis-aligned faces of a model
/// often are.
inline constexpr double transition_level = 0.4629;

/// The models joined on the transition surface, as a soup with per-triangle and per-point facts.
struct JoinedModels {
  StitchedMesh mesh;                ///< points, triangles, origin (a, b, seam); no smoothing
  std::vector<std::uint8_t> fixed;  ///< per triangle: 1 for an unchanged constrained face
  std::vector<std::uint8_t> on_cut;  ///< per point: 1 for a point on the transition surface
  std::size_t seam_faces = 0;        ///< triangles of the transition surface in the result
  std::size_t curves_a = 0, curves_b = 0;  ///< loops where the surface cuts A and B
  bool ok = false;
  std::string failure;  ///< when !ok: why (e.g. a model crosses itself where it is cut)
  bool input_crosses = false;  ///< when !ok: because a model crosses itself where the surface cuts it
};

/// Joins A and B exactly on the transition surface of `labels`: the level set
/// transition_value() == transition_level, a closed 2-manifold polyhedron (marching tetrahedra
/// over the voxel centres) that may end only on the grid's outer cubes. Both models are cut
/// along it with CGAL's corefinement; A keeps what is on its side, B what is on its side, and
/// the pieces of the surface that lie inside exactly one of the two solids close the seam
/// (for closed models the result is the boundary of (A on A's side) union (B on B's side), so
/// it is closed, and no two of its faces cross unless they crossed in A or B already).
///
/// Requires: the grid covers both models with at least half a voxel to spare (compose()'s
/// default grid); `fixed_a`/`fixed_b` one flag per face (constrained faces), lying in voxels
/// whose 26 neighbours share their label (so the surface cannot touch them).
/// Failure (ok false, `failure` says why; nothing thrown): a model that crosses itself where
/// the surface cuts it (CGAL's corefinement cannot cut it). Complexity: O(voxels) for the
/// inside/outside floods (skipped when `outside`, mark_outside's flags of both models as
/// MinCutResult::outside holds them, is given) and the surface, plus the corefinement of the faces near the surface
/// (O((n + k) log n) for n faces there and k crossings). Deterministic.
JoinedModels join_on_transition_surface(const SurfaceMesh& a, const SurfaceMesh& b, const VoxelRaster& raster,
                                        const std::vector<std::uint8_t>& labels, const std::vector<char>& fixed_a,
                                        const std::vector<char>& fixed_b,
                                        const std::vector<std::uint8_t>* outside = nullptr);

/// Whether a point lies farther than a voxel of `raster` from both A and B. A point whose
/// voxel and its 26 neighbours all hold a surface is within a voxel (no test); the others are
/// measured exactly, on AABB trees of A and B built at the first such point. The meshes and the
/// raster must outlive it.
class FarFromModels {
 public:
  FarFromModels(const VoxelRaster& raster, const SurfaceMesh& a, const SurfaceMesh& b);
  ~FarFromModels();
  FarFromModels(const FarFromModels&) = delete;
  FarFromModels& operator=(const FarFromModels&) = delete;
  bool operator()(const Point_3& p) const;
  /// Only the voxel test: false when `p` is certainly within a voxel of a model.
  bool may_be_far(const Point_3& p) const;

 private:
  struct Trees;
  const VoxelRaster& raster_;
  const SurfaceMesh &a_, &b_;
  mutable std::unique_ptr<Trees> trees_;
};

/// The vertices of `m`'s seam faces (origin seam, or faces past the end of `origin`) farther
/// than a voxel of `raster` from both A and B (FarFromModels): where a seam closes a part that
/// only one model has (a cap) instead of joining the two. O(seam vertices) plus, when some lie
/// away from the voxels holding a surface, AABB trees of A and B.
std::size_t far_seam_points(const SurfaceMesh& m, const std::vector<FaceOrigin>& origin, const VoxelRaster& raster,
                            const SurfaceMesh& a, const SurfaceMesh& b);
/// The same with a FarFromModels already made (its trees, once built, serve both).
std::size_t far_seam_points(const SurfaceMesh& m, const std::vector<FaceOrigin>& origin, const FarFromModels& far);

}  // namespace graft
