// SPDX-License-Identifier: GPL-3.0-or-later
// Checks shared by the pipeline tests: the same output with 1, 2 and 4 threads (through a
// tbb::task_arena), and cancelling through the progress callback at a chosen report.
#pragma once

#include <graft/core/error.h>
#include <graft/core/progress.h>
#include <graft/core/types.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#if defined(CGAL_LINKED_WITH_TBB)
#include <tbb/global_control.h>
#include <tbb/task_arena.h>
#endif

namespace graft::test {

/// Skips the running test when graft was built without oneTBB (there is one thread count).
#if defined(CGAL_LINKED_WITH_TBB)
#define GRAFT_SKIP_WITHOUT_TBB() static_cast<void>(0)
#else
#define GRAFT_SKIP_WITHOUT_TBB() \
  GTEST_SKIP() << "graft was built without oneTBB: parallel stages run on one thread, nothing to compare"
#endif

/// f() run inside a tbb::task_arena of `threads` threads (every TBB loop it starts uses them),
/// with TBB's worker limit raised to that many when the machine has fewer cores.
template <class F>
auto with_threads(int threads, F&& f) {
#if defined(CGAL_LINKED_WITH_TBB)
  const int limit = static_cast<int>(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
  tbb::global_control allow(tbb::global_control::max_allowed_parallelism,
                            static_cast<std::size_t>(std::max(threads, limit)));
  tbb::task_arena arena(threads);
  return arena.execute(std::forward<F>(f));
#else
  static_cast<void>(threads);
  return f();
#endif
}

/// Everything of a mesh that a reader sees, in order: the points' coordinates, then each
/// face's vertex indices.
inline std::vector<double> mesh_data(const SurfaceMesh& m) {
  std::vector<double> d;
  d.push_back(static_cast<double>(m.number_of_vertices()));
  d.push_back(static_cast<double>(m.number_of_faces()));
  for (auto v : m.vertices())
    for (int k = 0; k < 3; ++k) d.push_back(m.point(v)[k]);
  for (auto f : m.faces())
    for (auto v : m.vertices_around_face(m.halfedge(f))) d.push_back(static_cast<double>(v.idx()));
  return d;
}

/// Runs f() (returning a std::vector<double> of everything it produced) with 1, 2 and 4
/// threads and expects the same values, bit for bit. Returns the single-thread values.
template <class F>
std::vector<double> expect_same_with_1_2_4_threads(F&& f) {
  const std::vector<double> one = with_threads(1, f);
  EXPECT_FALSE(one.empty());
  for (int n : {2, 4}) {
    const std::vector<double> other = with_threads(n, f);
    EXPECT_EQ(other.size(), one.size()) << n << " threads";
    std::size_t differ = 0;
    for (std::size_t i = 0; i < std::min(one.size(), other.size()); ++i)
      differ += !(one[i] == other[i] || (one[i] != one[i] && other[i] != other[i]));  // NaN == NaN here
    EXPECT_EQ(differ, 0u) << n << " threads: " << differ << " of " << one.size() << " values differ";
  }
  return one;
}

/// What a pipeline run gave, for the cancellation checks.
struct Outcome {
  bool cancelled = false;    ///< the run says it was cancelled (status, flag or Error(cancelled))
  bool empty = true;         ///< nothing was written to the outputs
  std::vector<double> data;  ///< everything it produced, to compare with the run without cancel
};

/// A progress callback that records every report and returns false at report number
/// `cancel_at` (counted from 0) and at every report after it.
struct CancelProbe {
  long cancel_at = -1;
  long calls = 0;  ///< reports up to and including the one that cancelled
  long calls_after_cancel = 0;
  bool fired = false;
  std::chrono::steady_clock::time_point fired_at;
  std::vector<std::pair<std::string, double>> reports;
};
inline ProgressCallback probe_callback(const std::shared_ptr<CancelProbe>& p) {
  return [p](std::string_view stage, double fraction) {
    p->reports.emplace_back(std::string(stage), fraction);
    if (p->fired) return ++p->calls_after_cancel, false;
    if (p->calls++ == p->cancel_at) {
      p->fired = true;
      p->fired_at = std::chrono::steady_clock::now();
      return false;
    }
    return true;
  };
}

/// Runs `run(callback)` once to count the progress reports, then cancels it at the first, a
/// middle and the last report. A cancel before the last report must give a cancelled,
/// empty outcome; at the last report (made when the work is done) the run may instead
/// finish, and must then give exactly what the run without a cancel gave. Either way it
/// returns promptly: within half the full run's time (plus 50 ms) after the cancel.
template <class Run>
void expect_cancellable(const char* what, Run&& run) {
  SCOPED_TRACE(what);
  const auto count = std::make_shared<CancelProbe>();
  const auto t0 = std::chrono::steady_clock::now();
  const Outcome full = run(probe_callback(count));
  const double full_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_FALSE(full.cancelled) << "a callback that always returns true cancelled it";
  ASSERT_FALSE(full.empty) << "the run without a cancel wrote nothing";
  const long n = count->calls;
  std::string stages, last;
  for (const auto& report : count->reports)
    if (report.first != last) stages += (stages.empty() ? "" : ", ") + report.first, last = report.first;
  std::printf("%s: %ld progress reports (%s), %.3f s\n", what, n, stages.c_str(), full_s);
  ASSERT_GE(n, 2) << "fewer than two progress reports";
  for (long at : {0L, n / 2, n - 1}) {
    SCOPED_TRACE("cancelled at report " + std::to_string(at) + " of " + std::to_string(n) + " (" +
                 count->reports[static_cast<std::size_t>(at)].first + ")");
    const auto p = std::make_shared<CancelProbe>();
    p->cancel_at = at;
    const Outcome o = run(probe_callback(p));
    const auto done = std::chrono::steady_clock::now();
    ASSERT_TRUE(p->fired);
    const double after = std::chrono::duration<double>(done - p->fired_at).count();
    EXPECT_LE(after, 0.5 * full_s + 0.05) << "returned " << after << " s after the cancel; the whole run takes "
                                          << full_s << " s";
    if (at < n - 1) EXPECT_TRUE(o.cancelled);
    if (o.cancelled) {
      EXPECT_TRUE(o.empty) << "a cancelled run wrote output";
    } else {
      EXPECT_TRUE(o.data == full.data) << "finished after the last report, but not as the run without a cancel";
    }
  }
}

/// An Outcome from a call that may throw Error(cancelled).
template <class F>
Outcome outcome_or_cancelled(F&& f) {
  try {
    return f();
  } catch (const Error& e) {
    if (e.category() != ErrorCategory::cancelled) throw;
    Outcome o;
    o.cancelled = true;
    return o;
  }
}

}  // namespace graft::test
