// SPDX-License-Identifier: GPL-3.0-or-later
// The scene runner (scene.h).
#include "scene_fields.h"

#include <graft/applications/repair.h>
#include <graft/applications/scene.h>
#include <graft/core/error.h>
#include <graft/core/internal/timing.h>
#include <graft/core/mesh_report.h>
#include <graft/core/selection.h>
#include <graft/core/transform_mesh.h>
#include <graft/cutting/stroke_cut.h>
#include <graft/io/atomic_file.h>
#include <graft/io/read_mesh.h>
#include <graft/io/write_mesh.h>
#include <graft/registration/align.h>
#include <graft/snapping/snap.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

namespace graft {
namespace {

using scene_internal::Json;
namespace fs = std::filesystem;

using scene_internal::Fields;

struct Runner {
  fs::path folder;
  std::map<std::string, SurfaceMesh> meshes;
  std::vector<fs::path> read;  // files loaded: never written over

  SurfaceMesh& mesh(const Fields& f, const char* key) {
    const std::string name = f.text(key);
    const auto it = meshes.find(name);
    if (it == meshes.end()) f.fail("no mesh named '" + name + "' (load or make it in an earlier step)");
    return it->second;
  }
  // A selection, or a list of them (their union).
  std::vector<std::size_t> selection(const Fields& f, const char* key, const SurfaceMesh& m) {
    std::vector<std::size_t> faces;
    for (std::string text : f.selection_texts(key)) {
      // A face list file is read while parsing: make its path relative to the scene first.
      const std::string_view t = internal::trim(text);
      if (t.substr(0, 6) == "faces:") {
        fs::path file = std::string(internal::trim(t.substr(6)));
        if (file.is_relative()) file = folder / file;
        read.push_back(file);
        text = "faces:" + file.string();
      }
      const Selection s = parse_selection(text);
      const auto part = select_faces(m, s, {}, f.where + " \"" + key + "\"");
      faces.insert(faces.end(), part.begin(), part.end());
    }
    std::sort(faces.begin(), faces.end());
    faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
    return faces;
  }
  fs::path path(const Fields& f, const char* key) const {
    const fs::path p = f.text(key);
    return p.is_absolute() ? p : folder / p;
  }

  // A result that breaks its operation's guarantee is kept, and the scene goes on; the step
  // and the scene say so.
  static void flawed(const Fields& f, SceneStep& step, const std::string& why) {
    step.flawed = true;
    step.message = f.where + ": flawed (" + step.status + "): " + why;
  }

