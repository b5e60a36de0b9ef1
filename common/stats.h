// Counters and stage timers that end up in stats.json. Each counter lives next to the code that
// counts it (as a member of that stage's result struct); this file has the shared pieces.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>

namespace hogel {

// Wall-clock stopwatch in seconds.
class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double Seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

// Thread time summed over workers, in nanoseconds (safe to add from any thread).
class StageClock {
 public:
  void Add(double seconds) { ns_.fetch_add(int64_t(seconds * 1e9), std::memory_order_relaxed); }
  double Seconds() const { return double(ns_.load(std::memory_order_relaxed)) * 1e-9; }

 private:
  std::atomic<int64_t> ns_{0};
};

// Orthogonal planes' positional saving, measured: 1 - lattice samples / per-hogel samples (0 when
// there are none). Here, not in pipeline/ortho.h, because stats.json derives it too.
inline double MeasuredPositionalSaving(int64_t lattice_samples, int64_t per_hogel_samples) {
  return per_hogel_samples > 0 ? 1.0 - double(lattice_samples) / double(per_hogel_samples) : 0;
}

// Peak resident set size of this process so far, in bytes.
int64_t PeakRssBytes();

}  // namespace hogel
