// SPDX-License-Identifier: GPL-3.0-or-later
// graft: the one exception type of the library.
//
// graft keeps three kinds of failure apart:
//  1. input that breaks a function's contract (a missing file, NaN coordinates, an empty
//     selection, a request over the memory budget) throws graft::Error;
//  2. an expected outcome (the parts do not overlap, ICP did not converge) is a status in the
//     function's result struct, never an exception;
//  3. nothing else: no abort, no assert that fires in a release build, no silent garbage.
//
// An Error carries a category (for programs that react to it), the problem (what was wrong,
// naming the file or argument) and a hint (what the user can do about it). what() joins both.
#pragma once

#include <stdexcept>
#include <string>

namespace graft {

/// What kind of contract was broken. Stable: programs may switch on it.
enum class ErrorCategory {
  invalid_argument,  ///< a malformed option, selection string, transform string, ...
  io,                ///< a file could not be opened, read, parsed or written
  invalid_mesh,      ///< the mesh is not what the function needs (not triangles, not closed, ...)
  empty_selection,   ///< a face selection selected nothing
  resource_limit,    ///< the request would exceed a memory or size budget
  cancelled,         ///< the progress callback asked to stop (functions without a status)
  internal           ///< a bug in graft: please report it
};

/// A short lower-case name for a category ("io", "invalid_mesh", ...).
inline const char* to_string(ErrorCategory c) noexcept {
  switch (c) {
    case ErrorCategory::invalid_argument:
      return "invalid_argument";
    case ErrorCategory::io:
      return "io";
    case ErrorCategory::invalid_mesh:
      return "invalid_mesh";
    case ErrorCategory::empty_selection:
      return "empty_selection";
    case ErrorCategory::resource_limit:
      return "resource_limit";
    case ErrorCategory::cancelled:
      return "cancelled";
    case ErrorCategory::internal:
      return "internal";
  }
  return "unknown";
}

/// The exception graft throws when its input breaks a documented contract.
///
/// `problem` says what was wrong (and names the file or argument); `hint` says what to do.
/// `what()` is "problem; hint" (or just the problem when there is no hint), one line.
class Error : public std::runtime_error {
 public:
  Error(ErrorCategory category, const std::string& problem, const std::string& hint = {})
      : std::runtime_error(hint.empty() ? problem : problem + "; " + hint),
        category_(category),
        problem_(problem),
        hint_(hint) {}

  ErrorCategory category() const noexcept { return category_; }
  const std::string& problem() const noexcept { return problem_; }
  const std::string& hint() const noexcept { return hint_; }

 private:
  ErrorCategory category_;
  std::string problem_;
  std::string hint_;
};

}  // namespace graft
