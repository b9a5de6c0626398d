// SPDX-License-Identifier: GPL-3.0-or-later
// Example: pick a part of a model (the SDF segment nearest to a point, or a box), show it.
//
//   select_part MESH OUT_DIR [SELECTION]
//
// Reads MESH, prints its validation report, resolves SELECTION (default: the segment at the
// point of the mesh farthest along +Z, e.g. the camel's head), writes OUT_DIR/selection.ply with
// the part coloured and OUT_DIR/selection.png, a picture of it.
#include <graft/core/mesh_report.h>
#include <graft/core/selection.h>
#include <graft/io/read_mesh.h>
#include <graft/io/write_mesh.h>
#include <graft/render/render.h>
#include <graft/render/render_mesh.h>

#include <filesystem>
#include <iostream>

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4) {
    std::cerr << "usage: select_part MESH OUT_DIR [SELECTION]\n";
    return 1;
  }
  try {
    const std::filesystem::path in = argv[1], out = argv[2];
    std::filesystem::create_directories(out);
    graft::SurfaceMesh mesh;
    graft::read_mesh(in, mesh);
    const graft::MeshReport report = graft::inspect_mesh(mesh);
    graft::require(report, {}, "'" + in.string() + "'");
    std::cout << in.filename().string() << ": " << report.faces << " faces, "
              << (report.closed ? "closed" : std::to_string(report.border_loops) + " border loops") << ", "
              << report.components << " component(s)\n";

    graft::Selection selection;
    if (argc == 4) {
      selection = graft::parse_selection(argv[3]);
    } else {
      graft::Point_3 tip = mesh.point(*mesh.vertices().begin());
      for (auto v : mesh.vertices())
        if (mesh.point(v).z() > tip.z()) tip = mesh.point(v);
      selection = graft::SegmentSelection{{tip.x(), tip.y(), tip.z()}};
    }
    const auto faces = graft::select_faces(mesh, selection, {}, in.filename().string());
    std::cout << graft::to_string(selection) << ": " << faces.size() << " faces\n";

    std::vector<graft::Rgb> colors(mesh.number_of_faces(), graft::Rgb{200, 200, 205});
    for (std::size_t f : faces) colors[f] = graft::Rgb{235, 120, 40};
    graft::WriteOptions wo;
    wo.inputs = {in};
    wo.face_colors = colors;
    graft::write_mesh(out / "selection.ply", mesh, wo);
    graft::render::RenderOptions ro;
    ro.view = graft::render::View::side;
    ro.size = 640;
    graft::render::render_png({graft::render::to_render_mesh(mesh, colors)}, ro, out / "selection.png", {in});
    std::cout << "wrote " << (out / "selection.ply").string() << " and " << (out / "selection.png").string() << "\n";
  } catch (const graft::Error& e) {
    std::cerr << "select_part: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
