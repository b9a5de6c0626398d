// SPDX-License-Identifier: GPL-3.0-or-later
// Writing files so that a reader never sees half of one, and inputs are never overwritten.
#pragma once

#include <graft/core/error.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

namespace graft::io {

/// Whether two paths name the same file: equal after normalisation, or both exist and
/// `std::filesystem::equivalent` says so (hard links, symlinks, `./a` vs `a`).
inline bool same_file(const std::filesystem::path& a, const std::filesystem::path& b) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::absolute(a, ec).lexically_normal() == fs::absolute(b, ec).lexically_normal()) return true;
  return fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec);
}

/// Throws graft::Error (io) when `output` names the same file as one of `inputs` (same_file).
inline void check_not_an_input(const std::filesystem::path& output, const std::vector<std::filesystem::path>& inputs) {
  for (const std::filesystem::path& in : inputs)
    if (same_file(output, in))
      throw Error(ErrorCategory::io,
                  "'" + output.string() + "': refusing to write over the input file '" + in.string() + "'",
                  "choose another output path");
}

/// Throws graft::Error (io) when `path` is a folder or its folder does not exist; returns the
/// folder.
inline std::filesystem::path check_writable_place(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec))
    throw Error(ErrorCategory::io, "'" + path.string() + "' is a folder, not a file",
                "give a file name for the output");
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec))
    throw Error(ErrorCategory::io, "'" + path.string() + "': the folder '" + dir.string() + "' does not exist",
                "create the folder first or choose another output path");
  return dir;
}

/// Throws graft::Error (io) unless every non-empty path of `outputs` can be written by
/// write_file_atomically() as far as can be told before any work is done: no two name the same
/// file (as check_not_an_input compares them), none is an input, none is a folder, and each
/// one's folder exists. A command calls it before it computes anything, so that a bad path
/// costs no work and leaves nothing behind (a mesh written, then its --json refused).
/// O(outputs^2 + outputs * inputs) path comparisons.
inline void check_outputs_writable(const std::vector<std::filesystem::path>& outputs,
                                   const std::vector<std::filesystem::path>& inputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const std::filesystem::path& out = outputs[i];
    if (out.empty()) continue;
    check_not_an_input(out, inputs);
    for (std::size_t j = 0; j < i; ++j)
      if (!outputs[j].empty() && same_file(out, outputs[j]))
        throw Error(ErrorCategory::io, "'" + out.string() + "' is named as two outputs of one command",
                    "give each output a path of its own");
    check_writable_place(out);
  }
}

/// Writes a file through a temporary file in the same folder, renamed over `path` only when
/// `write` returned normally and every byte reached the disk. On any failure (the callback
/// throws, the disk is full, the folder is not writable) the temporary file is removed, an
/// existing file at `path` is left as it was, and graft::Error (io) is thrown, naming `path`.
///
/// `inputs` are the files the caller read: writing over one of them is refused (see
/// check_not_an_input). `binary` opens the stream in binary mode.
/// Thread-safe for distinct paths. Complexity: that of `write`, plus one rename.
inline void write_file_atomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write,
                                  const std::vector<std::filesystem::path>& inputs = {}, bool binary = false) {
  namespace fs = std::filesystem;
  check_not_an_input(path, inputs);
  std::error_code ec;
  const fs::path dir = check_writable_place(path);

  static std::atomic<unsigned> counter{0};
  const fs::path tmp = dir / ("." + path.filename().string() + ".graft-tmp-" + std::to_string(::getpid()) + "-" +
                              std::to_string(counter++));
  struct Remover {
    const fs::path& p;
    bool armed = true;
    ~Remover() {
      if (armed) {
        std::error_code e;
        fs::remove(p, e);
      }
    }
  } remover{tmp};

  {
    std::ofstream os(tmp,
                     binary ? std::ios::out | std::ios::binary | std::ios::trunc : std::ios::out | std::ios::trunc);
    if (!os)
      throw Error(
          ErrorCategory::io,
          "'" + path.string() + "': cannot create a file in '" + dir.string() + "' (" + std::strerror(errno) + ")",
          "check that the folder is writable");
    write(os);
    os.flush();
    if (!os)
      throw Error(ErrorCategory::io, "'" + path.string() + "': writing failed (" + std::strerror(errno) + ")",
                  "check the free disk space");
  }
  fs::rename(tmp, path, ec);
  if (ec)
    throw Error(ErrorCategory::io,
                "'" + path.string() + "': cannot move the finished file into place (" + ec.message() + ")",
                "check that the output path is writable");
  remover.armed = false;
}

}  // namespace graft::io
