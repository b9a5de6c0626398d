// SPDX-License-Identifier: GPL-3.0-or-later
// graft fill-hole, restore, deform and run: the composition paper's applications (§5).
#include "cli.h"

#include <graft/applications/repair.h>
#include <graft/applications/scene.h>
#include <graft/core/internal/parse_numbers.h>
#include <graft/core/selection.h>
#include <graft/io/write_mesh.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

namespace graft::cli {

Json compose_json(const ComposeResult& r) {
  Json j;
  j["status"] = to_string(r.status);
  if (!r.message.empty()) j["reason"] = r.message;
  j["grid"] = std::vector<std::uint32_t>{r.grid.dims[0], r.grid.dims[1], r.grid.dims[2]};
  j["voxel_size"] = r.grid.h;
  j["voxels_empty"] = r.voxel_kinds[0];
  j["voxels_boundary"] = r.voxel_kinds[1];
  j["voxels_intersection"] = r.voxel_kinds[2];
  j["cut_cost"] = r.cut_cost;
  j["seam_loops"] = r.seam_loops;
  j["open_loops"] = r.open_loops;
  j["filled_loops"] = r.filled_loops;
  j["dropped_pieces"] = r.dropped_pieces;
  j["new_self_intersections"] = r.new_self_intersections;
  j["pieces"] = r.pieces;
  j["exact_seam"] = r.exact_seam;
  j["cap_points"] = r.cap_points;
  if (r.seam_strips.regions > 0)
    j["seam_strips"] = {{"regions", r.seam_strips.regions},
                        {"rebuilt", r.seam_strips.rebuilt},
                        {"thinned", r.seam_strips.thinned},
                        {"caps", r.seam_strips.caps},
                        {"other_shapes", r.seam_strips.other_shapes},
                        {"crossing", r.seam_strips.crossing},
                        {"removed_points", r.seam_strips.removed_points}};
  if (!r.exact_seam_failure.empty()) j["exact_seam_failure"] = r.exact_seam_failure;
  if (r.crossing_input_faces > 0) {
    j["crossing_input_faces"] = r.crossing_input_faces;
    j["cut_avoided_crossings"] = r.cut_avoided_crossings;
  }
  j["ms_rasterize"] = r.ms_rasterize;
  j["ms_cut"] = r.ms_cut;
  j["ms_clip"] = r.ms_clip;
  j["ms_stitch"] = r.ms_stitch;
  j["ms_total"] = r.ms_total;
  return j;
}

namespace {

std::array<double, 6> parse_box6(const std::string& text, const char* option) {
  const auto v = internal::parse_numbers(text, std::string(option) + " '" + text + "'");
  if (v.size() != 6)
    throw Error(ErrorCategory::invalid_argument, std::string(option) + " '" + text + "' is not x0,y0,z0,x1,y1,z1");
  return {v[0], v[1], v[2], v[3], v[4], v[5]};
}

// fill-hole and restore: one command shape, two constraint rules.
void add_repair(CLI::App& app, int& status, bool fill) {
  auto* cmd = app.add_subcommand(fill ? "fill-hole" : "restore",
                                 fill ? "Fill the holes inside a box with the best-matching surface of a model database"
                                      : "Replace a flawed part (near a box's centre) with the best-matching surface "
                                        "of a model database");
  struct Args {
    std::string mesh, box, database, out, json, cache;
    bool no_cache = false;
    double max_score = RepairOptions{}.max_score, max_deviation_pct = 100 * RepairOptions{}.max_deviation;
  };
  auto x = std::make_shared<Args>();
  exit_statuses(cmd, {{0, "a clean repair (closed when the input is, no new crossing faces)"},
                      {4, "a result was written but its seam is open or has new crossing faces (status flawed; compose.status in the JSON says which)"},
                      {3, "nothing was made (no_match, no_constraint, not_composed)"},
                      {1, bad_input}});
  cmd->add_option("MESH", x->mesh, "the mesh to repair")->required();
  cmd->add_option("--box", x->box, "the box around the hole or flaw: x0,y0,z0,x1,y1,z1")->required();
  cmd->add_option("--database", x->database, "a folder of meshes (.off .obj .ply .stl), in MESH's units (any place and orientation)")->required();
  cmd->add_option("--cache", x->cache, "the database's samples (default: DIR/.graft-database.cache; never a mesh file)");
  cmd->add_flag("--no-cache", x->no_cache, "sample the database anew and write no cache");
  cmd->add_option("-o,--output", x->out, "the repaired mesh")->required();
  cmd->add_option("--max-score", x->max_score,
                  "the best model's match score must be at most this (0 the surfaces agree, 1 nothing alike)")
      ->capture_default_str();
  cmd->add_option("--max-deviation", x->max_deviation_pct,
                  "the placed model must follow the input's good surface in the box to within this percentage of "
                  "the box's diagonal (99th percentile)")
      ->capture_default_str();
  add_json_option(cmd, x->json);
  cmd->callback([x, fill, &status] {
    for (const double v : {x->max_score, x->max_deviation_pct})
      if (!(v >= 0) || !std::isfinite(v))
        throw Error(ErrorCategory::invalid_argument, "--max-score and --max-deviation must be finite and at least 0",
                    "give e.g. --max-score 0.3 --max-deviation 1");
    const std::array<double, 6> box = parse_box6(x->box, "--box");
    LoadedMesh m = load(x->mesh);
    std::vector<std::filesystem::path> inputs{m.path};
    const std::filesystem::path dir = x->database;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec))  // never written over
      if (e.path().filename() != ".graft-database.cache") inputs.push_back(e.path());
    const std::filesystem::path cache = x->no_cache        ? std::filesystem::path()
                                        : x->cache.empty() ? dir / ".graft-database.cache"
                                                           : std::filesystem::path(x->cache);
    check_outputs({x->out, x->json}, inputs);  // (a cache that cannot be written is skipped)
    if (!cache.empty()) io::check_not_an_input(cache, inputs);
    if (!cache.empty() && (std::filesystem::path(x->out) == cache || std::filesystem::path(x->json) == cache))
      throw Error(ErrorCategory::invalid_argument, "the cache is also an output", "choose another --cache");
    const ModelDatabase db = ModelDatabase::open(dir, {}, cache);
    RepairOptions opt;
    opt.max_score = x->max_score;
    opt.max_deviation = x->max_deviation_pct / 100;
    opt.compose.progress = terminal_progress();
    SurfaceMesh out;
    const RepairResult r = fill ? fill_hole(m.mesh, box, db, opt, out) : restore(m.mesh, box, db, opt, out);
    std::printf("status: %s\n", to_string(r.status));
    if (!r.message.empty()) std::printf("reason: %s\n", r.message.c_str());
    std::printf("model: %s\n", r.match.name.c_str());
    std::printf("score: %.4f (%s; max_score %.2f)\n", r.match.score, r.match.models.empty() ? "" : r.match.models[0].how.c_str(),
                opt.max_score);
    for (std::size_t i = 1; i < r.match.models.size() && i < 4; ++i)
      if (r.match.models[i].refined) std::printf("  next: %s %.4f\n", db.name(r.match.models[i].model).c_str(), r.match.models[i].score);
    if (r.status == RepairStatus::repaired || r.status == RepairStatus::flawed) {
      WriteOptions wo;
      wo.inputs = inputs;
      write_mesh(x->out, out, wo);
      const MeshReport rep = inspect_mesh(out);
      std::printf("faces: %zu\nclosed: %s\n", rep.faces, rep.closed ? "true" : "false");
      std::cout << "wrote " << x->out << "\n";
    }
    if (!x->json.empty()) {
      Json j;
      j["mesh"] = x->mesh;
      j["status"] = to_string(r.status);
      if (!r.message.empty()) j["reason"] = r.message;
      j["model"] = r.match.name;
      j["database_cached"] = db.from_cache();
      j["score"] = r.match.score;
      j["deviation"] = r.deviation;
      Json scores = Json::array();
      for (const auto& mm : r.match.models) {
        Json e{{"model", db.name(mm.model)}, {"coarse", mm.coarse}, {"how", mm.how}};
        if (mm.refined) e["score"] = mm.score;
        scores.push_back(e);
      }
      j["scores"] = scores;
      j["matrix"] = r.placement.matrix4();
      j["keep_input_faces"] = r.keep_input;
      j["keep_model_faces"] = r.keep_model;
      j["join"] = r.join;
      j["rim"] = Json{{"ok", r.rim.ok},
                      {"failure", r.rim.failure},
                      {"join", r.rim.join},
                      {"curtain_failure", r.rim.curtain_failure},
                      {"rims", r.rim.rims},
                      {"patch_faces", r.rim.patch_faces},
                      {"strip_faces", r.rim.strip_faces},
                      {"new_crossings", r.rim.new_crossings},
                      {"strip_deviation", r.rim.strip_deviation}};
      j["compose"] = compose_json(r.compose);
      j["ms_search"] = r.ms_search;
      j["ms_compose"] = r.ms_compose;
      j["ms_total"] = r.ms_total;
      write_json(x->json, j, inputs);
    }
    status = r.status == RepairStatus::repaired ? 0 : r.status == RepairStatus::flawed ? 4 : 3;
  });
}

}  // namespace

