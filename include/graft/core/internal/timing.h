// SPDX-License-Identifier: GPL-3.0-or-later
// Stage timings for result structs (internal).
#pragma once

#include <chrono>

namespace graft::internal {

// Milliseconds since t.
inline double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace graft::internal
