// SPDX-License-Identifier: GPL-3.0-or-later
// Writing meshes as OFF, OBJ or PLY (optionally with per-face colours), atomically.
//
// Light: only BGL traversal, so the definitions are here and need no compiled library.
#pragma once

#include <graft/core/color.h>
#include <graft/core/error.h>
#include <graft/core/internal/mesh_arrays.h>
#include <graft/io/atomic_file.h>

#include <CGAL/boost/graph/iterator.h>
#include <CGAL/boost/graph/properties.h>

#include <cctype>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

namespace graft {

/// How write_mesh writes.
struct WriteOptions {
  /// Files the caller read from: write_mesh refuses to write over any of them.
  std::vector<std::filesystem::path> inputs;
  /// Per-face colours in the order of faces(mesh) (PLY only; OFF and OBJ ignore them).
  /// Empty: no colour property is written.
  std::vector<Rgb> face_colors;
  /// PLY: binary little-endian (default; doubles, lossless) or ASCII.
  bool binary = true;
};

namespace internal {

inline void put_le(std::ostream& os, const void* p, std::size_t n) {
  // PLY binary_little_endian; graft targets little-endian machines (x86-64, arm64).
  os.write(static_cast<const char*>(p), static_cast<std::streamsize>(n));
}

}  // namespace internal

/// Writes `mesh` to `path` in the format of its extension: .off, .obj or .ply (any case).
///
/// Coordinates are written so that reading them back gives the same doubles (17 significant
/// digits in text, raw doubles in binary PLY). Vertices are numbered in the order of
/// vertices(mesh), faces in the order of faces(mesh); polygons of any size are written.
/// The file is written through a temporary file and renamed into place: a reader never sees
/// half a file, and on failure an existing file at `path` is left untouched.
///
/// Throws Error(io) for an unknown extension, a path in options.inputs, an unwritable
/// folder or a full disk; Error(invalid_argument) when face_colors is non-empty and its size
/// is not the number of faces, or when the mesh has more than 2^32 - 1 vertices.
/// Complexity: O(V + E + F).
template <class FaceGraph>
void write_mesh(const std::filesystem::path& path, const FaceGraph& mesh, const WriteOptions& options = {}) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".off" && ext != ".obj" && ext != ".ply")
    throw Error(ErrorCategory::io, "'" + path.string() + "': cannot write the format '" + ext + "'",
                "use a file name ending in .off, .obj or .ply");
  if (num_vertices(mesh) >= std::numeric_limits<std::uint32_t>::max())
    throw Error(ErrorCategory::invalid_argument, "'" + path.string() + "': too many vertices to write");
  const auto a = internal::to_arrays(mesh);
  const bool colored = !options.face_colors.empty();
  if (colored && options.face_colors.size() != a.faces.size())
    throw Error(ErrorCategory::invalid_argument,
                "'" + path.string() + "': " + std::to_string(options.face_colors.size()) + " face colours given for " +
                    std::to_string(a.faces.size()) + " faces");

  auto text = [&](std::ostream& os) {
    os << std::setprecision(std::numeric_limits<double>::max_digits10);
    if (ext == ".off") {
      os << "OFF\n" << a.points.size() << ' ' << a.faces.size() << " 0\n";
      for (const auto& p : a.points) os << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
      for (const auto& f : a.faces) {
        os << f.size();
        for (auto v : f) os << ' ' << v;
        os << '\n';
      }
    } else if (ext == ".obj") {
      os << "# written by graft\n";
      for (const auto& p : a.points) os << "v " << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
      for (const auto& f : a.faces) {
        os << 'f';
        for (auto v : f) os << ' ' << v + 1;
        os << '\n';
      }
    }
  };
  auto ply = [&](std::ostream& os) {
    os << "ply\nformat " << (options.binary ? "binary_little_endian" : "ascii") << " 1.0\n"
       << "comment written by graft\n"
       << "element vertex " << a.points.size() << "\n"
       << "property double x\nproperty double y\nproperty double z\n"
       << "element face " << a.faces.size() << "\n"
       << "property list uchar int vertex_indices\n";
    if (colored) os << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    os << "end_header\n";
    if (!options.binary) {
      os << std::setprecision(std::numeric_limits<double>::max_digits10);
      for (const auto& p : a.points) os << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
      for (std::size_t i = 0; i < a.faces.size(); ++i) {
        os << a.faces[i].size();
        for (auto v : a.faces[i]) os << ' ' << v;
        if (colored)
          os << ' ' << int(options.face_colors[i].r) << ' ' << int(options.face_colors[i].g) << ' '
             << int(options.face_colors[i].b);
        os << '\n';
      }
      return;
    }
    for (const auto& p : a.points) internal::put_le(os, p.data(), 3 * sizeof(double));
    for (std::size_t i = 0; i < a.faces.size(); ++i) {
      if (a.faces[i].size() > 255)
        throw Error(ErrorCategory::invalid_argument, "'" + path.string() + "': a face has more than 255 sides");
      const std::uint8_t n = static_cast<std::uint8_t>(a.faces[i].size());
      internal::put_le(os, &n, 1);
      for (auto v : a.faces[i]) {
        const std::int32_t iv = static_cast<std::int32_t>(v);
        internal::put_le(os, &iv, 4);
      }
      if (colored) {
        const std::uint8_t c[3] = {options.face_colors[i].r, options.face_colors[i].g, options.face_colors[i].b};
        internal::put_le(os, c, 3);
      }
    }
  };
  if (ext == ".ply")
    io::write_file_atomically(path, ply, options.inputs, true);
  else
    io::write_file_atomically(path, text, options.inputs, false);
}

}  // namespace graft
