// Running another program without a shell: arguments are passed as they are (a path with "$x" or
// quotes in it is just a path), and its output is captured.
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

}  // namespace hogel
