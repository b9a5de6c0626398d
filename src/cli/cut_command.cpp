// SPDX-License-Identifier: GPL-3.0-or-later
// graft cut: a mesh cut in two along a stroke drawn on one side of it.
#include "cli.h"

#include <graft/core/internal/parse_numbers.h>
#include <graft/cutting/stroke_cut.h>
#include <graft/io/write_mesh.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

namespace graft::cli {

void add_cut(CLI::App& app, int& status) {
  auto* cmd = app.add_subcommand("cut",
                                 "Cut a mesh in two along a rough stroke drawn across one side of a neck or a limb: "
                                 "the cut goes round, along concave creases");
  exit_statuses(cmd, {{0, "the two parts were written"},
                      {3, "no cut was made (stroke_off_surface, stroke_too_short, no_loop, not_separating)"},
                      {1, bad_input}});
  struct Args {
    std::string mesh, stroke, out, json, format = "off";
    int width = 4;
  };
  auto x = std::make_shared<Args>();
  cmd->add_option("MESH", x->mesh, "the mesh to cut")->required();
  cmd->add_option("--stroke", x->stroke, "the stroke: points \"x,y,z x,y,z ...\" on or near the surface, in order")
      ->required();
  cmd->add_option("--width", x->width, "rings of faces on each side of the completed loop the cut may use (default 4)");
  cmd->add_option("-o,--output", x->out, "prefix of the two parts: PREFIX_1 and PREFIX_2")->required();
  cmd->add_option("--format", x->format, "off, ply or obj")->check(CLI::IsMember({"off", "ply", "obj"}));
  add_json_option(cmd, x->json);
  cmd->callback([x, &status] {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::array<double, 3>> stroke;
    std::istringstream words(x->stroke);
    for (std::string w; words >> w;) {
      const auto v = internal::parse_numbers(w, "--stroke point '" + w + "'");
      if (v.size() != 3)
        throw Error(ErrorCategory::invalid_argument, "--stroke: '" + w + "' is not a point x,y,z",
                    "give points as x,y,z separated by spaces");
      stroke.push_back({v[0], v[1], v[2]});
    }
    if (stroke.empty())
      throw Error(ErrorCategory::invalid_argument, "--stroke: no points", "give points as x,y,z separated by spaces");
    if (x->width < 1) throw Error(ErrorCategory::invalid_argument, "--width must be >= 1");
    const std::string out1 = x->out + "_1." + x->format, out2 = x->out + "_2." + x->format;
    if (!x->json.empty() && (std::filesystem::path(x->json) == out1 || std::filesystem::path(x->json) == out2))
      throw Error(ErrorCategory::invalid_argument, "--json names one of the parts' files", "choose another JSON path");
    LoadedMesh m = load(x->mesh);
    const std::vector<std::filesystem::path> inputs{m.path};
    check_outputs({out1, out2, x->json}, inputs);
    StrokeCutOptions opt;
    opt.width = x->width;
    opt.progress = terminal_progress();
    const StrokeCutter cutter(m.mesh);
    const StrokeCutResult r = cutter.cut(stroke, opt);
    std::printf("status: %s\n", to_string(r.status));
    if (r.status != StrokeCutStatus::cut) std::printf("reason: %s\n", r.message.c_str());
    if (r.status == StrokeCutStatus::cut) {
      std::printf("cut_length: %.9g\nfaces_1: %zu\nfaces_2: %zu\nborder_loops_1: %zu\nborder_loops_2: %zu\n",
                  r.cut_length, static_cast<std::size_t>(r.parts[0].number_of_faces()),
                  static_cast<std::size_t>(r.parts[1].number_of_faces()), r.boundary_loops[0], r.boundary_loops[1]);
      WriteOptions wo;
      wo.inputs = inputs;
      write_both(out1, r.parts[0], out2, r.parts[1], wo);
      std::cout << "wrote " << out1 << " and " << out2 << "\n";
    }
    if (!x->json.empty()) {
      Json j;
      j["mesh"] = x->mesh;
      j["status"] = to_string(r.status);
      if (!r.message.empty()) j["reason"] = r.message;
      j["cut_length"] = r.cut_length;
      j["faces_1"] = r.parts[0].number_of_faces();
      j["faces_2"] = r.parts[1].number_of_faces();
      j["stroke_faces"] = r.stroke_faces.size();
      j["loop_faces"] = r.loop_faces.size();
      j["band_faces"] = r.band_faces;
      j["loop_way"] = r.loop_way == 2 ? "plane" : r.loop_way == 1 ? "banks" : "paper";
      j["ms_stroke"] = r.timings.stroke_ms;
      j["ms_loop"] = r.timings.loop_ms;
      j["ms_cut"] = r.timings.cut_ms;
      j["ms_smooth"] = r.timings.smooth_ms;
      j["ms_split"] = r.timings.split_ms;
      j["ms_total"] = r.timings.total_ms;
      j["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      write_json(x->json, j, inputs);
    }
    status = r.status == StrokeCutStatus::cut ? 0 : 3;
  });
}

}  // namespace graft::cli
