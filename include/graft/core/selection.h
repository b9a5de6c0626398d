// SPDX-License-Identifier: GPL-3.0-or-later
// Face selections: the "keep this part" constraints of composition and the parts of alignment.
//
// A selection is described once (a box, a sphere, a list of faces, a segment) and resolved
// against a mesh in the mesh's own coordinates, giving face indices. Indices do not change
// when the mesh is moved (transformed_copy keeps faces in order), so a selection is made
// once and reused for any placement of the model.
//
// Declarations only; definitions in selection_impl.h (compiled for graft::SurfaceMesh in
// graft::instances).
#pragma once

#include <graft/core/error.h>
#include <graft/core/config.h>
#include <graft/core/types.h>
#include <graft/core/internal/parse_numbers.h>
#include <graft/core/progress.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace graft {

/// Faces that meet the closed axis-aligned box [min, max].
struct BoxSelection {
  std::array<double, 3> min{}, max{};
};
/// Faces that meet the closed ball of `radius` around `centre`.
struct SphereSelection {
  std::array<double, 3> centre{};
  double radius = 0;
};
/// Faces by index in the order of faces(mesh) (the order of the file they were read from).
struct FaceListSelection {
  std::vector<std::size_t> faces;
  std::string source;  ///< where the list came from, for messages (a file name, or empty)
};
/// The segment of CGAL's shape-diameter-function segmentation that holds the face closest
/// to `point`: a part of the shape such as a leg, an ear or the head.
struct SegmentSelection {
  std::array<double, 3> point{};
};

/// Any of the selections.
using Selection = std::variant<BoxSelection, SphereSelection, FaceListSelection, SegmentSelection>;

/// Options of select_faces.
struct SelectionOptions {
  /// SDF segmentation (SegmentSelection only); CGAL's defaults, which segment the CGAL
  /// sample animals into their limbs, head and body.
  std::size_t segmentation_clusters = 5;  ///< number of SDF levels (CGAL: 2..15 is sensible)
  double segmentation_smoothing = 0.26;   ///< lambda of the graph-cut smoothing, in [0, 1]
  /// Reports the "sdf" and "segmentation" stages; returning false cancels (Error cancelled).
  ProgressCallback progress;
};

/// Resolves `selection` on `mesh`: the indices (in the order of faces(mesh)) of the selected
/// faces, sorted and without repeats.
///
/// Requires a triangle mesh for SegmentSelection (any FaceGraph otherwise; a polygon is
/// tested as the fan of triangles from its first corner). `what` names the mesh in messages.
/// Throws Error(empty_selection) when nothing is selected (saying where the mesh is, so the
/// user can fix the box or sphere); Error(invalid_argument) for a face index out of range, a
/// negative radius or an inverted box; Error(invalid_mesh) when the segment selection gets a
/// mesh that is not made of triangles; Error(cancelled) when the callback cancels.
/// Complexity: O(F) for boxes, spheres and lists; the SDF segmentation is O(F log F) with a
/// large constant (about a second per 20k faces).
template <class FaceGraph>
std::vector<std::size_t> select_faces(const FaceGraph& mesh, const Selection& selection,
                                      const SelectionOptions& options = {}, std::string_view what = "the mesh");

/// The selection in the command-line syntax (for messages and JSON): box:..., sphere:...,
/// faces:FILE (or faces:N indices), segment:x,y,z.
inline std::string to_string(const Selection& s) {
  std::ostringstream os;
  os.precision(10);
  auto list = [&](const double* v, int n) {
    for (int i = 0; i < n; ++i) os << (i ? "," : "") << v[i];
  };
  if (auto* b = std::get_if<BoxSelection>(&s)) {
    const double v[6] = {b->min[0], b->min[1], b->min[2], b->max[0], b->max[1], b->max[2]};
    os << "box:";
    list(v, 6);
  } else if (auto* sp = std::get_if<SphereSelection>(&s)) {
    const double v[4] = {sp->centre[0], sp->centre[1], sp->centre[2], sp->radius};
    os << "sphere:";
    list(v, 4);
  } else if (auto* fl = std::get_if<FaceListSelection>(&s)) {
    if (!fl->source.empty())
      os << "faces:" << fl->source;
    else
      os << "faces:(" << fl->faces.size() << " indices)";
  } else if (auto* sg = std::get_if<SegmentSelection>(&s)) {
    os << "segment:";
    list(sg->point.data(), 3);
  }
  return os.str();
}

