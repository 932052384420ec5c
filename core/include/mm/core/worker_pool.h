// A fixed set of worker threads that run the parts of one job and wait for
// all of them: the decoder splits a frame into independent parts (one layer
// per source, bands of rows), so results never depend on the thread count.
// Workers live as long as the pool; a job allocates nothing.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <thread>
#include <vector>

namespace mm::core {

class WorkerPool {
 public:
  WorkerPool() = default;
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;
  ~WorkerPool() { resize(1); }

  // `threads` counts the calling thread: 1 runs every part inline.
  void resize(int threads);
  int threads() const { return int(workers_.size()) + 1; }

  // Calls part(i) for i in [0, parts), spread over the threads, and returns
  // when all calls have returned. Not reentrant.
  template <class F>
  void run(std::size_t parts, F&& part) {
    if (workers_.empty() || parts < 2) {
      for (std::size_t i = 0; i < parts; ++i) part(i);
      return;
    }
    run_erased(
        parts, [](void* f, std::size_t i) { (*static_cast<F*>(f))(i); }, &part);
  }

 private:
  using Call = void (*)(void*, std::size_t);
  void run_erased(std::size_t parts, Call call, void* context);
  void work();
  // Takes the next part of the current job, or returns false.
  bool next(std::size_t& part);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::size_t generation_ = 0;  // bumped per job, so sleeping workers see a new one
  bool stop_ = false;
  Call call_ = nullptr;
  void* context_ = nullptr;
  std::size_t parts_ = 0, next_part_ = 0, finished_ = 0;
};

}  // namespace mm::core