  // Runs one step of a scene check_scene() has passed.
  void run(const Json& j, SceneStep& step) {
    step.op = j["op"].get<std::string>();
    const Fields f{j, scene_internal::step_label(step.index, step.op)};
    auto faces_detail = [&](const SurfaceMesh& m) {
      const MeshReport r = inspect_mesh(m);
      step.details.push_back("faces: " + std::to_string(r.faces));
      step.details.push_back(std::string("closed: ") + (r.closed ? "true" : "false"));
    };
    auto store = [&](const std::string& name, SurfaceMesh m) {
      faces_detail(m);
      step.name = name;
      meshes[name] = std::move(m);
    };
    step.status = "ok";
    if (step.op == "load") {
      const fs::path p = path(f, "file");
      SurfaceMesh m;
      if (const io::OutputBatch* batch = io::OutputBatch::current(); batch && batch->staged(p)) {
        // Saved by an earlier step of a command whose outputs are not committed yet.
        std::ifstream in(*batch->staged(p), std::ios::binary);
        read_mesh(in, p.extension().string(), m, {}, "'" + p.string() + "'");
      } else {
        read_mesh(p, m);
      }
      read.push_back(p);
      store(f.text_or("as", p.stem().string()), std::move(m));
    } else if (step.op == "move") {
      SurfaceMesh m = transformed_copy(mesh(f, "mesh"), parse_transform(f.text("transform")));
      store(f.text_or("as", f.text("mesh")), std::move(m));
    } else if (step.op == "align") {
      const SurfaceMesh& b = mesh(f, "mesh");
      const SurfaceMesh& a = mesh(f, "to");
      AlignOptions opt;
      opt.with_scale = f.flag("scale");
      const AlignResult r = align_parts(a, f.has("part_to") ? selection(f, "part_to", a) : std::vector<std::size_t>{},
                                        b, f.has("part") ? selection(f, "part", b) : std::vector<std::size_t>{}, opt);
      step.status = to_string(r.status);
      step.details.push_back("surface_fit: " + std::to_string(r.surface_fit));
      step.details.push_back("rms: " + std::to_string(r.rms));
      step.details.push_back(std::string("converged: ") + (r.converged ? "true" : "false"));
      store(f.text_or("as", f.text("mesh")), transformed_copy(b, r.transform));
    } else if (step.op == "compose") {
      const SurfaceMesh& a = mesh(f, "a");
      const SurfaceMesh& b = mesh(f, "b");
      ComposeOptions opt;
      if (f.has("volume")) opt.volume = f.box("volume");
      opt.resolution = static_cast<std::uint32_t>(f.integer("resolution", 0, 0, 4096));
      SurfaceMesh out;
      const ComposeResult r = compose(a, selection(f, "keep_a", a), b, selection(f, "keep_b", b), opt, out);
      step.status = to_string(r.status);
      if (is_flawed(r.status)) flawed(f, step, r.message);
      else if (r.status != ComposeStatus::composed) f.fail(std::string("not composed (") + step.status + "): " + r.message);
      step.details.push_back("seam_loops: " + std::to_string(r.seam_loops));
      step.details.push_back("open_loops: " + std::to_string(r.open_loops));
      step.details.push_back("new_self_intersections: " + std::to_string(r.new_self_intersections));
      store(f.text("as"), std::move(out));
    } else if (step.op == "snap") {
      SnapOptions opt;
      opt.elasticity = f.number("elasticity", opt.elasticity);
      opt.iterations = static_cast<int>(f.integer("iterations", opt.iterations, 1, 1000));
      SurfaceMesh out_a, out_b, merged;
      const SnapResult r = snap(mesh(f, "a"), mesh(f, "b"), opt, out_a, out_b, &merged);
      step.status = to_string(r.status);
      if (is_flawed(r.status)) flawed(f, step, r.message);
      else if (r.status != SnapStatus::snapped) f.fail(std::string("not snapped (") + step.status + "): " + r.message);
      step.details.push_back("open_loops: " + std::to_string(r.open_loops));
      step.details.push_back("pieces: " + std::to_string(r.pieces));
      step.details.push_back("new_self_intersections: " + std::to_string(r.new_self_intersections));
      store(f.text("as"), std::move(merged));
    } else if (step.op == "cut") {
      const std::vector<std::array<double, 3>> stroke = f.stroke("stroke");
      const auto [first_name, second_name] = f.name_pair("as");
      StrokeCutOptions opt;
      opt.width = static_cast<int>(f.integer("width", opt.width, 1, 1000));
      const StrokeCutter cutter(mesh(f, "mesh"));
      StrokeCutResult r = cutter.cut(stroke, opt);
      step.status = to_string(r.status);
      if (r.status != StrokeCutStatus::cut) f.fail(std::string("not cut (") + step.status + "): " + r.message);
      store(first_name, std::move(r.parts[0]));
      store(second_name, std::move(r.parts[1]));
      step.name = first_name + ", " + second_name;
    } else if (step.op == "deform") {
      const SurfaceMesh& m = mesh(f, "mesh");
      const RigidDeformer d(m, selection(f, "keep_fixed", m), selection(f, "keep_moved", m));
      SurfaceMesh out;
      const ComposeResult r = d.apply(parse_transform(f.text("move")), ComposeOptions(), out);
      step.status = to_string(r.status);
      if (is_flawed(r.status)) flawed(f, step, r.message);
      else if (r.status != ComposeStatus::composed) f.fail(std::string("not composed (") + step.status + "): " + r.message);
      store(f.text("as"), std::move(out));
    } else if (step.op == "fill" || step.op == "restore") {
      const SurfaceMesh& m = mesh(f, "mesh");
      const fs::path dir = path(f, "database");
      const ModelDatabase db = ModelDatabase::open(dir, {}, dir / ".graft-database.cache");
      std::error_code ec;
      for (const auto& e : fs::directory_iterator(dir, ec)) read.push_back(e.path());  // never saved over
      SurfaceMesh out;
      const RepairResult r = step.op == "fill" ? fill_hole(m, f.box("box"), db, RepairOptions(), out)
                                               : restore(m, f.box("box"), db, RepairOptions(), out);
      step.status = to_string(r.status);
      step.details.push_back("model: " + r.match.name);
      if (r.status == RepairStatus::flawed) flawed(f, step, std::string(to_string(r.compose.status)) + ": " + r.message);
      else if (r.status != RepairStatus::repaired) f.fail(std::string("not repaired (") + step.status + "): " + r.message);
      store(f.text("as"), std::move(out));
    } else if (step.op == "save") {
      const SurfaceMesh& m = mesh(f, "mesh");
      const fs::path p = path(f, "file");
      WriteOptions wo;
      wo.inputs = read;
      write_mesh(p, m, wo);
      step.name = f.text("mesh");
      step.wrote.push_back(p.string());
    } else {
      throw Error(ErrorCategory::internal, f.where + ": an op the scene checker knows and the runner does not");
    }
  }
};

}  // namespace

namespace {
SceneReport run_scene_impl(const std::string& text, const std::filesystem::path& folder,
                           const std::function<void(const SceneStep&)>& on_step,
                           const std::vector<std::filesystem::path>& protect) {
  const auto t0 = std::chrono::steady_clock::now();
  const Json scene = scene_internal::parse_scene(text);  // the whole scene checked before any step runs
  Runner runner;
  runner.folder = folder;
  runner.read = protect;
  SceneReport report;
  for (std::size_t i = 0; i < scene["steps"].size(); ++i) {
    SceneStep step;
    step.index = i + 1;
    const auto ts = std::chrono::steady_clock::now();
    try {
      runner.run(scene["steps"][i], step);
    } catch (const Error& e) {
      step.ok = false;
      step.message = e.what();
      const std::string prefix = "step " + std::to_string(step.index);
      if (step.message.rfind(prefix, 0) != 0) step.message = prefix + " (" + step.op + "): " + step.message;
    }
    step.ms = internal::ms_since(ts);
    report.steps.push_back(step);
    if (on_step) on_step(step);
    if (!step.ok) {
      report.ok = false;
      report.message = step.message;
      break;
    }
    if (step.flawed && !report.flawed) {
      report.flawed = true;
      report.message = step.message;
    }
  }
  report.ms = internal::ms_since(t0);
  return report;
}
}  // namespace

SceneReport run_scene_text(const std::string& text, const std::filesystem::path& folder,
                           const std::function<void(const SceneStep&)>& on_step) {
  return run_scene_impl(text, folder, on_step, {});
}

SceneReport run_scene(const std::filesystem::path& scene_file, const std::function<void(const SceneStep&)>& on_step) {
  std::ifstream is(scene_file, std::ios::binary);
  if (!is) throw Error(ErrorCategory::io, "cannot read the scene '" + scene_file.string() + "'");
  std::ostringstream text;
  text << is.rdbuf();
  return run_scene_impl(text.str(), scene_file.has_parent_path() ? scene_file.parent_path() : fs::path("."), on_step,
                        {scene_file});
}

}  // namespace graft
