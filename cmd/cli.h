// What every command of `hogel` shares: its registration, strict parsing of numbers and lists at
// the edge (decimal, in range, echoed as given when wrong; an option given empty is an error, as
// an unset shell variable in a farm script would give it), -j and -q, the examples footer, and
// Ctrl-C. Each command is a function RunX(const XArgs&) in the file of its family (job, plan,
// preview, report, formats), registered by AddX.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/image.h"
#include "common/progress.h"

namespace hogel::cmd {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;  // returns the exit code; throws InputError / RuntimeError
};

std::vector<Command> AddJobCommands(CLI::App& app);  // run, merge, verify, plan, check
Command AddPlanCommand(CLI::App& app);               // plan (in AddJobCommands' list)
Command AddPreviewCommand(CLI::App& app);            // preview
std::vector<Command> AddReportCommands(
    CLI::App& app);                        // report sample-counts | compare | stability
Command AddFormatsCommand(CLI::App& app);  // formats

// An integer option parsed as decimal digits into [lo, hi] (CLI11's own conversion would read
// "0x10" as 16 and "010" as 8): anything else is a usage error naming the value as given.
CLI::Option* AddInt(CLI::App* app, const std::string& name, int* value, int lo, int hi,
                    const std::string& help);
// A number option: finite, in [lo, hi].
CLI::Option* AddNumber(CLI::App* app, const std::string& name, double* value, double lo, double hi,
                       const std::string& help);
// A text option that, when given, is not empty.
CLI::Option* AddText(CLI::App* app, const std::string& name, std::string* value,
                     const std::string& help);

// -j/--threads and -q/--quiet, the same on every command that does work.
struct Common {
  int threads = 0;
  bool quiet = false;
};
void AddThreads(CLI::App* app, Common* c);
void AddQuiet(CLI::App* app, Common* c, const char* what = "no progress display and no stage log");
// "Examples:" and the lines given, then the version.
std::string Footer(const std::string& examples);

// "A,B,C" -> integers in [min, max], exactly `count` of them (0: one or more); throws InputError
// naming the option. Parsed with from_chars: "99999999999" is out of range, never wrapped.
std::vector<int64_t> ParseInts(const std::string& option, const std::string& text, size_t count,
                               int64_t min, int64_t max, const std::string& expected);
// "X,Y,Z" -> finite numbers (`count` of them; 0: one or more); throws InputError.
std::vector<double> ParseNumbers(const std::string& option, const std::string& text, size_t count);
// --hogels COL0,ROW0,COL1,ROW1; nullopt when the option was not given.
std::optional<HogelRect> ParseRect(const std::string& text);

// Ctrl-C and SIGTERM while `progress` runs: before WritingStarted() the process exits at once
// (130) — even inside a slow mesh import, there is nothing to keep —; after it, the run stops
// after the hogels in flight so that every file is complete (a second signal kills at once).
void CatchInterrupts(Progress* progress);
void WritingStarted();
// The progress of the running command, for the exit code (130 when cancelled), or null.
Progress* RunningProgress();

}  // namespace hogel::cmd
