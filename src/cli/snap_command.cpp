// SPDX-License-Identifier: GPL-3.0-or-later
// graft snap: two loosely placed parts with open ends snapped together (Soft-ICP) and merged.
#include "cli.h"

#include <graft/core/internal/parse_numbers.h>
#include <graft/io/write_mesh.h>
#include <graft/snapping/snap.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

namespace graft::cli {

void add_snap(CLI::App& app, int& status) {
  auto* cmd = app.add_subcommand(
      "snap", "Snap part B onto part A where their open ends overlap (Soft-ICP) and merge them into one mesh");
  exit_statuses(cmd, {{0, "a clean result (with merging: one mesh with no more border loops or pieces than the parts leave, no crossing faces)"},
                      {4, "the merged mesh was written but breaks that (status merge_flawed, with the counts)"},
                      {3, "nothing was snapped (not_enough_overlap, no_boundary_loop)"},
                      {1, bad_input}});
  struct Args {
    std::string a, b, out, json, weights, format = "off";
    double elasticity = SnapOptions().elasticity;
    int iterations = SnapOptions().iterations;
    bool no_merge = false, anchor = false, rigid = false;
  };
  auto x = std::make_shared<Args>();
  cmd->add_option("A", x->a, "the first part (a mesh with open boundary loops)")->required();
  cmd->add_option("B", x->b, "the second part, placed so that its open end overlaps A's")->required();
  cmd->add_option("--elasticity", x->elasticity,
                  "k in [1, 10]: 1 lets the parts move far to fit, 10 keeps them where they are (default 2)");
  cmd->add_option("--iterations", x->iterations, "Soft-ICP iterations t_max (default 12)");
  cmd->add_option("--weights", x->weights,
                  "w1,w2,w3: weights of distance, normal angle and curvature in the matching (default 0.6,0.2,0.2)");
  cmd->add_flag("--no-merge", x->no_merge, "write the two snapped parts instead of one merged mesh");
  cmd->add_flag("--anchor-a", x->anchor, "keep A where it is and move only B");
  cmd->add_flag("--rigid", x->rigid, "no scaling in the per-point transforms");
  cmd->add_option("-o,--output", x->out, "the merged mesh; with --no-merge a prefix: PREFIX_a and PREFIX_b")
      ->required();
  cmd->add_option("--format", x->format, "with --no-merge: off, ply or obj")
      ->check(CLI::IsMember({"off", "ply", "obj"}));
  add_json_option(cmd, x->json);
  cmd->callback([x, &status] {
    const auto t0 = std::chrono::steady_clock::now();
    SnapOptions opt;
    opt.elasticity = x->elasticity;
    opt.iterations = x->iterations;
    opt.merge = !x->no_merge;
    opt.anchor_a = x->anchor;
    opt.allow_scale = !x->rigid;
    if (!x->weights.empty()) {
      const auto w = internal::parse_numbers(x->weights, "--weights");
      if (w.size() != 3)
        throw Error(ErrorCategory::invalid_argument, "--weights: give three numbers w1,w2,w3",
                    "for example 0.6,0.2,0.2");
      opt.weights = {w[0], w[1], w[2]};
    }
    std::vector<std::string> outs;
    if (x->no_merge)
      outs = {x->out + "_a." + x->format, x->out + "_b." + x->format};
    else
      outs = {x->out};
    for (const auto& o : outs)
      if (!x->json.empty() && std::filesystem::path(x->json) == o)
        throw Error(ErrorCategory::invalid_argument, "--json names an output mesh", "choose another JSON path");
    LoadedMesh a = load(x->a), b = load(x->b);
    const std::vector<std::filesystem::path> inputs{a.path, b.path};
    std::vector<std::string> checked = outs;
    checked.push_back(x->json);
    check_outputs(checked, inputs);
    opt.progress = terminal_progress();
    SurfaceMesh oa, ob, merged;
    const SnapResult r = snap(a.mesh, b.mesh, opt, oa, ob, opt.merge ? &merged : nullptr);
    std::printf("status: %s\n", to_string(r.status));
    if (r.status != SnapStatus::snapped) std::printf("reason: %s\n", r.message.c_str());
    const bool written = r.status == SnapStatus::snapped || is_flawed(r.status);
    if (written) {
      std::printf(
          "loop_pairs: %zu\niterations: %d\nmean_distance_before: %.9g\nmean_distance_after: %.9g\n"
          "max_distance_before: %.9g\nmax_distance_after: %.9g\nregion_fit: %.9g -> %.9g\n",
          r.pairs.size(), r.iterations, r.mean_before, r.mean_after, r.max_before, r.max_after, r.fit_before,
          r.fit_after);
      WriteOptions wo;
      wo.inputs = inputs;
      if (opt.merge) {
        std::printf("open_loops: %zu\npieces: %zu\nself_intersections: %zu\n", r.open_loops, r.pieces,
                    r.new_self_intersections);
        write_mesh(outs[0], merged, wo);
        std::cout << "wrote " << outs[0] << "\n";
      } else {
        write_both(outs[0], oa, outs[1], ob, wo);
        std::cout << "wrote " << outs[0] << " and " << outs[1] << "\n";
      }
    }
    if (!x->json.empty()) {
      Json j;
      j["a"] = x->a;
      j["b"] = x->b;
      j["status"] = to_string(r.status);
      if (!r.message.empty()) j["reason"] = r.message;
      j["iterations"] = r.iterations;
      j["mean_distance_before"] = r.mean_before;
      j["mean_distance_after"] = r.mean_after;
      j["max_distance_before"] = r.max_before;
      j["max_distance_after"] = r.max_after;
      j["region_fit_before"] = r.fit_before;
      j["region_fit_after"] = r.fit_after;
      j["region_fit_pairs"] = r.fit_pairs;
      j["moved_a"] = r.moved_a;
      j["moved_b"] = r.moved_b;
      j["lost_points"] = r.lost_points;
      j["lost_distance"] = r.lost_distance;
      j["added_distance"] = r.added_distance;
      j["welded_points"] = r.welded_points;
      j["shared_triangles"] = r.shared_triangles;
      j["refined_points"] = r.refined_points;
      Json pairs = Json::array();
      for (const auto& p : r.pairs)
        pairs.push_back({{"loop_a", p.loop_a},
                         {"loop_b", p.loop_b},
                         {"region_a", p.region_a},
                         {"region_b", p.region_b},
                         {"region_vertices_a", p.region_vertices_a},
                         {"region_vertices_b", p.region_vertices_b}});
      j["loop_pairs"] = pairs;
      if (written && opt.merge) {
        j["seam_loops"] = r.seam_loops;
        j["open_loops"] = r.open_loops;
        j["pieces"] = r.pieces;
        j["self_intersections"] = r.new_self_intersections;
      }
      j["ms_regions"] = r.ms_regions;
      j["ms_correspondence"] = r.ms_correspondence;
      j["ms_transforms"] = r.ms_transforms;
      j["ms_merge"] = r.ms_merge;
      j["ms_total"] = r.ms_total;
      j["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      write_json(x->json, j, inputs);
    }
    status = r.status == SnapStatus::snapped ? 0 : is_flawed(r.status) ? 4 : 3;
  });
}

}  // namespace graft::cli
