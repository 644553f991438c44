// parallelFor: the one way the step runs loops on several threads.
//
// Static schedule over independent iterations: iteration i always does the same work
// whatever the thread count, so the results are bit-identical on any number of
// threads (STYLE.md). Short loops run directly on the calling thread: entering and
// leaving an OpenMP region costs microseconds, and far more when the cores are shared
// with other processes (a 240-grain run took 13 s on 2 threads against 8 s on one,
// and 88 s while another job was running). Below `minIterations` (WorldSettings::
// minParallelIterations, 4096 by default) the work per region does not pay for that.
#pragma once

#include <cstdint>

namespace polydem {

template <class Body>
inline void parallelFor(int threads, std::int64_t minIterations, std::int64_t count, Body body) {
  if (threads <= 1 || count < minIterations || count < 2) {
    for (std::int64_t i = 0; i < count; ++i) body(i);
    return;
  }
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::int64_t i = 0; i < count; ++i) body(i);
}

}  // namespace polydem
