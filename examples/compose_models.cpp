// SPDX-License-Identifier: GPL-3.0-or-later
// Example: minimal-cut composition of two sample meshes, a cow's head on a bull's body.
//
//   compose_models COW.off BULL.off OUT_DIR [RESOLUTION]
//
// Keeps the cow's head (x > 0.3) and the bull's hind part (x > 0 before turning it to face the
// same way as the cow), lets the minimal cut find where to join them, and writes
// OUT_DIR/composed.ply (faces coloured by origin: grey cow, orange bull, blue seam),
// OUT_DIR/transition_surface.off and OUT_DIR/composed.png.
#include <graft/composition/compose.h>
#include <graft/core/mesh_report.h>
#include <graft/core/selection.h>
#include <graft/core/transform_mesh.h>
#include <graft/io/read_mesh.h>
#include <graft/io/write_mesh.h>
#include <graft/render/render.h>
#include <graft/render/render_mesh.h>

#include <filesystem>
#include <iostream>
#include <string>

int main(int argc, char** argv) {
  if (argc < 4 || argc > 5) {
    std::cerr << "usage: compose_models COW.off BULL.off OUT_DIR [RESOLUTION]\n";
    return 1;
  }
  try {
    const std::filesystem::path cow_path = argv[1], bull_path = argv[2], out = argv[3];
    std::filesystem::create_directories(out);
    graft::SurfaceMesh cow, bull;
    graft::read_mesh(cow_path, cow);
    graft::read_mesh(bull_path, bull);
    // Constraints are taken in each model's own coordinates, before it is moved.
    const auto head = graft::select_faces(cow, graft::parse_selection("box:0.3,-1,-1,1,1,1"));
    const auto body = graft::select_faces(bull, graft::parse_selection("box:0,-1,-1,1,1,1"));
    graft::transform_mesh(bull, graft::parse_transform("mirror:1,0,0"));

    graft::ComposeOptions options;
    options.resolution = argc == 5 ? static_cast<std::uint32_t>(std::stoul(argv[4])) : 64;
    options.keep_surface = true;
    graft::SurfaceMesh composed;
    const graft::ComposeResult r = graft::compose(cow, head, bull, body, options, composed);
    if (r.status != graft::ComposeStatus::composed) {
      std::cerr << "compose_models: " << graft::to_string(r.status) << ": " << r.message << "\n";
      return 2;
    }
    const graft::MeshReport report = graft::inspect_mesh(composed);
    std::cout << "grid " << r.grid.dims[0] << "x" << r.grid.dims[1] << "x" << r.grid.dims[2] << ", " << r.voxel_kinds[2]
              << " intersection voxels, cut cost " << r.cut_cost << "; " << report.faces << " faces, "
              << (report.closed ? "closed" : "open") << ", " << report.components << " component(s), " << r.ms_total
              << " ms\n";

    std::vector<graft::Rgb> colors;
    for (auto o : r.face_origin)
      colors.push_back(o == graft::FaceOrigin::a   ? graft::Rgb{200, 200, 205}
                       : o == graft::FaceOrigin::b ? graft::Rgb{235, 120, 40}
                                                   : graft::Rgb{60, 130, 220});
    graft::WriteOptions wo;
    wo.inputs = {cow_path, bull_path};
    graft::write_mesh(out / "transition_surface.off", r.transition_surface, wo);
    wo.face_colors = colors;
    graft::write_mesh(out / "composed.ply", composed, wo);
    graft::render::RenderOptions ro;
    ro.view = graft::render::View::front;
    ro.size = 800;
    graft::render::render_png({graft::render::to_render_mesh(composed, colors)}, ro, out / "composed.png",
                              {cow_path, bull_path});
    std::cout << "wrote " << (out / "composed.ply").string() << ", " << (out / "transition_surface.off").string()
              << " and " << (out / "composed.png").string() << "\n";
  } catch (const graft::Error& e) {
    std::cerr << "compose_models: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