void add_fill_hole(CLI::App& app, int& status) { add_repair(app, status, true); }
void add_restore(CLI::App& app, int& status) { add_repair(app, status, false); }

void add_deform(CLI::App& app, int& status) {
  auto* cmd = app.add_subcommand("deform",
                                 "Piecewise-rigid deformation: move a clone of the mesh and join the kept part of the "
                                 "original to the kept part of the clone (a bent arm, a turned head)");
  exit_statuses(cmd, {{0, "a clean result (closed, no new crossing faces)"},
                      {4, "a result was written but is not closed or has new crossing faces (the status says which)"},
                      {3, "no result was made (the status says why)"},
                      {1, bad_input}});
  struct Args {
    std::string mesh, fixed, moved, move, out, json;
  };
  auto x = std::make_shared<Args>();
  cmd->add_option("MESH", x->mesh, "the mesh to deform")->required();
  cmd->add_option("--keep-fixed", x->fixed, "the part that stays (a selection)")->required();
  cmd->add_option("--keep-moved", x->moved, "the part that moves (a selection, before the move)")->required();
  cmd->add_option("--move", x->move, "the move, e.g. rotate:0,0,1,60,cx,cy,cz (a rotation about a joint)")->required();
  cmd->add_option("-o,--output", x->out, "the deformed mesh")->required();
  add_json_option(cmd, x->json);
  cmd->callback([x, &status] {
    const Selection fixed = parse_selection(x->fixed), moved = parse_selection(x->moved);
    const Transform move = parse_transform(x->move);
    LoadedMesh m = load(x->mesh);
    std::vector<std::filesystem::path> inputs{m.path};
    for (const auto* sel : {&fixed, &moved})
      if (auto* fl = std::get_if<FaceListSelection>(sel)) inputs.emplace_back(fl->source);
    check_outputs({x->out, x->json}, inputs);
    const RigidDeformer d(m.mesh, select_faces(m.mesh, fixed, {}, "--keep-fixed"),
                          select_faces(m.mesh, moved, {}, "--keep-moved"));
    ComposeOptions opt;
    opt.progress = terminal_progress();
    SurfaceMesh out;
    const ComposeResult r = d.apply(move, opt, out);
    std::printf("status: %s\n", to_string(r.status));
    if (!r.message.empty()) std::printf("reason: %s\n", r.message.c_str());
    if (r.status == ComposeStatus::composed || is_flawed(r.status)) {
      WriteOptions wo;
      wo.inputs = inputs;
      write_mesh(x->out, out, wo);
      const MeshReport rep = inspect_mesh(out);
      std::printf("faces: %zu\nclosed: %s\nnew_self_intersections: %zu\n", rep.faces, rep.closed ? "true" : "false",
                  r.new_self_intersections);
      std::cout << "wrote " << x->out << "\n";
    }
    if (!x->json.empty()) {
      Json j = compose_json(r);
      j["mesh"] = x->mesh;
      j["move"] = move.matrix4();
      write_json(x->json, j, inputs);
    }
    status = r.status == ComposeStatus::composed ? 0 : is_flawed(r.status) ? 4 : 3;
  });
}

