// SPDX-License-Identifier: GPL-3.0-or-later
// A scene step's fields, read with messages that name the step and the field: shared by the
// scene's checker (scene_check.cpp, before anything runs) and its runner (scene.cpp).
// Private to src/.
#pragma once

#include <graft/core/error.h>

#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace graft::scene_internal {

using Json = nlohmann::json;

struct Fields {
  const Json& j;
  std::string where;  // "step 3 (compose)"

  [[noreturn]] void fail(const std::string& what) const {
    throw Error(ErrorCategory::invalid_argument, where + ": " + what, "see graft run --help for the scene format");
  }
  bool has(const char* key) const { return j.contains(key); }
  std::string text(const char* key) const {
    if (!j.contains(key)) fail(std::string("needs \"") + key + "\"");
    if (!j[key].is_string()) fail(std::string("\"") + key + "\" must be a string");
    return j[key].get<std::string>();
  }
  std::string text_or(const char* key, const std::string& fallback) const { return has(key) ? text(key) : fallback; }
  double number(const char* key, double fallback) const {
    if (!has(key)) return fallback;
    if (!j[key].is_number()) fail(std::string("\"") + key + "\" must be a number");
    return j[key].get<double>();
  }
  long integer(const char* key, long fallback, long lo, long hi) const {
    const double v = number(key, static_cast<double>(fallback));
    if (!(v >= lo && v <= hi) || v != std::floor(v))
      fail(std::string("\"") + key + "\" must be a whole number in " + std::to_string(lo) + ".." + std::to_string(hi));
    return static_cast<long>(v);
  }
  bool flag(const char* key) const {
    if (!has(key)) return false;
    if (!j[key].is_boolean()) fail(std::string("\"") + key + "\" must be true or false");
    return j[key].get<bool>();
  }
  std::array<double, 6> box(const char* key) const {
    if (!has(key)) fail(std::string("needs \"") + key + "\" (6 numbers: x0, y0, z0, x1, y1, z1)");
    const Json& b = j[key];
    if (!b.is_array() || b.size() != 6) fail(std::string("\"") + key + "\" must be 6 numbers: x0, y0, z0, x1, y1, z1");
    std::array<double, 6> r{};
    for (std::size_t i = 0; i < 6; ++i) {
      if (!b[i].is_number()) fail(std::string("\"") + key + "\" must be 6 numbers");
      r[i] = b[i].get<double>();
    }
    return r;
  }
  /// A selection's texts: one string, or a list of strings (their union).
  std::vector<std::string> selection_texts(const char* key) const {
    if (!has(key)) fail(std::string("needs \"") + key + "\"");
    std::vector<std::string> texts;
    if (!j[key].is_array()) return {text(key)};
    for (const auto& t : j[key]) {
      if (!t.is_string()) fail(std::string("\"") + key + "\" must be a selection or a list of selections");
      texts.push_back(t.get<std::string>());
    }
    if (texts.empty()) fail(std::string("\"") + key + "\" is an empty list of selections");
    return texts;
  }
  /// The stroke of a cut: a list of [x, y, z].
  std::vector<std::array<double, 3>> stroke(const char* key) const {
    if (!has(key) || !j[key].is_array()) fail(std::string("needs \"") + key + "\": [[x, y, z], ...]");
    std::vector<std::array<double, 3>> points;
    for (const auto& p : j[key]) {
      if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() || !p[2].is_number())
        fail(std::string("\"") + key + "\" points must be [x, y, z]");
      points.push_back({p[0].get<double>(), p[1].get<double>(), p[2].get<double>()});
    }
    return points;
  }
  /// Two names (a cut's two parts).
  std::pair<std::string, std::string> name_pair(const char* key) const {
    if (!has(key) || !j[key].is_array() || j[key].size() != 2 || !j[key][0].is_string() || !j[key][1].is_string())
      fail(std::string("needs \"") + key + "\": [name of part 1, name of part 2]");
    return {j[key][0].get<std::string>(), j[key][1].get<std::string>()};
  }
};

/// "step N (op)", the op cut short when long.
inline std::string step_label(std::size_t index, const std::string& op) {
  const std::string shown = op.size() > 40 ? op.substr(0, 40) + "..." : op;
  return "step " + std::to_string(index) + " (" + (shown.empty() ? "?" : shown) + ")";
}

/// Checks a parsed scene whole (check_scene_text in scene.h); throws Error(invalid_argument).
void check_scene(const Json& scene);

/// Parses a scene's text and checks it (check_scene); throws Error(invalid_argument).
Json parse_scene(const std::string& text);

}  // namespace graft::scene_internal
