// SPDX-License-Identifier: GPL-3.0-or-later
// Fuzz target: read_mesh_from_memory in one format (GRAFT_FUZZ_FORMAT). Any input either reads
// into a mesh that keeps read_mesh's guarantees or is refused with graft::Error; anything else
// (a crash, a sanitizer report, another exception, a hang, an allocation far beyond the input)
// is a finding.
#include <graft/core/error.h>
#include <graft/core/types.h>
#include <graft/io/read_mesh.h>

#include <CGAL/boost/graph/helpers.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  graft::SurfaceMesh mesh;
  try {
    graft::read_mesh_from_memory(bytes, GRAFT_FUZZ_FORMAT, mesh);
  } catch (const graft::Error&) {
    return 0;  // refused, with a message: what bad input should get
  }
  // Read: the guarantees of read_mesh (default options).
  bool whole = mesh.number_of_faces() > 0 && CGAL::is_valid_polygon_mesh(mesh) && CGAL::is_triangle_mesh(mesh);
  for (auto v : mesh.vertices())
    for (int k = 0; k < 3; ++k)
      if (!(std::abs(mesh.point(v)[k]) <= graft::kLargestCoordinate)) whole = false;
  if (!whole) {
    std::fprintf(stderr, "read_mesh accepted a %s file but the mesh breaks its guarantees\n", GRAFT_FUZZ_FORMAT);
    std::abort();
  }
  return 0;
}
