// Running another program without a shell: arguments are passed as they are (a path with "$x" or
// quotes in it is just a path), and its output is captured. And running a helper program of this
// project, so that a crash inside third-party code cannot take this process down.
#pragma once

#include <string>
#include <vector>

namespace hogel {

struct ProgramResult {
  bool started = false;  // false: the program was not found or could not be started
  int exit_code = -1;    // 0..255, or 128 + signal
  std::string output;    // stdout and stderr together
};

// Runs argv[0] (looked up in PATH) with `argv`, stdin from /dev/null, and waits for it.
ProgramResult RunProgram(const std::vector<std::string>& argv);

// What a helper program (RunHelper) handed back.
struct HelperResult {
  enum class Outcome { kReturned, kRefused, kDied };
  Outcome outcome = Outcome::kDied;
  std::string bytes;  // kReturned: its answer; kRefused: its one-line reason
  int signal = 0;     // kDied: the signal that ended it (0: it exited, `exit_code`)
  int exit_code = 0;
};
// Runs the program at `path` (no PATH lookup) with `args`, stdin and stderr on /dev/null, and
// reads its answer from its stdout: one tag byte, 'R' (returned) or 'E' (refused), then the bytes,
// and exit code 0. Anything else — a crash (SIGSEGV, SIGABRT from an assertion in a library), an
// exit without an answer — is kDied. For third-party code that reading untrusted input can crash:
// the helper runs it in its own process. Started with posix_spawn, which is safe in a process
// with threads (a fork would copy locks other threads hold: the child could wait forever on one).
HelperResult RunHelper(const std::string& path, const std::vector<std::string>& args);

// For the helper's side: writes a RunHelper answer to stdout. A helper should call
// DieWithParent first.
void WriteHelperAnswer(char tag, const std::string& bytes);
// The calling process ends (SIGKILL) when process `parent` does; false when `parent` has already
// gone. A run stopped at once (Ctrl-C) then leaves no helper behind.
bool DieWithParent(long parent);

}  // namespace hogel
