// SPDX-License-Identifier: GPL-3.0-or-later
// Progress reporting and cancellation: one callback type for every long operation.
#pragma once

#include <graft/core/error.h>

#include <algorithm>
#include <functional>
#include <string>
#include <string_view>

namespace graft {

/// Called by long operations with the name of the current stage ("rasterize", "sdf", ...) and
/// the fraction of that stage done, in [0, 1]. Return `true` to go on, `false` to cancel.
///
/// The callback is called from the calling thread only (never from worker threads), at most
/// about a hundred times per stage, and always with fraction 1 when a stage ends. It must not
/// throw. An empty std::function means "no progress, never cancel".
using ProgressCallback = std::function<bool(std::string_view stage, double fraction)>;

/// Wraps a ProgressCallback for one operation: throttles the calls and remembers a cancel.
///
/// Operations with a result struct turn a cancel into a `cancelled` status; operations that
/// return a plain value call `throw_if_cancelled()`, which throws Error(cancelled).
///
/// It keeps the callback's contract for the operation: a stage that ends below 1 (a loop that
/// converges early, a stage reported only at its start) is closed with fraction 1 when the
/// next stage begins, by `end_stage()`, or when the Progress goes out of scope (unless the
/// callback has cancelled).
class Progress {
 public:
  explicit Progress(ProgressCallback callback = {}) : callback_(std::move(callback)) {}
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  ~Progress() {
    try {
      end_stage();
    } catch (...) {  // the callback must not throw; a destructor does not pass it on
    }
  }

  /// Reports `fraction` of `stage`. Returns false once the callback has asked to cancel
  /// (and from then on, without calling it again).
  bool report(std::string_view stage, double fraction) {
    if (cancelled_) return false;
    if (!callback_) return true;
    fraction = std::clamp(fraction, 0.0, 1.0);
    if (stage != stage_) {
      if (!end_stage()) return false;
      stage_ = std::string(stage);
      last_ = -1.0;
    }
    if (fraction < 1.0 && fraction - last_ < 0.01) return true;
    last_ = fraction;
    if (!callback_(stage, fraction)) cancelled_ = true;
    return !cancelled_;
  }

  /// Ends the current stage: reports it with fraction 1 unless its last report was 1. Returns
  /// false once the callback has asked to cancel.
  bool end_stage() {
    if (cancelled_) return false;
    if (!callback_ || stage_.empty() || last_ >= 1.0) return true;
    last_ = 1.0;
    if (!callback_(stage_, 1.0)) cancelled_ = true;
    return !cancelled_;
  }

  /// True when the callback has asked to cancel.
  bool cancelled() const noexcept { return cancelled_; }

  /// Throws Error(cancelled) naming `what` when the callback has asked to cancel.
  void throw_if_cancelled(std::string_view what) const {
    if (cancelled_) throw Error(ErrorCategory::cancelled, std::string(what) + " was cancelled");
  }

 private:
  ProgressCallback callback_;
  std::string stage_;
  double last_ = -1.0;
  bool cancelled_ = false;
};

}  // namespace graft
