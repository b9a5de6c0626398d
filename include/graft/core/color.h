// SPDX-License-Identifier: GPL-3.0-or-later
// An 8-bit RGB colour, for per-face colours in files and pictures.
#pragma once

#include <cstdint>

namespace graft {

/// An sRGB colour with 8 bits per channel.
struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb& a, const Rgb& b) { return a.r == b.r && a.g == b.g && a.b == b.b; }
  friend bool operator!=(const Rgb& a, const Rgb& b) { return !(a == b); }
};

}  // namespace graft
