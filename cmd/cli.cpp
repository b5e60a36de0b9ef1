#include "cmd/cli.h"

#include <unistd.h>

#include <charconv>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>

#include "common/error.h"
#include "common/text.h"

namespace hogel::cmd {
namespace {

Progress* g_progress = nullptr;
volatile std::sig_atomic_t g_writing = 0;

extern "C" void OnInterrupt(int) {
  if (!g_writing) {
    static const char kMessage[] = "hogel: interrupted before writing anything\n";
    ssize_t ignored = ::write(2, kMessage, sizeof kMessage - 1);
    (void)ignored;
    ::_exit(130);
  }
  if (g_progress) g_progress->Cancel();
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

std::string Shortest(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// "-j,--threads" -> "--threads": how messages name an option.
std::string LongName(const std::string& names) {
  return names.substr(names.rfind(',') + 1);
}

std::optional<int64_t> Decimal(const std::string& s) {
  int64_t x = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return x;
}

}  // namespace

CLI::Option* AddInt(CLI::App* app, const std::string& name, int* value, int lo, int hi,
                    const std::string& help) {
  return app->add_option_function<std::string>(
      name,
      [value, lo, hi, name = LongName(name)](const std::string& text) {
        const std::optional<int64_t> x = Decimal(text);
        if (!x || *x < lo || *x > hi) {
          throw CLI::ValidationError(name, "is \"" + ShortValue(text) +
                                               "\"; expected a whole number in " +
                                               std::to_string(lo) + ".." + std::to_string(hi));
        }
        *value = int(*x);
      },
      help);
}

CLI::Option* AddNumber(CLI::App* app, const std::string& name, double* value, double lo, double hi,
                       const std::string& help) {
  return app->add_option_function<std::string>(
      name,
      [value, lo, hi, name = LongName(name)](const std::string& text) {
        char* end = nullptr;
        const double x = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != 0 || !std::isfinite(x) || x < lo || x > hi) {
          throw CLI::ValidationError(name, "is \"" + ShortValue(text) +
                                               "\"; expected a number in " + Shortest(lo) + ".." +
                                               Shortest(hi));
        }
        *value = x;
      },
      help);
}

CLI::Option* AddText(CLI::App* app, const std::string& name, std::string* value,
                     const std::string& help) {
  return app->add_option_function<std::string>(
      name,
      [value, name = LongName(name)](const std::string& text) {
        if (text.empty()) {
          throw CLI::ValidationError(name,
                                     "is empty (an unset shell variable?); give a value or "
                                     "leave the option out");
        }
        *value = text;
      },
      help);
}

void AddThreads(CLI::App* app, Common* c) {
  AddInt(app, "-j,--threads", &c->threads, 0, 1024, "worker threads (default: all cores)");
}

void AddQuiet(CLI::App* app, Common* c, const char* what) {
  app->add_flag("-q,--quiet", c->quiet, what);
}

std::string Footer(const std::string& examples) {
  return "\nExamples:\n" + examples + "\nhogel " + HOGEL_VERSION + "\n";
}

std::vector<int64_t> ParseInts(const std::string& option, const std::string& text, size_t count,
                               int64_t min, int64_t max, const std::string& expected) {
  std::vector<int64_t> v;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    const std::optional<int64_t> x = Decimal(text.substr(start, comma - start));
    if (!x || *x < min || *x > max) {
      throw InputError(option, "is \"" + ShortValue(text) + "\"; expected " + expected +
                                   " (whole numbers in " + std::to_string(min) + ".." +
                                   std::to_string(max) + ")");
    }
    v.push_back(*x);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (count > 0 && v.size() != count) {
    throw InputError(option, "is \"" + ShortValue(text) + "\"; expected " + expected);
  }
  return v;
}

std::vector<double> ParseNumbers(const std::string& option, const std::string& text, size_t count) {
  std::vector<double> v;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    const std::string part = text.substr(start, comma - start);
    char* end = nullptr;
    const double x = std::strtod(part.c_str(), &end);
    if (part.empty() || *end != 0 || !std::isfinite(x)) {
      v.clear();
      break;
    }
    v.push_back(x);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (v.empty() || (count > 0 && v.size() != count)) {
    throw InputError(option, "is \"" + ShortValue(text) + "\"; expected " +
                                 (count == 0 ? std::string("one or more") : std::to_string(count)) +
                                 " comma-separated numbers");
  }
  return v;
}

std::optional<HogelRect> ParseRect(const std::string& text) {
  if (text.empty()) return std::nullopt;
  const std::vector<int64_t> v =
      ParseInts("--hogels", text, 4, 0, 100000, "COL0,ROW0,COL1,ROW1 (half-open, e.g. 0,0,8,8)");
  return HogelRect{int(v[0]), int(v[1]), int(v[2]), int(v[3])};
}

void CatchInterrupts(Progress* progress) {
  g_progress = progress;
  std::signal(SIGINT, OnInterrupt);
  std::signal(SIGTERM, OnInterrupt);
}

void WritingStarted() {
  g_writing = 1;
}

Progress* RunningProgress() {
  return g_progress;
}

}  // namespace hogel::cmd
