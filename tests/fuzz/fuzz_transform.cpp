// SPDX-License-Identifier: GPL-3.0-or-later
// Fuzz target: parse_transform. A text either parses or is refused with graft::Error; what
// parses is an invertible affine map with finite entries (parse_transform's contract).
#include <graft/core/error.h>
#include <graft/core/transform.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  graft::Transform t;
  try {
    t = graft::parse_transform(text);
  } catch (const graft::Error&) {
    return 0;
  }
  for (double x : t.matrix())
    if (!std::isfinite(x)) {
      std::fprintf(stderr, "'%s' parsed to a transform with a non-finite entry\n", text.c_str());
      std::abort();
    }
  return 0;
}
