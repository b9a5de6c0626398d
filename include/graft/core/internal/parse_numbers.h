// SPDX-License-Identifier: GPL-3.0-or-later
// Strict parsing of comma-separated numbers for the command-line syntaxes (internal).
#pragma once

#include <graft/core/error.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

namespace graft::internal {

/// Trims ASCII white space at both ends.
inline std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\n' || s.front() == '\r'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\n' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

/// `text` for a message: whole when short, else its first `max` characters and "...", so that
/// a megabyte typed by mistake is not echoed back.
inline std::string shown(std::string_view text, std::size_t max = 60) {
  return text.size() <= max ? std::string(text) : std::string(text.substr(0, max)) + "...";
}

/// Parses "a,b,c" into finite doubles. `context` is the whole argument, quoted in errors.
/// Throws Error(invalid_argument) on an empty field, a non-number, NaN or infinity.
inline std::vector<double> parse_numbers(std::string_view list, std::string_view context) {
  std::vector<double> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = list.find(',', start);
    const std::string field(
        trim(list.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    char* end = nullptr;
    errno = 0;
    const double v = field.empty() ? 0.0 : std::strtod(field.c_str(), &end);
    if (field.empty() || end != field.c_str() + field.size() || errno == ERANGE || !std::isfinite(v))
      throw Error(ErrorCategory::invalid_argument,
                  "'" + shown(context) + "': '" + shown(field, 30) + "' is not a finite number",
                  "write numbers like 1.5 or -2e-3, separated by commas");
    out.push_back(v);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

/// parse_numbers, then checks that there are exactly one of the allowed counts.
inline std::vector<double> parse_numbers(std::string_view list, std::string_view context,
                                         std::initializer_list<std::size_t> allowed, std::string_view expected_form) {
  std::vector<double> v = parse_numbers(list, context);
  for (std::size_t n : allowed)
    if (v.size() == n) return v;
  throw Error(ErrorCategory::invalid_argument, "'" + shown(context) + "': expected " +
                                                   std::string(expected_form) + ", got " + std::to_string(v.size()) +
                                                   " number" + (v.size() == 1 ? "" : "s"));
}

}  // namespace graft::internal
