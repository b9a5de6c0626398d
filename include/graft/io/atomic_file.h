// SPDX-License-Identifier: GPL-3.0-or-later
// Writing files so that a reader never sees half of one, and inputs are never overwritten.
#pragma once

#include <graft/core/error.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include <signal.h>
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

namespace internal {

/// The temporary files being written or staged, for the signal handler to remove: a fixed
/// table (no allocation, no lock: a handler may read it at any moment). A slot's state is 0
/// free, 2 being filled, 1 holding a path.
struct TemporarySlot {
  std::atomic<int> state{0};
  char path[4096] = {};
};
inline constexpr std::size_t kTemporarySlots = 256;
inline TemporarySlot temporary_slots[kTemporarySlots];

/// Records `p` as a temporary file; returns its slot, or -1 when the table is full or the path
/// too long (then only a signal would leave it behind, under its temporary name).
inline int register_temporary(const std::filesystem::path& p) noexcept {
  const std::string& s = p.native();
  if (s.size() >= sizeof(TemporarySlot::path)) return -1;
  for (std::size_t i = 0; i < kTemporarySlots; ++i) {
    int free = 0;
    if (!temporary_slots[i].state.compare_exchange_strong(free, 2, std::memory_order_acquire)) continue;
    std::memcpy(temporary_slots[i].path, s.c_str(), s.size() + 1);
    temporary_slots[i].state.store(1, std::memory_order_release);
    return static_cast<int>(i);
  }
  return -1;
}

inline void unregister_temporary(int slot) noexcept {
  if (slot >= 0) temporary_slots[slot].state.store(0, std::memory_order_release);
}

/// The handler: unlinks every recorded temporary (unlink is async-signal-safe), then lets the
/// signal do what it would have done.
extern "C" inline void remove_temporaries_and_reraise(int sig) {
  for (std::size_t i = 0; i < kTemporarySlots; ++i)
    if (temporary_slots[i].state.load(std::memory_order_acquire) == 1) ::unlink(temporary_slots[i].path);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

/// A temporary file's life: recorded for the signal handler while it exists, removed (and
/// forgotten) when the guard ends unless release() handed it on.
class TemporaryFile {
 public:
  explicit TemporaryFile(std::filesystem::path p) : path_(std::move(p)), slot_(register_temporary(path_)) {}
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;
  TemporaryFile(TemporaryFile&& o) noexcept : path_(std::move(o.path_)), slot_(o.slot_), owned_(o.owned_) {
    o.owned_ = false;
    o.slot_ = -1;
  }
  /// Removes the file this one held, then takes `o`'s.
  TemporaryFile& operator=(TemporaryFile&& o) noexcept {
    if (this != &o) {
      discard();
      path_ = std::move(o.path_), slot_ = o.slot_, owned_ = o.owned_;
      o.owned_ = false;
      o.slot_ = -1;
    }
    return *this;
  }
  ~TemporaryFile() { discard(); }
  const std::filesystem::path& path() const noexcept { return path_; }
  /// Removes the file (if still owned) and forgets it.
  void discard() noexcept {
    if (owned_) {
      std::error_code e;
      std::filesystem::remove(path_, e);
    }
    forget();
  }
  /// The file was renamed into place: nothing to remove any more.
  void forget() noexcept {
    owned_ = false;
    unregister_temporary(slot_);
    slot_ = -1;
  }

 private:
  std::filesystem::path path_;
  int slot_ = -1;
  bool owned_ = true;
};

}  // namespace internal

/// Installs handlers for SIGINT, SIGTERM, SIGHUP and SIGPIPE that remove the temporary files of
/// write_file_atomically() and of every OutputBatch, then end the process as the signal would
/// have. A signal whose handling the program already changed (ignored, or a handler of its own)
/// is left alone. Call it once, early (the `graft` command does); without it a signal leaves at
/// most files named `.NAME.graft-tmp-PID-N`, never a half-written NAME. A SIGKILL cannot be
/// handled: it too leaves only such temporaries. Not thread-safe against other changes of
/// these signals' handlers.
inline void remove_temporaries_on_signals() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) != 0) continue;
    if ((old.sa_flags & SA_SIGINFO) || old.sa_handler != SIG_DFL) continue;  // someone else's choice
    struct sigaction now {};
    now.sa_handler = internal::remove_temporaries_and_reraise;
    sigemptyset(&now.sa_mask);
    now.sa_flags = 0;
    ::sigaction(sig, &now, nullptr);
  }
}

