// parallelFor: the one way the step runs loops on several threads.
//
// Static schedule over independent iterations: iteration i always does the same work
// whatever the thread count, so the results are bit-identical on any number of
// threads (STYLE.md). With one thread the loop runs directly: entering an OpenMP
// region costs microseconds, which would dominate small scenes.
#pragma once

#include <cstdint>

namespace polydem {

template <class Body>
inline void parallelFor(int threads, std::int64_t count, Body body) {
  if (threads <= 1 || count < 2) {
    for (std::int64_t i = 0; i < count; ++i) body(i);
    return;
  }
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::int64_t i = 0; i < count; ++i) body(i);
}

}  // namespace polydem
