// SPDX-License-Identifier: GPL-3.0-or-later
// Stroke cutting stage 1, "the stroke's faces": from the faces the stroke's samples landed on,
// in drawing order, the longest run of consecutive edge-adjacent faces (the paper's S).
// Internal; included by stroke_cut_impl.h.
#pragma once

#include <graft/core/internal/stamped_array.h>
#include <graft/cutting/internal/cut_graph.h>

#include <algorithm>
#include <vector>

namespace graft {
namespace internal {
namespace cutting {

/// The run without its detours: where a face of the run is beside a later one (up to 8 faces
/// on), the faces between are left out, so that the run does not wind round a vertex it could
/// pass (on a fine mesh the stroke's samples wander through vertex fans; a run that curls
/// round itself hems its own ends in, and the loop cannot leave them).
inline std::vector<std::uint32_t> taut(const CutGraph& g, const std::vector<std::uint32_t>& run) {
  std::vector<std::uint32_t> out;
  for (std::size_t i = 0; i < run.size();) {
    out.push_back(run[i]);
    std::size_t next = i + 1;
    for (std::size_t j = std::min(run.size() - 1, i + 9); j > i + 1; --j)
      if (g.adjacent(run[i], run[j])) {
        next = j;
        break;
      }
    i = next;
  }
  return out;
}

/// Scratch memory of longest_face_run (reused between strokes).
struct RunScratch {
  StampedArray<char> in_run, seen;
};

/// The longest run of consecutive edge-adjacent faces along `samples` (a face per stroke
/// sample in drawing order, `none` for a sample off the surface). A repeated face is skipped;
/// a step back onto one of the run's last four faces (jitter) trims the run back to it, a step
/// back onto an older one starts a new run; a jump to a face that is not adjacent is bridged by
/// the fewest faces between them (breadth first, at most 8 between, not through the run) or
/// starts a new run. Deterministic: the first of equally long runs, made taut (taut()).
/// Complexity: O(samples) plus O(3^9) per jump at most; memory touched follows the stroke.
inline std::vector<std::uint32_t> longest_face_run(const CutGraph& g, const std::vector<std::uint32_t>& samples,
                                                   RunScratch& scratch) {
  scratch.in_run.prepare(g.size(), 0);
  scratch.seen.prepare(g.size(), 0);
  auto& in_run = scratch.in_run;
  auto& seen_mark = scratch.seen;
  std::vector<std::uint32_t> best, run;
  auto close_run = [&] {
    if (run.size() > best.size()) best = run;
    for (auto f : run) in_run.set(f, 0);
    run.clear();
  };
  auto push = [&](std::uint32_t f) { run.push_back(f), in_run.set(f, 1); };
  for (auto f : samples) {
    if (f == none) {
      close_run();
      continue;
    }
    if (!run.empty() && f == run.back()) continue;
    if (in_run[f]) {
      const auto at = std::find(run.end() - std::min<std::ptrdiff_t>(4, run.size()), run.end(), f);
      if (at != run.end()) {
        for (auto it = at + 1; it != run.end(); ++it) in_run.set(*it, 0);
        run.erase(at + 1, run.end());
      } else {
        close_run();
        push(f);
      }
      continue;
    }
    if (run.empty() || g.adjacent(run.back(), f)) {
      push(f);
      continue;
    }
    std::vector<std::uint32_t> path;
    {
      std::vector<std::pair<std::uint32_t, std::uint32_t>> seen{{run.back(), none}};  // (face, parent index)
      seen_mark.set(run.back(), 1);
      for (std::size_t i = 0, depth_end = 1, depth = 0; i < seen.size(); ++i) {
        if (i == depth_end) ++depth, depth_end = seen.size();
        if (depth >= 9) break;
        for (auto n : g.neighbour[seen[i].first]) {
          if (n == none || in_run[n] || seen_mark[n]) continue;
          seen_mark.set(n, 1);
          seen.push_back({n, static_cast<std::uint32_t>(i)});
          if (n == f) {
            for (std::uint32_t k = static_cast<std::uint32_t>(seen.size() - 1); k != 0; k = seen[k].second)
              path.push_back(seen[k].first);
            std::reverse(path.begin(), path.end());
            break;
          }
        }
        if (!path.empty()) break;
      }
      for (const auto& x : seen) seen_mark.set(x.first, 0);
    }
    if (path.empty()) {
      close_run();
      push(f);
    } else {
      for (auto n : path) push(n);
    }
  }
  close_run();
  return taut(g, best);
}

}  // namespace cutting
}  // namespace internal
}  // namespace graft
