// Fuzz harnesses: each defines LLVMFuzzerTestOneInput for one reader. Built with libFuzzer (clang,
// -DHOGEL_LIBFUZZER=ON) or linked with driver.cpp, a deterministic mutation driver for any
// compiler. A harness returns 0 for every input; a reader that crashes, hangs, throws anything but
// its documented error, or fails the harness's own checks (round trips, one message naming the
// file) calls FuzzFail(), which aborts so that the driver or libFuzzer reports the input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "common/error.h"

namespace hogel::fuzz {

[[noreturn]] inline void FuzzFail(const std::string& why) {
  std::fprintf(stderr, "fuzz check failed: %s\n", why.c_str());
  std::abort();
}

inline void Check(bool ok, const std::string& why) {
  if (!ok) FuzzFail(why);
}

// An InputError must carry at least one diagnostic, each naming a file, with a one-line message.
inline void CheckClearError(const InputError& e) {
  Check(!e.Items().empty(), "an InputError without diagnostics");
  for (const Diagnostic& d : e.Items()) {
    Check(!d.file.empty(), "a diagnostic without a file: " + d.message);
    Check(!d.message.empty(), "an empty message for " + d.file);
    Check(d.message.find('\n') == std::string::npos, "a message of several lines: " + d.message);
    Check(d.message.size() < 2000,
          "a message of " + std::to_string(d.message.size()) + " characters");
  }
}

}  // namespace hogel::fuzz
