// SPDX-License-Identifier: GPL-3.0-or-later
// Multi-step scenes (composition paper, Fig. 10): a JSON file of steps whose meshes feed later
// steps, run in order.
//
// Declarations; the definitions are in src/applications/scene.cpp (graft::instances).
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace graft {

/// What one step did.
struct SceneStep {
  std::size_t index = 0;  ///< 1-based, in the file's order
  std::string op;         ///< "load", "compose", ...
  std::string name;       ///< the mesh it made or changed ("as", or the mesh it moved)
  bool ok = true;
  /// The step made its result but it breaks the operation's guarantee (compose's open_seam or
  /// self_intersecting, repair's flawed): the result is kept under its name and the scene goes on.
  bool flawed = false;
  std::string status;                ///< the operation's own status ("composed", "snapped", "repaired", "ok", ...)
  std::string message;               ///< why it failed, naming the step
  std::vector<std::string> details;  ///< "key: value" lines (faces, model chosen, scores, ...)
  std::vector<std::string> wrote;    ///< files it wrote
  double ms = 0;
};

/// What run_scene() did: the steps run, up to and including the first that failed.
struct SceneReport {
  bool ok = true;
  bool flawed = false;  ///< a step's result breaks its guarantee (the first such step's message)
  std::vector<SceneStep> steps;
  std::string message;  ///< of the failing step, or of the first flawed one
  double ms = 0;
};

/// Runs a scene file (JSON). The file is an object with a "steps" array; each step is an object
/// with an "op" and the fields below. Meshes are kept by name; a step's "as" names its result
/// (for move and align, the default is the mesh moved). Paths are relative to the scene
/// file's folder. Selections use the command line's syntax (box:..., sphere:..., faces:...,
/// segment:...), or are a list of such (their union), and are resolved on the mesh as it is at
/// that step; transforms too
/// (translate:..., rotate:...).
///
///   {"op": "load",    "file": F, "as": N}
///   {"op": "move",    "mesh": N, "transform": T [, "as": M]}
///   {"op": "align",   "mesh": N, "to": M, "part": SEL, "part_to": SEL [, "scale": bool] [, "as"]}
///   {"op": "compose", "a": N, "b": M, "keep_a": SEL, "keep_b": SEL [, "volume": [6 numbers]]
///                     [, "resolution": n], "as": R}
///   {"op": "snap",    "a": N, "b": M [, "elasticity": k] [, "iterations": t], "as": R}
///   {"op": "cut",     "mesh": N, "stroke": [[x, y, z], ...] [, "width": w], "as": [R1, R2]}
///   {"op": "deform",  "mesh": N, "keep_fixed": SEL, "keep_moved": SEL, "move": T, "as": R}
///   {"op": "fill" | "restore", "mesh": N, "box": [6 numbers], "database": FOLDER, "as": R}
///   {"op": "save",    "mesh": N, "file": F}
///
/// The whole scene is checked before any step runs (check_scene_text): a scene that is not
/// JSON, an unknown op, a field an op does not take (a misspelt "resolutoin"), a missing or
/// mistyped field, a selection or transform that does not parse, or a mesh name no earlier
/// step makes throws Error(invalid_argument) naming the step and the field, and nothing runs.
/// A step that fails as it runs (a file that cannot be read, a graft::Error, or an operation whose
/// status is not success: no overlap, not snapped, ...) stops the scene: the report's last
/// step says why, naming the step by number and op. Files written by earlier save steps stay
/// (each is written atomically; a save never writes over a file the scene read: the scene
/// file, loaded meshes, face lists, database folders' files). A fill or restore step writes
/// its database's cache (DIR/.graft-database.cache) when it is missing or stale. `on_step`,
/// when set, is called after each step (for printing progress).
/// Throws Error(io) when the file cannot be read and Error(invalid_argument) when the check
/// fails: then nothing is run. Deterministic, as each operation is.
SceneReport run_scene(const std::filesystem::path& scene_file,
                      const std::function<void(const SceneStep&)>& on_step = {});

/// Checks a scene given as text without running it or reading any file (run_scene's check,
/// above); throws Error(invalid_argument) naming the first bad step and field. O(size of the text).
void check_scene_text(const std::string& json);

/// The same for a scene given as text, with paths relative to `folder`.
SceneReport run_scene_text(const std::string& json, const std::filesystem::path& folder,
                           const std::function<void(const SceneStep&)>& on_step = {});

}  // namespace graft
