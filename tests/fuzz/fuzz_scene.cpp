// SPDX-License-Identifier: GPL-3.0-or-later
// Fuzz target: check_scene_text. A text is either a scene that passes the check or is refused
// with graft::Error; it reads no file and runs nothing.
#include <graft/applications/scene.h>
#include <graft/core/error.h>

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    graft::check_scene_text(text);
  } catch (const graft::Error&) {
  }
  return 0;
}