/// A set of outputs committed together. While a batch is alive on a thread (the innermost one,
/// when they nest), write_file_atomically() on that thread writes each file in full into its
/// temporary and stages it here instead of renaming it into place; commit() then renames every
/// staged file, in the order they were staged. A batch destroyed without commit() removes its
/// temporaries: the command that failed half-way leaves no output and no existing file changed.
/// A path staged twice keeps the later content (in the earlier one's place in the order).
///
/// commit() can still fail between two renames (the folder removed meanwhile): it then throws
/// Error(io), the files renamed so far stay, the rest are removed. Not thread-safe: one thread
/// uses a batch.
class OutputBatch {
 public:
  OutputBatch() : previous_(current_()) { current_() = this; }
  OutputBatch(const OutputBatch&) = delete;
  OutputBatch& operator=(const OutputBatch&) = delete;
  ~OutputBatch() {
    if (current_() == this) current_() = previous_;
  }

  /// The innermost live batch of the calling thread, or nullptr.
  static OutputBatch* current() noexcept { return current_(); }

  /// The temporary holding what was staged for `path`, when something was: a later step of
  /// the same command (a scene that saves a file, then loads it) reads it from there.
  std::optional<std::filesystem::path> staged(const std::filesystem::path& path) const {
    for (const Entry& e : entries_)
      if (same_file(e.target, path)) return e.temp.path();
    return std::nullopt;
  }

  /// How many files are staged.
  std::size_t size() const noexcept { return entries_.size(); }

  /// Renames every staged file into place (see the class comment). The batch is empty after.
  void commit() {
    std::vector<Entry> entries = std::move(entries_);
    entries_.clear();
    for (Entry& e : entries) {
      std::error_code ec;
      std::filesystem::rename(e.temp.path(), e.target, ec);
      if (ec)
        throw Error(ErrorCategory::io,
                    "'" + e.target.string() + "': cannot move the finished file into place (" + ec.message() + ")",
                    "check that the output path is writable");
      e.temp.forget();
    }
  }

  /// Removes every staged file now (as the destructor would).
  void discard() noexcept { entries_.clear(); }

  /// Stages `temp` (written in full) to become `target` on commit(). Used by write_file_atomically().
  void stage(const std::filesystem::path& target, internal::TemporaryFile temp) {
    for (Entry& e : entries_)
      if (same_file(e.target, target)) {
        e.temp = std::move(temp);
        return;
      }
    entries_.push_back(Entry{target, std::move(temp)});
  }

 private:
  struct Entry {
    std::filesystem::path target;
    internal::TemporaryFile temp;
  };
  static OutputBatch*& current_() noexcept {
    thread_local OutputBatch* batch = nullptr;
    return batch;
  }
  OutputBatch* previous_;
  std::vector<Entry> entries_;
};

/// Writes a file through a temporary file in the same folder, renamed over `path` only when
/// `write` returned normally and every byte reached the disk. On any failure (the callback
/// throws, the disk is full, the folder is not writable) the temporary file is removed, an
/// existing file at `path` is left as it was, and graft::Error (io) is thrown, naming `path`.
/// While an OutputBatch is alive on the calling thread the finished temporary is staged in it
/// and renamed by its commit() instead. The temporary is named `.NAME.graft-tmp-PID-N`; with
/// remove_temporaries_on_signals() installed, SIGINT/SIGTERM/SIGHUP/SIGPIPE remove it.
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
  internal::TemporaryFile tmp(dir / ("." + path.filename().string() + ".graft-tmp-" + std::to_string(::getpid()) +
                                     "-" + std::to_string(counter++)));
  {
    std::ofstream os(tmp.path(),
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
  if (OutputBatch* batch = OutputBatch::current()) {
    batch->stage(path, std::move(tmp));
    return;
  }
  fs::rename(tmp.path(), path, ec);
  if (ec)
    throw Error(ErrorCategory::io,
                "'" + path.string() + "': cannot move the finished file into place (" + ec.message() + ")",
                "check that the output path is writable");
  tmp.forget();
}

}  // namespace graft::io