/// Reads whitespace-separated non-negative face indices from a file.
/// Throws Error(io) for a missing or unreadable file and Error(invalid_argument) for a token
/// that is not a non-negative integer (naming the file and the token).
inline FaceListSelection read_face_list(const std::string& file) {
  std::ifstream is(file);
  if (!is) throw Error(ErrorCategory::io, "face list '" + file + "': cannot open the file", "check the path");
  FaceListSelection fl;
  fl.source = file;
  std::string tok;
  while (is >> tok) {
    std::size_t pos = 0;
    unsigned long long v = 0;
    bool ok = !tok.empty() && std::all_of(tok.begin(), tok.end(), [](char c) { return c >= '0' && c <= '9'; });
    if (ok) {
      try {
        v = std::stoull(tok, &pos);
      } catch (...) {
        ok = false;
      }
    }
    if (!ok)
      throw Error(ErrorCategory::invalid_argument, "face list '" + file + "': '" + tok + "' is not a face index",
                  "the file must hold whitespace-separated non-negative integers");
    fl.faces.push_back(static_cast<std::size_t>(v));
  }
  if (is.bad()) throw Error(ErrorCategory::io, "face list '" + file + "': reading failed");
  return fl;
}

/// Parses the command-line selection syntax: box:x0,y0,z0,x1,y1,z1 | sphere:x,y,z,r |
/// faces:FILE | segment:x,y,z. The face list file is read now.
/// Throws Error(invalid_argument) (or io for the face-list file) saying what was wrong and
/// showing the syntax.
inline Selection parse_selection(std::string_view text) {
  static const char* syntax = "use box:x0,y0,z0,x1,y1,z1  sphere:x,y,z,r  faces:FILE  segment:x,y,z";
  const std::string_view t = internal::trim(text);
  const std::size_t colon = t.find(':');
  if (colon == std::string_view::npos)
    throw Error(ErrorCategory::invalid_argument, "selection '" + internal::shown(t) + "': missing ':'", syntax);
  const std::string_view kind = t.substr(0, colon), args = t.substr(colon + 1);
  if (kind == "box") {
    const auto v = internal::parse_numbers(args, t, {6}, "box:x0,y0,z0,x1,y1,z1");
    BoxSelection b;
    for (int i = 0; i < 3; ++i) {
      if (v[i] > v[i + 3])
        throw Error(ErrorCategory::invalid_argument,
                    "selection '" + internal::shown(t) + "': the box is inverted (its " + std::string(1, "xyz"[i]) +
                        " range runs from " + std::to_string(v[i]) + " down to " + std::to_string(v[i + 3]) + ")",
                    "give the smaller corner first: box:x0,y0,z0,x1,y1,z1 with x0 <= x1, y0 <= y1, z0 <= z1");
      b.min[i] = v[i];
      b.max[i] = v[i + 3];
    }
    return b;
  }
  if (kind == "sphere") {
    const auto v = internal::parse_numbers(args, t, {4}, "sphere:x,y,z,r");
    if (!(v[3] > 0))
      throw Error(ErrorCategory::invalid_argument, "selection '" + internal::shown(t) + "': the radius must be positive");
    return SphereSelection{{v[0], v[1], v[2]}, v[3]};
  }
  if (kind == "faces") {
    const std::string file(internal::trim(args));
    if (file.empty())
      throw Error(ErrorCategory::invalid_argument, "selection '" + internal::shown(t) + "': no file name", syntax);
    return read_face_list(file);
  }
  if (kind == "segment") {
    const auto v = internal::parse_numbers(args, t, {3}, "segment:x,y,z");
    return SegmentSelection{{v[0], v[1], v[2]}};
  }
  throw Error(ErrorCategory::invalid_argument,
              "selection '" + internal::shown(t) + "': unknown kind '" + internal::shown(kind, 20) + "'", syntax);
}

#if GRAFT_EXTERN_TEMPLATES
extern template std::vector<std::size_t> select_faces<SurfaceMesh>(const SurfaceMesh&, const Selection&,
                                                                   const SelectionOptions&, std::string_view);
#endif

}  // namespace graft
