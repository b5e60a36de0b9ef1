#include "common/progress.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace hogel {

std::string FormatDuration(double seconds) {
  char buf[64];
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  if (seconds < 60) {
    std::snprintf(buf, sizeof buf, "%.1fs", seconds);
  } else if (seconds < 3600) {
    std::snprintf(buf, sizeof buf, "%dm%02ds", int(seconds) / 60, int(seconds) % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%dh%02dm", int(seconds) / 3600, (int(seconds) / 60) % 60);
  }
  return buf;
}

std::string FormatBytes(double bytes) {
  const char* units[] = {"B", "kB", "MB", "GB", "TB"};
  int u = 0;
  while (bytes >= 1000 && u < 4) {
    bytes /= 1000;
    ++u;
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.2f %s", bytes, units[u]);
  return buf;
}

bool ProgressDisplay::StderrIsTerminal() {
  return isatty(STDERR_FILENO) == 1;
}

ProgressDisplay::ProgressDisplay(const Progress& progress, std::string label, bool interactive)
    : progress_(progress),
      label_(std::move(label)),
      interactive_(interactive),
      start_(std::chrono::steady_clock::now()),
      thread_([this] { Loop(); }) {}

ProgressDisplay::~ProgressDisplay() {
  Finish();
}

void ProgressDisplay::Finish() {
  if (stop_.exchange(true)) return;
  thread_.join();
  Draw(true);
}

void ProgressDisplay::Loop() {
  // A terminal bar refreshes 5 times a second; plain logs get a line every 10 seconds.
  const auto period = std::chrono::milliseconds(interactive_ ? 200 : 10000);
  auto next = std::chrono::steady_clock::now() + period;
  while (!stop_) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (std::chrono::steady_clock::now() < next) continue;
    next += period;
    Draw(false);
  }
}

void ProgressDisplay::Draw(bool final_line) {
  const int64_t units = progress_.UnitsPerItem();
  int64_t done_units = progress_.Done(), total_units = progress_.Total();
  double fraction_units = total_units > 0 ? double(done_units) / double(total_units) : 1.0;
  int64_t done = done_units / units;
  int64_t total = total_units / units;
  double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  double fraction = fraction_units;
  double eta =
      done_units > 0 ? elapsed * (double(total_units - done_units) / double(done_units)) : NAN;
  if (interactive_) {
    const int width = 30;
    int filled = static_cast<int>(fraction * width);
    std::string bar(filled, '#');
    bar.resize(width, '-');
    std::fprintf(stderr, "\r[%s] %5.1f%% %lld/%lld %s  elapsed %s  ETA %s   ", bar.c_str(),
                 100 * fraction, (long long)done, (long long)total, label_.c_str(),
                 FormatDuration(elapsed).c_str(),
                 final_line ? "0.0s" : FormatDuration(eta).c_str());
    if (final_line) std::fputc('\n', stderr);
  } else if (!final_line || done_units != total_units) {
    std::fprintf(stderr, "progress: %lld/%lld %s (%.1f%%), elapsed %s, ETA %s\n", (long long)done,
                 (long long)total, label_.c_str(), 100 * fraction, FormatDuration(elapsed).c_str(),
                 FormatDuration(eta).c_str());
  }
  std::fflush(stderr);
}

}  // namespace hogel
