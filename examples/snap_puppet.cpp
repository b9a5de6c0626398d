// SPDX-License-Identifier: GPL-3.0-or-later
// Example: SnapPaste's puppet (Table 1), a camel's head and neck snapped onto a hand.
//
//   snap_puppet DATA_DIR OUT_DIR [LOOP_SUBDIVISIONS]
//
// Cuts the wrist off hand.off and the head and neck off camel.off (DATA_DIR: CGAL's sample
// meshes), scales the neck to the wrist and pushes it loosely into it, then snaps the two
// (Soft-ICP) and merges them. Writes OUT_DIR/hand_part.off and OUT_DIR/head_part.off (the
// placed parts, for `graft snap`), OUT_DIR/puppet.ply (the merged mesh), and the pictures
// OUT_DIR/placed.png (the parts as placed: hand grey, head orange) and OUT_DIR/puppet.png.
#include "support/snap_scenes.h"

#include <graft/core/mesh_report.h>
#include <graft/core/transform.h>
#include <graft/io/write_mesh.h>
#include <graft/render/render.h>
#include <graft/render/render_mesh.h>
#include <graft/snapping/snap.h>

#include <filesystem>
#include <iostream>
#include <string>

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4) {
    std::cerr << "usage: snap_puppet DATA_DIR OUT_DIR [LOOP_SUBDIVISIONS]\n";
    return 1;
  }
  try {
    const std::string data = argv[1];
    const std::filesystem::path out = argv[2];
    const int loops = argc == 4 ? std::stoi(argv[3]) : 1;
    std::filesystem::create_directories(out);
    const graft::scenes::Puppet p = graft::scenes::puppet(data, loops, loops);
    graft::write_mesh(out / "hand_part.off", p.hand);
    graft::write_mesh(out / "head_part.off", p.head);

    graft::SurfaceMesh hand, head, merged;
    const graft::SnapResult r = graft::snap(p.hand, p.head, graft::SnapOptions(), hand, head, &merged);
    const bool flawed = graft::is_flawed(r.status);  // merged all the same, exit 4
    if (r.status != graft::SnapStatus::snapped && !flawed) {
      std::cerr << "snap_puppet: " << graft::to_string(r.status) << ": " << r.message << "\n";
      return 2;
    }
    const graft::MeshReport report = graft::inspect_mesh(merged);
    std::cout << "snapped in " << r.iterations << " iterations, mean distance " << r.mean_before << " -> "
              << r.mean_after << "; merged: " << report.faces << " faces, " << (report.closed ? "closed" : "open")
              << ", " << report.components << " component(s), " << r.new_self_intersections
              << " intersecting face pairs at the seam, " << r.ms_total << " ms\n";
    graft::write_mesh(out / "puppet.ply", merged);
    // The pictures show the puppet head up: turned half round the x axis (the hand lies along z).
    const graft::Transform upright = graft::Transform::rotation(1, 0, 0, 180);
    graft::SurfaceMesh placed_hand = p.hand, placed_head = p.head;
    for (auto* m : {&placed_hand, &placed_head, &merged})
      for (auto v : m->vertices()) {
        const auto q = upright.apply({m->point(v).x(), m->point(v).y(), m->point(v).z()});
        m->point(v) = graft::Point_3(q[0], q[1], q[2]);
      }
    graft::render::RenderOptions ro;
    ro.view = graft::render::View::side;
    ro.size = 600;
    const std::vector<graft::Rgb> grey(p.hand.number_of_faces(), graft::Rgb{200, 200, 205}),
        orange(p.head.number_of_faces(), graft::Rgb{235, 120, 40});
    graft::render::render_png(
        {graft::render::to_render_mesh(placed_hand, grey), graft::render::to_render_mesh(placed_head, orange)}, ro,
        out / "placed.png");
    graft::render::render_png({graft::render::to_render_mesh(merged)}, ro, out / "puppet.png");
    std::cout << "wrote " << (out / "puppet.ply").string() << ", " << (out / "placed.png").string() << " and "
              << (out / "puppet.png").string() << "\n";
    if (flawed) {
      std::cout << "snap_puppet: the merge is flawed (" << graft::to_string(r.status) << "): " << r.message
                << std::endl;
      return 4;
    }
  } catch (const graft::Error& e) {
    std::cerr << "snap_puppet: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
