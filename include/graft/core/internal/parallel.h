// SPDX-License-Identifier: GPL-3.0-or-later
// Block-parallel loop used by the compiled stages: TBB when graft is built with it, else a
// plain loop. Callers write results per index or per fixed block, so the output does not
// depend on how the range is split or on the number of threads.
#pragma once

#include <cstddef>

#if defined(CGAL_LINKED_WITH_TBB)
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#endif

namespace graft::internal {

// Runs f(begin, end) over [0, n) in pieces of at most `grain` (TBB may split a range down to
// half of it), in parallel when TBB is there.
template <class F>
void for_blocks(std::size_t n, std::size_t grain, F&& f) {
#if defined(CGAL_LINKED_WITH_TBB)
  if (n > grain) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                      [&](const tbb::blocked_range<std::size_t>& r) { f(r.begin(), r.end()); });
    return;
  }
#endif
  f(std::size_t(0), n);
}

// for_blocks() with a scratch object per thread: f(begin, end, scratch), scratch made by
// make() the first time a thread needs one. Results must not depend on what a scratch object
// held before (callers reset what they use).
template <class Make, class F>
void for_blocks_with(std::size_t n, std::size_t grain, Make&& make, F&& f) {
#if defined(CGAL_LINKED_WITH_TBB)
  if (n > grain) {
    tbb::enumerable_thread_specific<decltype(make())> scratch(make);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                      [&](const tbb::blocked_range<std::size_t>& r) { f(r.begin(), r.end(), scratch.local()); });
    return;
  }
#endif
  auto one = make();
  f(std::size_t(0), n, one);
}

// Runs f() and g(), at the same time when TBB is there. They must not write the same data.
template <class F, class G>
void both(F&& f, G&& g) {
#if defined(CGAL_LINKED_WITH_TBB)
  tbb::parallel_invoke(f, g);
#else
  f();
  g();
#endif
}

}  // namespace graft::internal
