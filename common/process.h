// Running another program without a shell: arguments are passed as they are (a path with "$x" or
// quotes in it is just a path), and its output is captured. And running a function of this
// program in a child process, so that a crash inside it cannot take this process down.
#pragma once

#include <functional>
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

// What a function run in a child process gave back.
struct IsolatedResult {
  enum class Outcome { kReturned, kThrew, kDied };
  Outcome outcome = Outcome::kDied;
  std::string bytes;  // kReturned: what it returned; kThrew: the exception's message
  int signal = 0;     // kDied: the signal that ended the child (0: it exited, `exit_code`)
  int exit_code = 0;
};
// Runs `work` in a forked child of this process and hands back what it returned, or the message
// of what it threw, through a pipe — or, when it crashed (SIGSEGV, SIGABRT from an assertion in a
// library, ...), how it died. For third-party code that reading untrusted input can crash. The
// child holds only the calling thread (so `work` must not wait for this process's other threads
// or thread pools) and ends with _exit, running no destructors or exit handlers of this process.
IsolatedResult RunIsolated(const std::function<std::string()>& work);

}  // namespace hogel
