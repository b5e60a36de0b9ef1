// A deterministic mutation driver for the fuzz harnesses, for builds without libFuzzer (GCC): the
// same seed corpus and run count give the same inputs on every machine, so a CI failure reproduces.
//
//   fuzz_NAME CORPUS_DIR [--runs N] [--seed S] [--timeout SECONDS]
//   fuzz_NAME FILE...                 (run exactly these inputs, e.g. a saved failure)
//
// Each run takes a corpus file (round robin), applies 1..8 mutations drawn from a seeded xorshift
// generator — bit flips, byte edits, insertions and deletions, duplicated and spliced chunks, and
// tokens that break parsers (brackets, quotes, huge numbers) — and calls the harness. An input
// that crashes (the sanitizers' reports), aborts, or runs longer than the timeout is written to
// fuzz-failure-NAME.bin in the current folder before the process dies.
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/common_interface_defs.h>
#endif

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

namespace fs = std::filesystem;

std::string g_current;  // the input being run, saved when the process dies
std::string g_name;     // the harness's name, for the file it is saved to

void SaveCurrent() {
  const std::string path = "fuzz-failure-" + g_name + ".bin";
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(g_current.data(), 1, g_current.size(), f);
    std::fclose(f);
    std::fprintf(stderr, "fuzz: the failing input (%zu bytes) is in %s\n", g_current.size(),
                 path.c_str());
  }
}

extern "C" void OnFatal(int sig) {
  static const char kHang[] = "fuzz: an input ran past the timeout (a hang?)\n";
  if (sig == SIGALRM) {
    ssize_t ignored = ::write(2, kHang, sizeof kHang - 1);
    (void)ignored;
  }
  SaveCurrent();
  std::signal(SIGABRT, SIG_DFL);
  std::abort();
}

struct Rng {
  uint64_t state;
  uint64_t Next() {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return state;
  }
  size_t Below(size_t n) { return n == 0 ? 0 : size_t(Next() % n); }
};

const char* const kTokens[] = {"[",
                               "]",
                               "[[",
                               "]]",
                               "{",
                               "}",
                               "\"",
                               "'",
                               "\"\"\"",
                               "=",
                               ".",
                               ",",
                               "\n",
                               "#",
                               "\\",
                               "\\u0000",
                               "99999999999999999999",
                               "-1",
                               "0",
                               "1e309",
                               "nan",
                               "inf",
                               "-0.0",
                               "2e9",
                               "\"row\": ",
                               "\"cols\": [0, 2e9]",
                               "\"path\": \"../x\"",
                               "true",
                               "\xff\xfe",
                               "\x00\x00\x00\x80",
                               "\xff\xff\xff\xff",
                               "\x7f\xff\xff\xff"};

std::string Mutate(std::string s, const std::vector<std::string>& corpus, Rng& rng) {
  const int count = 1 + int(rng.Below(8));
  for (int m = 0; m < count; ++m) {
    const size_t at = rng.Below(s.size() + 1);
    switch (rng.Below(9)) {
      case 0:
        if (!s.empty()) s[rng.Below(s.size())] ^= char(1 << rng.Below(8));
        break;
      case 1:
        if (!s.empty()) s[rng.Below(s.size())] = char(rng.Next());
        break;
      case 2:
        s.insert(at, 1, char(rng.Next()));
        break;
      case 3:
        if (!s.empty()) s.erase(rng.Below(s.size()), 1 + rng.Below(16));
        break;
      case 4: {
        const char* t = kTokens[rng.Below(sizeof kTokens / sizeof *kTokens)];
        s.insert(at, std::string(t, std::strlen(t) + (t[0] == '\x00' ? 4 : 0)));
        break;
      }
      case 5:
        if (!s.empty()) {
          const size_t from = rng.Below(s.size()),
                       n = 1 + rng.Below(std::min<size_t>(64, s.size() - from));
          s.insert(at, s.substr(from, n));
        }
        break;
      case 6: {
        const std::string& other = corpus[rng.Below(corpus.size())];
        if (!other.empty()) {
          const size_t from = rng.Below(other.size());
          s = s.substr(0, at) + other.substr(from, rng.Below(other.size() - from + 1));
        }
        break;
      }
      case 7:
        s.resize(rng.Below(s.size() + 1));
        break;
      default:
        if (!s.empty()) {
          // Repeat a short chunk many times: deep nesting, long keys, long values.
          const size_t from = rng.Below(s.size()),
                       n = 1 + rng.Below(std::min<size_t>(4, s.size() - from));
          std::string chunk = s.substr(from, n), repeated;
          for (size_t k = 0, times = 1 + rng.Below(2000); k < times; ++k) repeated += chunk;
          s.insert(at, repeated);
        }
    }
    if (s.size() > (1 << 20)) s.resize(1 << 20);
  }
  return s;
}

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void Run(const std::string& input, unsigned timeout) {
  g_current = input;
  alarm(timeout);
  LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(input.data()), input.size());
  alarm(0);
}

}  // namespace

int main(int argc, char** argv) {
  g_name = fs::path(argv[0]).filename().string();
  long runs = 20000;
  uint64_t seed = 0x9e3779b97f4a7c15ull;
  unsigned timeout = 5;
  std::vector<std::string> paths;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--runs" && i + 1 < argc) {
      runs = std::atol(argv[++i]);
    } else if (a == "--seed" && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 0);
    } else if (a == "--timeout" && i + 1 < argc) {
      timeout = unsigned(std::atoi(argv[++i]));
    } else {
      paths.push_back(a);
    }
  }
  if (paths.empty()) {
    std::fprintf(stderr,
                 "usage: %s CORPUS_DIR [--runs N] [--seed S] [--timeout SECONDS] | FILE...\n",
                 argv[0]);
    return 2;
  }
  std::signal(SIGALRM, OnFatal);
  std::signal(SIGSEGV, OnFatal);
  std::signal(SIGABRT, OnFatal);
  std::signal(SIGFPE, OnFatal);
#if defined(__SANITIZE_ADDRESS__)
  // Sanitizer reports end in _exit, not a signal: save the input first.
  __sanitizer_set_death_callback(SaveCurrent);
#endif
  if (paths.size() > 1 || fs::is_regular_file(paths[0])) {
    for (const std::string& p : paths) Run(ReadFile(p), timeout);
    std::printf("%s: %zu inputs, no failure\n", g_name.c_str(), paths.size());
    return 0;
  }
  std::vector<std::string> corpus;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(paths[0])) {
    if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) corpus.push_back(ReadFile(f));
  if (corpus.empty()) {
    std::fprintf(stderr, "%s: the corpus %s is empty\n", argv[0], paths[0].c_str());
    return 2;
  }
  for (const std::string& c : corpus) Run(c, timeout);  // the seeds themselves first
  Rng rng{seed};
  for (long i = 0; i < runs; ++i)
    Run(Mutate(corpus[size_t(i) % corpus.size()], corpus, rng), timeout);
  std::printf("%s: %zu seeds and %ld mutated inputs, no failure\n", g_name.c_str(), corpus.size(),
              runs);
  return 0;
}
