// SPDX-License-Identifier: GPL-3.0-or-later
// Reads a mesh with the installed graft, prints its border loops, and fails on a bad file.
#include <graft/core/mesh_report.h>
#include <graft/io/read_mesh.h>

#include <iostream>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  graft::SurfaceMesh mesh;
  graft::read_mesh(argv[1], mesh);
  const graft::MeshReport r = graft::inspect_mesh(mesh);
  std::cout << "faces " << r.faces << " border_loops " << r.border_loops << "\n";
  try {
    graft::read_mesh("does-not-exist.off", mesh);
    return 3;
  } catch (const graft::Error& e) {
    if (e.category() != graft::ErrorCategory::io) return 4;
  }
  return r.faces > 0 ? 0 : 5;
}
