// SPDX-License-Identifier: GPL-3.0-or-later
// Fuzz target: parse_selection. A text either parses or is refused with graft::Error, and what
// parses prints (to_string) as a selection that parses again to the same kind. Face lists
// ("faces:FILE") are not tried: they name a file to read.
#include <graft/core/error.h>
#include <graft/core/selection.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (text.find("faces") != std::string::npos) return 0;
  graft::Selection s;
  try {
    s = graft::parse_selection(text);
  } catch (const graft::Error&) {
    return 0;
  }
  try {
    const graft::Selection again = graft::parse_selection(graft::to_string(s));
    if (again.index() != s.index()) {
      std::fprintf(stderr, "'%s' printed as '%s' parses as another kind\n", text.c_str(), graft::to_string(s).c_str());
      std::abort();
    }
  } catch (const graft::Error& e) {
    std::fprintf(stderr, "'%s' printed as '%s', which does not parse: %s\n", text.c_str(), graft::to_string(s).c_str(),
                 e.what());
    std::abort();
  }
  return 0;
}
