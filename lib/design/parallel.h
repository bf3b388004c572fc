// A parallel loop for the independent local solves of the design search
// (multi-start, Nelder–Mead starts, re-optimizations). Results are put in
// place by index, so they do not depend on the thread count.
#pragma once

#include <algorithm>
#include <atomic>
#include <functional>
#include <thread>
#include <vector>

namespace samara::design {

/// Threads to use for `threads` (0: the machine's cores, at most 8).
inline int ResolveThreads(int threads) {
  if (threads > 0) return threads;
  const unsigned hw = std::thread::hardware_concurrency();
  return static_cast<int>(std::clamp(hw == 0 ? 1u : hw, 1u, 8u));
}

/// fn(i) for every i in [0, n), on up to `threads` threads (fn must only
/// touch its own i's results).
inline void ParallelFor(int n, int threads, const std::function<void(int)>& fn) {
  threads = std::min(ResolveThreads(threads), n);
  if (threads <= 1) {
    for (int i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<int> next{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&] {
      for (int i = next++; i < n; i = next++) fn(i);
    });
  }
  for (std::thread& t : pool) t.join();
}

}  // namespace samara::design
