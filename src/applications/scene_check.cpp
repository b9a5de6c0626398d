// SPDX-License-Identifier: GPL-3.0-or-later
// A scene checked whole before any step runs (scene.h): its shape, every step's op and
// fields, the selections and transforms it writes out, and the mesh names it uses.
#include "scene_fields.h"

#include <graft/applications/scene.h>
#include <graft/core/selection.h>
#include <graft/core/transform.h>

#include <algorithm>
#include <filesystem>
#include <set>

namespace graft {
namespace scene_internal {
namespace {

enum class Kind { file, mesh, name, number, integer, flag, box, selection, transform, stroke, name_pair };

struct Field {
  const char* key;
  Kind kind;
  bool required;
  long lo = 0, hi = 0;  // integer fields' range
};

struct Op {
  const char* name;
  std::vector<Field> fields;
};

// Every op and the fields it takes. "as" of load, move and align is optional (the file's stem,
// the mesh moved); the others name a new mesh and need it.
const std::vector<Op>& ops() {
  static const std::vector<Op> table{
      {"load", {{"file", Kind::file, true}, {"as", Kind::name, false}}},
      {"move", {{"mesh", Kind::mesh, true}, {"transform", Kind::transform, true}, {"as", Kind::name, false}}},
      {"align",
       {{"mesh", Kind::mesh, true},
        {"to", Kind::mesh, true},
        {"scale", Kind::flag, false},
        {"part_to", Kind::selection, false},
        {"part", Kind::selection, false},
        {"as", Kind::name, false}}},
      {"compose",
       {{"a", Kind::mesh, true},
        {"b", Kind::mesh, true},
        {"volume", Kind::box, false},
        {"resolution", Kind::integer, false, 0, 4096},
        {"keep_a", Kind::selection, true},
        {"keep_b", Kind::selection, true},
        {"as", Kind::name, true}}},
      {"snap",
       {{"a", Kind::mesh, true},
        {"b", Kind::mesh, true},
        {"elasticity", Kind::number, false},
        {"iterations", Kind::integer, false, 1, 1000},
        {"as", Kind::name, true}}},
      {"cut",
       {{"mesh", Kind::mesh, true},
        {"stroke", Kind::stroke, true},
        {"width", Kind::integer, false, 1, 1000},
        {"as", Kind::name_pair, true}}},
      {"deform",
       {{"mesh", Kind::mesh, true},
        {"keep_fixed", Kind::selection, true},
        {"keep_moved", Kind::selection, true},
        {"move", Kind::transform, true},
        {"as", Kind::name, true}}},
      {"fill",
       {{"mesh", Kind::mesh, true}, {"database", Kind::file, true}, {"box", Kind::box, true}, {"as", Kind::name, true}}},
      {"restore",
       {{"mesh", Kind::mesh, true}, {"database", Kind::file, true}, {"box", Kind::box, true}, {"as", Kind::name, true}}},
      {"save", {{"mesh", Kind::mesh, true}, {"file", Kind::file, true}}}};
  return table;
}

void check_field(const Fields& f, const Field& field, std::set<std::string>& names) {
  const char* key = field.key;
  if (!f.has(key)) {
    if (field.required) f.fail(std::string("needs \"") + key + "\"");
    return;
  }
  switch (field.kind) {
    case Kind::file:
      if (f.text(key).empty()) f.fail(std::string("\"") + key + "\" is empty");
      break;
    case Kind::mesh:
      if (const std::string n = f.text(key); !names.count(n))
        f.fail("no mesh named '" + (n.size() > 40 ? n.substr(0, 40) + "..." : n) +
               "' (load or make it in an earlier step)");
      break;
    case Kind::name:
      if (f.text(key).empty()) f.fail(std::string("\"") + key + "\" is an empty name");
      break;
    case Kind::number:
      if (!std::isfinite(f.number(key, 0))) f.fail(std::string("\"") + key + "\" must be a finite number");
      break;
    case Kind::integer: f.integer(key, 0, field.lo, field.hi); break;
    case Kind::flag: f.flag(key); break;
    case Kind::box: f.box(key); break;
    case Kind::selection:
      for (const std::string& text : f.selection_texts(key)) {
        // A face list is read when the step runs; its syntax is checked here.
        // (trimmed as parse_selection trims, so that no face list is opened here)
        const std::string_view t = internal::trim(text);
        if (t.substr(0, 6) == "faces:") {
          if (internal::trim(t.substr(6)).empty()) f.fail(std::string("\"") + key + "\": 'faces:' needs a file name");
          continue;
        }
        try {
          parse_selection(text);
        } catch (const Error& e) {
          f.fail(std::string("\"") + key + "\": " + e.what());
        }
      }
      break;
    case Kind::transform:
      try {
        parse_transform(f.text(key));
      } catch (const Error& e) {
        f.fail(std::string("\"") + key + "\": " + e.what());
      }
      break;
    case Kind::stroke: f.stroke(key); break;
    case Kind::name_pair: f.name_pair(key); break;
  }
}

}  // namespace

void check_scene(const Json& scene) {
  if (!scene.is_object() || !scene.contains("steps") || !scene["steps"].is_array())
    throw Error(ErrorCategory::invalid_argument, "the scene has no \"steps\" array",
                "write {\"steps\": [{\"op\": \"load\", ...}, ...]}");
  std::set<std::string> names;  // the meshes made so far
  for (std::size_t i = 0; i < scene["steps"].size(); ++i) {
    const Json& j = scene["steps"][i];
    if (!j.is_object())
      throw Error(ErrorCategory::invalid_argument, "step " + std::to_string(i + 1) + ": not an object",
                  "each step is {\"op\": ..., fields}");
    const std::string op = j.contains("op") && j["op"].is_string() ? j["op"].get<std::string>() : "";
    const Fields f{j, step_label(i + 1, op)};
    if (op.empty()) f.fail("needs \"op\" (a string)");
    const auto it = std::find_if(ops().begin(), ops().end(), [&](const Op& o) { return op == o.name; });
    if (it == ops().end()) {
      std::string list;
      for (const Op& o : ops()) list += (list.empty() ? "" : ", ") + std::string(o.name);
      f.fail("unknown op (the ops are " + list + ")");
    }
    // Every field must be one the op reads: a misspelt one ("resolutoin") would otherwise be
    // ignored and its default used without a word.
    for (const auto& item : j.items()) {
      const std::string& key = item.key();
      if (key == "op") continue;
      if (std::none_of(it->fields.begin(), it->fields.end(), [&](const Field& x) { return key == x.key; })) {
        std::string list;
        for (const Field& x : it->fields) list += (list.empty() ? "" : ", ") + std::string(x.key);
        f.fail("unknown field \"" + (key.size() > 40 ? key.substr(0, 40) + "..." : key) + "\" (" + op +
               " takes: " + list + ")");
      }
    }
    for (const Field& field : it->fields) check_field(f, field, names);
    // The names the step makes.
    if (op == "cut") {
      const auto [first, second] = f.name_pair("as");
      names.insert(first), names.insert(second);
    } else if (op == "load") {
      names.insert(f.text_or("as", std::filesystem::path(f.text("file")).stem().string()));
    } else if (op != "save") {
      names.insert(f.text_or("as", f.has("mesh") ? f.text("mesh") : ""));
    }
  }
}

Json parse_scene(const std::string& text) {
  Json scene;
  try {
    scene = Json::parse(text);
  } catch (const Json::exception& e) {
    throw Error(ErrorCategory::invalid_argument, std::string("the scene is not valid JSON: ") + e.what(),
                "check the file with a JSON validator");
  }
  check_scene(scene);
  return scene;
}

}  // namespace scene_internal

void check_scene_text(const std::string& text) { scene_internal::parse_scene(text); }

}  // namespace graft
