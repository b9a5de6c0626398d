// SPDX-License-Identifier: GPL-3.0-or-later
// The README's library example, as a program: quickstart CAMEL.off OUT_DIR
#include <graft/core/mesh_report.h>
#include <graft/core/selection.h>
#include <graft/core/transform_mesh.h>
#include <graft/io/read_mesh.h>
#include <graft/io/write_mesh.h>

#include <filesystem>
#include <iostream>

int main(int argc, char** argv) try {
  if (argc != 3) {
    std::cerr << "usage: quickstart CAMEL.off OUT_DIR\n";
    return 1;
  }
  const std::filesystem::path out = argv[2];
  graft::SurfaceMesh camel;
  graft::read_mesh(argv[1], camel);                                  // throws graft::Error on a bad file
  graft::MeshRequirements needs;                                     // triangles, finite, manifold ...
  needs.closed = true;                                               // ... and closed
  graft::require(graft::inspect_mesh(camel), needs, "'camel.off'");  // or a message saying what to do
  auto head = graft::select_faces(camel, graft::parse_selection("segment:0,0.39,0.5"));
  auto moved = graft::transformed_copy(camel, graft::parse_transform("rotate:0,1,0,90;translate:1,0,0"));
  // `head` still names the same faces of `moved`: selections are in the model's own coordinates.
  graft::write_mesh(out / "moved.ply", moved);
  std::cout << head.size() << " head faces; wrote " << (out / "moved.ply").string() << "\n";
  return 0;
} catch (const graft::Error& e) {
  std::cerr << "quickstart: " << e.what() << "\n";
  return 1;
}
