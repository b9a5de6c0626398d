// SPDX-License-Identifier: GPL-3.0-or-later
// Input validation: what a mesh is (triangles? closed? manifold? how many pieces?), and the
// one place where entry points reject what they cannot handle.
//
// Declarations only. The definitions are in mesh_report_impl.h; graft::instances compiles
// them for graft::SurfaceMesh, so users of that type include this header only. For another
// FaceGraph (e.g. CGAL::Polyhedron_3) include mesh_report_impl.h.
#pragma once

#include <graft/core/error.h>
#include <graft/core/config.h>
#include <graft/core/types.h>

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace graft {

/// What inspect_mesh found. Counts are exact; geometry is in the mesh's own coordinates.
struct MeshReport {
  std::size_t vertices = 0;           ///< vertices that belong to at least one face
  std::size_t isolated_vertices = 0;  ///< vertices with no face
  std::size_t edges = 0;
  std::size_t faces = 0;
  bool triangle_mesh = false;  ///< every face has three sides
  bool closed = false;         ///< no border edge (and at least one face)
  std::size_t border_edges = 0;
  std::size_t border_loops =
      0;  ///< closed chains of border halfedges (holes; rims meeting at a pinched vertex may form one chain)
  std::size_t components = 0;             ///< connected components of faces (sharing edges)
  std::size_t non_manifold_vertices = 0;  ///< pinched vertices (several fans of faces)
  std::size_t degenerate_faces = 0;       ///< faces of zero area (collinear or repeated points); triangle meshes only
  std::size_t non_finite_points = 0;      ///< vertices with a NaN or infinite coordinate
  long euler_characteristic = 0;          ///< V - E + F
  std::optional<long> genus;              ///< when closed and manifold: (2C - chi) / 2, summed over components
  std::array<double, 3> bbox_min{0, 0, 0}, bbox_max{0, 0, 0};
  double bbox_diagonal = 0;
  double area = 0;                                ///< sum of face areas (triangle meshes)
  std::optional<double> volume;                   ///< enclosed volume when closed (signed: < 0 if inside out)
  std::optional<std::size_t> self_intersections;  ///< pairs of intersecting faces, when asked for

  /// Manifold: no pinched vertex (a halfedge graph has no non-manifold edge by construction).
  bool manifold() const { return non_manifold_vertices == 0; }
};

/// What to check beyond the cheap counts.
struct InspectOptions {
  /// Count pairs of self-intersecting faces (PMP::self_intersections, parallel with TBB when
  /// available). O(n log n) typically, but may take seconds on large meshes.
  bool self_intersections = false;
  /// Connected components (and so the genus), degenerate faces, area and volume. false:
  /// only what operations require of their inputs (counts, Euler characteristic, bounding
  /// box, finiteness, triangles, borders, manifoldness; self-intersections when asked), in
  /// about a third of the time; those fields stay 0 (genus and volume empty).
  bool measures = true;
};

/// Inspects `mesh`. Never modifies it, never throws for a mesh that is merely broken (that
/// is what the report is for); throws std::bad_alloc only.
///
/// Requires: a model of CGAL's FaceListGraph with a vertex point map (Epick points).
/// Complexity: O(V + E + F), plus the self-intersection test when asked for.
template <class FaceGraph>
MeshReport inspect_mesh(const FaceGraph& mesh, const InspectOptions& options = {});

/// What an entry point needs of its input. Each flag that is set is checked by require().
struct MeshRequirements {
  bool non_empty = true;
  bool finite = true;
  bool triangle_mesh = true;
  bool manifold = true;
  bool closed = false;
  bool no_degenerate_faces = false;
  bool single_component = false;
};

/// Throws Error(invalid_mesh) when `report` breaks one of `needs`, with a message that names
/// `what` (say "mesh A 'camel.off'"), says what is wrong and what to do about it.
/// Checks in the order of the struct's fields; reports the first failure.
inline void require(const MeshReport& report, const MeshRequirements& needs, std::string_view what) {
  const std::string name(what);
  auto fail = [&](const std::string& problem, const std::string& hint) {
    throw Error(ErrorCategory::invalid_mesh, name + " " + problem, hint);
  };
  if (needs.non_empty && report.faces == 0) fail("has no faces", "give a surface mesh with at least one face");
  if (needs.finite && report.non_finite_points > 0)
    fail("has " + std::to_string(report.non_finite_points) + " vertices with NaN or infinite coordinates",
         "repair or remove those vertices");
  if (needs.triangle_mesh && !report.triangle_mesh)
    fail("has faces that are not triangles",
         "triangulate it first (graft::read_mesh does; or CGAL::Polygon_mesh_processing::triangulate_faces)");
  if (needs.manifold && !report.manifold())
    fail("has " + std::to_string(report.non_manifold_vertices) + " non-manifold vertices",
         "split them first (CGAL::Polygon_mesh_processing::duplicate_non_manifold_vertices)");
  if (needs.closed && !report.closed)
    fail("is not closed: it has " + std::to_string(report.border_loops) + " border loop" +
             (report.border_loops == 1 ? "" : "s"),
         "fill its holes first (CGAL::Polygon_mesh_processing::triangulate_refine_and_fair_hole)");
  if (needs.no_degenerate_faces && report.degenerate_faces > 0)
    fail("has " + std::to_string(report.degenerate_faces) + " degenerate faces",
         "remove them first (CGAL::Polygon_mesh_processing::remove_degenerate_faces)");
  if (needs.single_component && report.components != 1)
    fail("has " + std::to_string(report.components) + " connected components, not one",
         "keep one (CGAL::Polygon_mesh_processing::keep_largest_connected_components)");
}

/// The inspection `needs` asks for: the measures (InspectOptions::measures) only when it
/// checks degenerate faces or components, so that checking an input costs about a third of a
/// full inspect_mesh otherwise.
inline InspectOptions inspection_for(const MeshRequirements& needs) {
  InspectOptions o;
  o.measures = needs.no_degenerate_faces || needs.single_component;
  return o;
}

/// require(inspect_mesh(mesh, inspection_for(needs)), needs, what).
template <class FaceGraph>
void require_mesh(const FaceGraph& mesh, const MeshRequirements& needs, std::string_view what) {
  require(inspect_mesh(mesh, inspection_for(needs)), needs, what);
}

#if GRAFT_EXTERN_TEMPLATES
extern template MeshReport inspect_mesh<SurfaceMesh>(const SurfaceMesh&, const InspectOptions&);
#endif

}  // namespace graft