void add_run(CLI::App& app, int& status) {
  auto* cmd = app.add_subcommand(
      "run",
      "Run a scene: a JSON file of steps (load, move, align, compose, snap, cut, deform, fill, restore, save) whose "
      "meshes feed later steps (the format is below)");
  const std::string format =
      "Scene format: {\"steps\": [ {\"op\": ..., fields}, ... ]}; meshes are named by \"as\", paths are\n"
      "relative to the scene file, a keep selection may be a list (their union):\n"
      "  load    file, as\n"
      "  move    mesh, transform [, as]\n"
      "  align   mesh, to, part, part_to [, scale] [, as]\n"
      "  compose a, b, keep_a, keep_b [, volume: [x0,y0,z0,x1,y1,z1]] [, resolution], as\n"
      "  snap    a, b [, elasticity] [, iterations], as\n"
      "  cut     mesh, stroke: [[x,y,z], ...] [, width], as: [part1, part2]\n"
      "  deform  mesh, keep_fixed, keep_moved, move, as\n"
      "  fill | restore   mesh, box: [x0,y0,z0,x1,y1,z1], database: FOLDER, as\n"
      "  save    mesh, file\n"
      "The whole scene is checked first (ops, fields, selections, transforms, mesh names): a bad one runs nothing.\n"
      "The first step that fails as it runs stops the scene; files saved before it stay. A compose, deform, fill or restore\n"
      "step whose result breaks its guarantee (open seam, new crossings) keeps the result and the scene goes on.";
  exit_statuses(cmd,
                {{0, "every step ran and every result is clean"},
                 {4, "every step ran, but a compose, deform, fill or restore result breaks its guarantee"},
                 {3, "a step failed as it ran (an unreadable file, no result): the scene stopped there"},
                 {1, "the scene cannot be read or fails the check (not JSON, no steps array, an unknown op or field, a "
                     "bad field, a mesh no earlier step makes): nothing ran"}},
                format);
  struct Args {
    std::string scene, json;
  };
  auto x = std::make_shared<Args>();
  cmd->add_option("SCENE", x->scene, "the scene file (.json)")->required();
  add_json_option(cmd, x->json);
  cmd->callback([x, &status] {
    const SceneReport r = run_scene(x->scene, [](const SceneStep& s) {
      std::printf("step %zu %s%s%s: %s (%.0f ms)\n", s.index, s.op.c_str(), s.name.empty() ? "" : " ", s.name.c_str(),
                  s.ok ? (s.flawed ? ("flawed, " + s.status).c_str() : s.status.c_str()) : "failed", s.ms);
      for (const auto& d : s.details) std::printf("  %s\n", d.c_str());
      for (const auto& w : s.wrote) std::printf("  wrote %s\n", w.c_str());
      std::fflush(stdout);
    });
    if (!r.ok) std::fprintf(stderr, "graft: error: %s\n", r.message.c_str());
    else if (r.flawed) std::printf("flawed: %s\n", r.message.c_str());
    if (!x->json.empty()) {
      Json j;
      j["scene"] = x->scene;
      j["ok"] = r.ok;
      j["flawed"] = r.flawed;
      if (!r.ok || r.flawed) j["reason"] = r.message;
      Json steps = Json::array();
      for (const auto& s : r.steps)
        steps.push_back({{"step", s.index},
                         {"op", s.op},
                         {"name", s.name},
                         {"ok", s.ok},
                         {"flawed", s.flawed},
                         {"status", s.status},
                         {"ms", s.ms},
                         {"wrote", s.wrote}});
      j["steps"] = steps;
      j["ms"] = r.ms;
      write_json(x->json, j, {x->scene});
    }
    status = !r.ok ? 3 : r.flawed ? 4 : 0;
  });
}

}  // namespace graft::cli
