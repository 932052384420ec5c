#include "mm/core/worker_pool.h"

namespace mm::core {

void WorkerPool::resize(int threads) {
  const std::size_t wanted = threads > 1 ? std::size_t(threads - 1) : 0;
  if (wanted == workers_.size()) return;
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : workers_) t.join();
  workers_.clear();
  stop_ = false;
  for (std::size_t i = 0; i < wanted; ++i) workers_.emplace_back([this] { work(); });
}

bool WorkerPool::next(std::size_t& part) {
  std::lock_guard lock(mutex_);
  if (next_part_ >= parts_) return false;
  part = next_part_++;
  return true;
}

void WorkerPool::run_erased(std::size_t parts, Call call, void* context) {
  {
    std::lock_guard lock(mutex_);
    call_ = call;
    context_ = context;
    parts_ = parts;
    next_part_ = finished_ = 0;
    ++generation_;
  }
  wake_.notify_all();
  // The caller works too, then waits for the parts others took.
  std::size_t part = 0, mine = 0;
  while (next(part)) {
    call(context, part);
    ++mine;
  }
  std::unique_lock lock(mutex_);
  finished_ += mine;
  done_.wait(lock, [&] { return finished_ == parts_; });
}

void WorkerPool::work() {
  std::size_t seen = 0;
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
    }
    std::size_t part = 0, mine = 0;
    while (next(part)) {
      call_(context_, part);
      ++mine;
    }
    {
      std::lock_guard lock(mutex_);
      finished_ += mine;
    }
    done_.notify_all();
  }
}

}  // namespace mm::core
