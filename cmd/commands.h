// The subcommands of `hogel`: each adds its options to the app and returns what to run when it
// was chosen. Kept apart from main so that main stays a dispatcher.
#pragma once

#include <functional>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/progress.h"

namespace hogel::cmd {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;  // returns the exit code; throws InputError / RuntimeError
};

// run, plan, check.
std::vector<Command> AddJobCommands(CLI::App& app);
// preview.
Command AddPreviewCommand(CLI::App& app);
// report sample-counts | compare | stability.
std::vector<Command> AddReportCommands(CLI::App& app);
// formats: what hogel reads and writes.
Command AddFormatsCommand(CLI::App& app);

// The progress of the running job, for the interrupt handler and the exit code (or null).
Progress* RunningProgress();

}  // namespace hogel::cmd
