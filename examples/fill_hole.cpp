// SPDX-License-Identifier: GPL-3.0-or-later
// Hole filling from a model database (the composition paper's §5.2): a hole is cut into the
// cow's back, a database is made of other sample meshes and a re-meshed, perturbed copy of
// the cow, and fill_hole() finds the copy, places it and zips its surface over the hole to the
// hole's rim (or composes the missing patch in when that is not clean).
//
// usage: fill_hole DATA_DIR OUT_DIR   (DATA_DIR: CGAL's sample meshes, as extracted by the build)
// writes OUT_DIR/with_hole.off, filled.ply (faces coloured by origin), hole.png and filled.png.
#include "support/database_scenes.h"

#include <graft/applications/repair.h>
#include <graft/core/mesh_report.h>
#include <graft/io/write_mesh.h>
#include <graft/render/render.h>
#include <graft/render/render_mesh.h>

#include <filesystem>
#include <iostream>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: fill_hole DATA_DIR OUT_DIR\n";
    return 1;
  }
  const std::filesystem::path out = argv[2];
  try {
    std::filesystem::create_directories(out);
    graft::SurfaceMesh cow;
    graft::read_mesh(std::filesystem::path(argv[1]) / "cow.off", cow);
    const double diag = graft::scenes::diagonal(graft::scenes::box_of(cow));
    // A box on the cow's back (x runs along the body, y up); the faces in its middle go.
    const std::array<double, 6> box = graft::scenes::box_near(cow, {-0.1, 0.4, 0.0}, 0.08 * diag);
    const graft::SurfaceMesh input = graft::scenes::with_hole(cow, box, 0.5);
    auto models = graft::scenes::sample_database(argv[1], cow, "cow", 9);
    const graft::ModelDatabase db(std::move(models.models), std::move(models.names));

    graft::SurfaceMesh filled;
    const graft::RepairResult r = graft::fill_hole(input, box, db, graft::RepairOptions(), filled);
    std::cout << "database of " << db.size() << " models; chosen: " << r.match.name << "\n";
    for (const auto& m : r.match.models)
      if (m.refined) std::cout << "  " << db.name(m.model) << ": score " << m.score << " (" << m.how << ")\n";
    const bool flawed = r.status == graft::RepairStatus::flawed;  // written all the same, exit 4
    if (r.status != graft::RepairStatus::repaired && !flawed) {
      std::cerr << "fill_hole: " << graft::to_string(r.status) << ": " << r.message << "\n";
      return 2;
    }
    const graft::MeshReport rep = graft::inspect_mesh(filled);
    std::cout << "filled: " << rep.faces << " faces, " << (rep.closed ? "closed" : "open") << ", " << rep.components
              << " component(s); search " << r.ms_search << " ms, join " << r.ms_compose << " ms ("
              << (r.join == "rim" ? "the copy's faces over the hole, zipped to its rim"
                                  : "the composition; the rim join: " + r.rim.failure)
              << ")\n";
    const graft::Rgb colour[3] = {{200, 200, 205}, {235, 120, 40}, {60, 130, 220}};  // input, model, seam
    std::vector<graft::Rgb> colours;
    for (auto o : r.compose.face_origin) colours.push_back(colour[static_cast<int>(o)]);
    graft::WriteOptions wo;
    wo.face_colors = colours;
    graft::write_mesh(out / "filled.ply", filled, wo);
    graft::write_mesh(out / "with_hole.off", input);
    graft::render::RenderOptions ro;
    ro.view = graft::render::View::iso;
    ro.size = 600;
    graft::render::render_png({graft::render::to_render_mesh(input)}, ro, out / "hole.png");
    graft::render::render_png({graft::render::to_render_mesh(filled, colours)}, ro, out / "filled.png");
    std::cout << "wrote " << (out / "filled.ply").string() << ", " << (out / "hole.png").string() << " and "
              << (out / "filled.png").string() << "\n";
    if (flawed) {
      std::cout << "fill_hole: the result is flawed (" << graft::to_string(r.compose.status) << "): " << r.message
                << std::endl;
      return 4;
    }
  } catch (const graft::Error& e) {
    std::cerr << "fill_hole: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
