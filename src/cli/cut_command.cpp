// SPDX-License-Identifier: GPL-3.0-or-later
// graft cut: a mesh cut in two along a stroke drawn on one side of it.
#include "cli.h"

#include <graft/core/internal/parse_numbers.h>
#include <graft/cutting/stroke_cut.h>
#include <graft/io/write_mesh.h>
#include <graft/render/render.h>
#include <graft/render/render_mesh.h>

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
    std::string mesh, stroke, screen_stroke, view = "iso", out, json, format = "off";
    int width = 4, size = 800;
  };
  auto x = std::make_shared<Args>();
  cmd->add_option("MESH", x->mesh, "the mesh to cut")->required();
  auto* in_space =
      cmd->add_option("--stroke", x->stroke, "the stroke: points \"x,y,z x,y,z ...\" on or near the surface, in order");
  auto* on_screen = cmd->add_option("--screen-stroke", x->screen_stroke,
                                    "or the stroke drawn on the picture graft render --view V --size N makes of MESH: "
                                    "pixels \"x,y x,y ...\" from its top left corner, in order");
  in_space->excludes(on_screen);
  cmd->add_option("--view", x->view, "with --screen-stroke: the picture's view, front | side | top | iso")
      ->capture_default_str()
      ->needs(on_screen);
  cmd->add_option("--size", x->size, "with --screen-stroke: the picture's size in pixels")
      ->capture_default_str()
      ->needs(on_screen);
  cmd->add_option("--width", x->width, "rings of faces on each side of the completed loop the cut may use (default 4)");
  cmd->add_option("-o,--output", x->out, "prefix of the two parts: PREFIX_1 and PREFIX_2")->required();
  cmd->add_option("--format", x->format, "off, ply or obj")->check(CLI::IsMember({"off", "ply", "obj"}));
  add_json_option(cmd, x->json);
  cmd->callback([x, &status] {
    const auto t0 = std::chrono::steady_clock::now();
    const bool screen = !x->screen_stroke.empty();
    if (x->stroke.empty() && !screen)
      throw Error(ErrorCategory::invalid_argument, "give the stroke: --stroke or --screen-stroke");
    const std::string option = screen ? "--screen-stroke" : "--stroke";
    const std::size_t dims = screen ? 2 : 3;
    std::vector<std::array<double, 3>> stroke;  // (x, y, 0) on the screen
    std::istringstream words(screen ? x->screen_stroke : x->stroke);
    for (std::string w; words >> w;) {
      const auto v = internal::parse_numbers(w, option + " point '" + w + "'");
      if (v.size() != dims)
        throw Error(ErrorCategory::invalid_argument,
                    option + ": '" + w + "' is not a " + (screen ? "pixel x,y" : "point x,y,z"),
                    screen ? "give pixels as x,y separated by spaces" : "give points as x,y,z separated by spaces");
      stroke.push_back({v[0], v[1], screen ? 0.0 : v[2]});
    }
    if (stroke.empty()) throw Error(ErrorCategory::invalid_argument, option + ": no points");
    render::RenderOptions view;
    if (screen) {
      view.view = render::parse_view(x->view);
      view.size = x->size;
      if (x->size < 16 || x->size > 8192) throw Error(ErrorCategory::invalid_argument, "--size must be in [16, 8192]");
    }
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
    if (screen) {  // each pixel's ray, through the picture's camera, onto the surface
      const render::ViewFrame frame = render::view_frame({render::to_render_mesh(m.mesh)}, view);
      std::vector<std::array<double, 3>> on_surface;
      for (const auto& p : stroke) {
        std::array<double, 3> origin, direction, hit;
        render::pixel_ray(frame, p[0], p[1], origin, direction);
        if (cutter.cast(origin, direction, hit)) on_surface.push_back(hit);
      }
      std::printf("screen_points_on_surface: %zu of %zu\n", on_surface.size(), stroke.size());
      stroke = std::move(on_surface);
    }
    StrokeCutResult r;
    if (stroke.empty())
      r.message = "no pixel of the screen stroke shows the surface";
    else
      r = cutter.cut(stroke, opt);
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
