// The decoder's worker pool: every part of every job runs exactly once, on
// any number of threads, and the pool can grow and shrink between jobs.
#include "mm/core/worker_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <vector>

namespace {

TEST(WorkerPool, EveryPartRunsOnceWhateverTheThreadCount) {
  mm::core::WorkerPool pool;
  for (int threads : {1, 2, 3, 8, 2, 1, 4}) {
    pool.resize(threads);
    EXPECT_EQ(pool.threads(), threads);
    for (std::size_t parts : {0u, 1u, 2u, 3u, 17u, 1000u}) {
      std::vector<std::atomic<int>> runs(parts);
      for (int job = 0; job < 20; ++job) pool.run(parts, [&](std::size_t i) { runs[i].fetch_add(1); });
      for (std::size_t i = 0; i < parts; ++i)
        ASSERT_EQ(runs[i].load(), 20) << threads << " threads, " << parts << " parts, part " << i;
    }
  }
}

TEST(WorkerPool, JobsSeeTheCallersData) {
  mm::core::WorkerPool pool;
  pool.resize(3);
  std::vector<long> out(64);
  for (long base = 0; base < 200; ++base) {
    pool.run(out.size(), [&](std::size_t i) { out[i] = base * 1000 + long(i); });
    for (std::size_t i = 0; i < out.size(); ++i) ASSERT_EQ(out[i], base * 1000 + long(i));
  }
}

}  // namespace
