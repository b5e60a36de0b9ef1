#include "common/parallel.h"

#include <algorithm>

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#if defined(__x86_64__) || defined(__i386__)
#include <pmmintrin.h>
#include <xmmintrin.h>
#endif

namespace hogel {

struct ThreadLimit::Impl {
  std::unique_ptr<tbb::global_control> control;
};

ThreadLimit::ThreadLimit(int threads) : impl_(std::make_unique<Impl>()) {
  if (threads > 0) {
    impl_->control = std::make_unique<tbb::global_control>(
        tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
  }
}

ThreadLimit::~ThreadLimit() = default;

int ThreadsInUse() {
  size_t limit = tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
  return std::min(static_cast<int>(limit), tbb::this_task_arena::max_concurrency());
}

int MaxWorkerSlots() {
  return tbb::this_task_arena::max_concurrency();
}

void SetFastFloatMode() {
#if defined(__x86_64__) || defined(__i386__)
  // Embree's traversal slows down by an order of magnitude on denormals; it sets these modes on
  // the threads it creates, but TBB workers started by our own loops first never get them.
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
#endif
}

void ParallelFor(size_t count, size_t grain, const std::function<void(size_t, size_t, int)>& body) {
  if (count == 0) return;
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, count, grain == 0 ? 1 : grain),
      [&](const tbb::blocked_range<size_t>& r) {
        SetFastFloatMode();
        int slot = tbb::this_task_arena::current_thread_index();
        body(r.begin(), r.end(), slot);
      },
      tbb::simple_partitioner());
}

}  // namespace hogel
