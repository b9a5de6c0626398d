// SPDX-License-Identifier: GPL-3.0-or-later
// Reading OFF, OBJ, PLY and STL files into any CGAL FaceGraph, with clear errors.
//
// Declarations only; definitions in read_mesh_impl.h (compiled for graft::SurfaceMesh in
// graft::instances; include the _impl header for another mesh type).
#pragma once

#include <graft/core/color.h>
#include <graft/core/error.h>
#include <graft/core/config.h>
#include <graft/core/types.h>

#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

namespace graft {

/// The largest coordinate magnitude read_mesh() accepts (Error(invalid_mesh) beyond it): the
/// lengths, areas, volumes and distances every pipeline measures, and the tolerances derived
/// from them, stay finite and meaningful. (Until 2026-12-25 it was 1e150: a cube of size 1e100
/// read, and align then crashed on it; found by the bad-input catalogue.)
inline constexpr double kLargestCoordinate = 1e18;

/// How read_mesh turns a file's polygons into a mesh.
struct ReadOptions {
  /// Merge exactly coincident points where the file's surface is open there (both on a border
  /// of the file's own polygons: an STL's separate triangles, a seam; points the file already
  /// joins its surface round are kept apart), drop polygons with fewer than three distinct corners
  /// and repeated polygons, drop unused points. Off: a file that is not already a clean
  /// polygon mesh is an error.
  bool repair = true;
  /// Orient the polygons consistently (CGAL's orient_polygon_soup), splitting vertices and
  /// edges where the surface is not manifold, so that the result is a manifold mesh; then turn
  /// every closed component that faces inward (negative volume) to face outward.
  bool orient = true;
  /// Split polygons with more than three sides into triangles (CGAL's triangulate_faces).
  bool triangulate = true;
};

/// What read_mesh did to the file's contents on the way in.
struct ReadReport {
  std::string format;                     ///< "off", "obj", "ply" or "stl"
  std::size_t file_points = 0;            ///< points in the file
  std::size_t file_polygons = 0;          ///< polygons in the file
  std::size_t merged_points = 0;          ///< exact duplicates on the file's borders merged into one
  std::size_t removed_polygons = 0;       ///< degenerate (< 3 distinct corners) or repeated
  std::size_t removed_points = 0;         ///< points used by no polygon
  std::size_t split_points = 0;           ///< points duplicated to make the surface manifold
  std::size_t reversed_polygons = 0;      ///< polygons turned to agree with their neighbours or to face outward
  std::size_t triangulated_polygons = 0;  ///< polygons with more than three sides, split
  /// Per-face colours in the order of faces(mesh), when the file has them (PLY face
  /// red/green/blue properties, OFF per-face colours); empty otherwise.
  std::vector<Rgb> face_colors;
};

/// Reads a surface mesh from `path` into `mesh` (cleared first), choosing the format by the
/// extension (.off, .obj, .ply, .stl; any case). Binary and ASCII PLY and STL are both read.
/// Triangle files keep the order of their faces, less removed ones; the triangles of a
/// split polygon may be placed anywhere. Colours (ReadReport::face_colors) follow faces.
///
/// Guarantees: on success `mesh` is a valid halfedge mesh with at least one face and only
/// finite coordinates; with the default options it is a manifold triangle mesh, consistently
/// oriented within each component, closed components facing outward.
///
/// Throws graft::Error naming the file and the problem: category io when the file is
/// missing, unreadable, has an unknown extension or cannot be parsed (truncated, garbage);
/// invalid_mesh when it parses but holds no faces, an index out of range, a NaN or infinite
/// coordinate, or (with repairs off) polygons that do not form a mesh. `mesh` is then left
/// empty. The file is never modified.
///
/// Requires: FaceGraph a model of CGAL's MutableFaceGraph and FaceListGraph whose points
/// are constructible from three doubles. Complexity: O(n log n) in the file size.
template <class FaceGraph>
ReadReport read_mesh(const std::filesystem::path& path, FaceGraph& mesh, const ReadOptions& options = {});

/// Reads a mesh in `format` ("off", "obj", "ply" or "stl"; any case, a leading dot allowed)
/// from `in`, as read_mesh(path, ...) reads a file of that extension: the same checks, repairs,
/// guarantees and errors, the messages calling the source `name`. `in` must be seekable (the
/// readers look at some parts twice) and is read from its start to its end.
template <class FaceGraph>
ReadReport read_mesh(std::istream& in, const std::string& format, FaceGraph& mesh, const ReadOptions& options = {},
                     const std::string& name = "the input");

/// Reads a mesh from `bytes` (a whole file's contents, e.g. received over a network or
/// embedded) as read_mesh(std::istream&, ...) does, through a stream over them (the OFF text
/// reader copies them once).
template <class FaceGraph>
ReadReport read_mesh_from_memory(std::string_view bytes, const std::string& format, FaceGraph& mesh,
                                 const ReadOptions& options = {}, const std::string& name = "the input");

#if GRAFT_EXTERN_TEMPLATES
extern template ReadReport read_mesh<SurfaceMesh>(const std::filesystem::path&, SurfaceMesh&, const ReadOptions&);
extern template ReadReport read_mesh<SurfaceMesh>(std::istream&, const std::string&, SurfaceMesh&, const ReadOptions&,
                                                  const std::string&);
extern template ReadReport read_mesh_from_memory<SurfaceMesh>(std::string_view, const std::string&, SurfaceMesh&,
                                                              const ReadOptions&, const std::string&);
#endif

}  // namespace graft
