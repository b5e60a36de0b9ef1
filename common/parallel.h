// The one place that talks to TBB. Parallel loops hand each call a worker slot in
// [0, MaxWorkerSlots()) so callers keep per-thread scratch in a plain vector; exceptions thrown in
// a worker are carried out to the caller of ParallelFor.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>

namespace hogel {

// Limits the threads used by every ParallelFor while alive (0 = all cores).
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The number of threads ParallelFor uses now.
int ThreadsInUse();
// An upper bound on the `slot` a ParallelFor body receives (size per-thread scratch with it).
int MaxWorkerSlots();

// Flushes denormals to zero on the calling thread (x86); ParallelFor does it on every worker.
void SetFastFloatMode();

// Calls body(begin, end, slot) over [0, count) in chunks of at most `grain`. slot is the calling
// thread's index in [0, MaxWorkerSlots()). Chunks run in any order on any thread.
void ParallelFor(size_t count, size_t grain,
                 const std::function<void(size_t begin, size_t end, int slot)>& body);

}  // namespace hogel
