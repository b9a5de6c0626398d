// SPDX-License-Identifier: GPL-3.0-or-later
// Shared pieces of the graft command: the progress bar, JSON output, reading with messages.
#pragma once

#include <graft/composition/compose.h>
#include <graft/core/progress.h>
#include <graft/core/mesh_report.h>
#include <graft/io/read_mesh.h>
#include <graft/io/write_mesh.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace graft::cli {

using Json = nlohmann::ordered_json;

/// Option checks with a plain message: a number greater than 0 (positive()) or at least 0
/// (non_negative()); NaN, text and infinities are refused too.
CLI::Validator positive();
CLI::Validator non_negative();

/// A progress bar on stderr when stderr is a terminal; nothing when it is piped or a file.
ProgressCallback terminal_progress();

/// Writes `j` to `path` atomically (refusing to write over one of `inputs`).
void write_json(const std::string& path, const Json& j, const std::vector<std::filesystem::path>& inputs);

/// The report as JSON fields, in a fixed order (also used for the `key: value` text).
Json report_json(const MeshReport& report);
Json read_report_json(const ReadReport& report);

/// A composition's result as JSON fields (graft compose's --json, and the compose step of
/// fill-hole, restore and deform).
Json compose_json(const ComposeResult& r);

/// Prints an object's scalar fields as `key: value` lines (arrays joined by spaces).
void print_fields(const Json& j);

/// The `--json FILE` option every subcommand has.
void add_json_option(CLI::App* cmd, std::string& path);

/// Exit status 1, as every subcommand's help says it.
inline const std::string bad_input =
    "bad input (a file that cannot be read or written, a bad option); one line on stderr says what was wrong";

/// Ends the subcommand's help with its exit statuses: `before` (if any), a blank line, then
/// "Exit status:" and one line per status, "  N  meaning". tests/check_status_coverage.cmake
/// reads these lines from `graft SUBCOMMAND --help`: every status listed there needs a test.
void exit_statuses(CLI::App* cmd, const std::vector<std::pair<int, std::string>>& statuses,
                   const std::string& before = {});

/// Throws Error(io) when one of the (non-empty) outputs is one of the inputs, two name the same
/// file, one is a folder or its folder does not exist (io::check_outputs_writable): checked
/// before any work is done, so that nothing is written when one output is refused.
void check_outputs(const std::vector<std::string>& outputs, const std::vector<std::filesystem::path>& inputs);

/// Writes two meshes, both or neither: when the second fails, the first is removed again.
void write_both(const std::string& path_1, const SurfaceMesh& mesh_1, const std::string& path_2,
                const SurfaceMesh& mesh_2, const WriteOptions& options);

/// A mesh read from a file, with what reading did.
struct LoadedMesh {
  std::filesystem::path path;
  SurfaceMesh mesh;
  ReadReport read;
};
LoadedMesh load(const std::string& path);

/// Registration of the subcommands; each returns the process exit status through `status`.
void add_info(CLI::App& app, int& status);
void add_render(CLI::App& app, int& status);
void add_select(CLI::App& app, int& status);
void add_transform(CLI::App& app, int& status);
void add_align(CLI::App& app, int& status);
void add_compose(CLI::App& app, int& status);
void add_cut(CLI::App& app, int& status);
void add_snap(CLI::App& app, int& status);
void add_fill_hole(CLI::App& app, int& status);
void add_restore(CLI::App& app, int& status);
void add_deform(CLI::App& app, int& status);
void add_run(CLI::App& app, int& status);

}  // namespace graft::cli
