// Progress of a long job: counts, cancel flag and the first error, shared by the workers, separate
// from its display (Cycles' util/progress.h idea). ProgressDisplay draws it on stderr: a bar with
// ETA on a terminal, a plain line every few seconds otherwise.
#pragma once

#include <atomic>
#include <chrono>
#include <climits>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

namespace hogel {

class Progress {
 public:
  explicit Progress(int64_t total = 0) : total_(total) {}
  void SetTotal(int64_t total) { total_ = total; }
  void Advance(int64_t n = 1) {
    if (done_.fetch_add(n, std::memory_order_relaxed) + n >= stop_after_) cancelled_ = true;
  }
  // Cancels by itself once `n` units are done (an interruption at a chosen point, for tests and
  // for trying resume).
  void StopAfter(int64_t n) { stop_after_ = n; }
  int64_t Done() const { return done_.load(std::memory_order_relaxed); }
  int64_t Total() const { return total_.load(std::memory_order_relaxed); }
  // Work finer than the displayed items (e.g. directions within a tile of hogels): counts are in
  // units, the display shows units / UnitsPerItem() items.
  void SetUnitsPerItem(int64_t units) { units_per_item_ = units > 0 ? units : 1; }
  int64_t UnitsPerItem() const { return units_per_item_.load(std::memory_order_relaxed); }
  void Cancel() { cancelled_ = true; }
  bool Cancelled() const { return cancelled_.load(std::memory_order_relaxed); }

 private:
  std::atomic<int64_t> done_{0};
  std::atomic<int64_t> total_{0};
  std::atomic<bool> cancelled_{false};
  std::atomic<int64_t> stop_after_{INT64_MAX};
  std::atomic<int64_t> units_per_item_{1};
};

// Draws `progress` from a background thread until Finish() or destruction.
class ProgressDisplay {
 public:
  // `label` names the work ("hogels"); `interactive` picks the bar over plain lines.
  ProgressDisplay(const Progress& progress, std::string label, bool interactive);
  ~ProgressDisplay();
  void Finish();
  // True when stderr is a terminal.
  static bool StderrIsTerminal();

 private:
  void Loop();
  void Draw(bool final_line);

  const Progress& progress_;
  std::string label_;
  bool interactive_;
  std::chrono::steady_clock::time_point start_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// "1h02m", "3m07s", "12.3s".
std::string FormatDuration(double seconds);
// "1.23 GB", "512 B".
std::string FormatBytes(double bytes);

}  // namespace hogel
