// hogel: the command line. Every error reaches the user as one clear message and a non-zero exit:
// 2 for bad input, 1 for runtime failures, 130 when interrupted.
#include <cstdio>

#include <CLI/CLI.hpp>

#include "cmd/commands.h"
#include "common/error.h"

namespace {

const char* kExamples = R"(
Examples:
  hogel run jobs/demo.toml                  render the demo job (built-in scene, seed printer)
  hogel run job.toml --hogels 0,0,8,8       render only hogels col 0-7, row 0-7
  hogel run job.toml --resume               continue an interrupted run
  hogel plan job.toml                       hogels, samples and bytes, without rendering
  hogel check job.toml                      validate the job and its printer profile
  hogel preview out/demo                    the view from on axis, with ground truth and error
  hogel preview out/demo --eye 40,0,300 --pupil 4 -o left.png
  hogel preview out/demo --sweep            views across the viewing zone: sheet, GIF, page, table
  hogel preview out/demo --hogel 8,8 --scale 1   one hogel image (DPP: with pencil boundaries)
  hogel report sample-counts --printer seed-2mm  Tables 6.1 and 6.2, analytic and measured
  hogel report compare jobs/duck.toml       2PP vs DPP configurations: accuracy against cost
  hogel report stability                    where the methods break down, and the refusals
)";


}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hogel: hogel images for one-step full-parallax holographic printers"};
  app.footer(kExamples);
  app.require_subcommand(1);
  std::vector<hogel::cmd::Command> commands = hogel::cmd::AddJobCommands(app);
  commands.push_back(hogel::cmd::AddPreviewCommand(app));
  for (auto& c : hogel::cmd::AddReportCommands(app)) commands.push_back(c);
  CLI11_PARSE(app, argc, argv);
  try {
    for (const hogel::cmd::Command& c : commands) {
      if (c.app->parsed()) return c.run();
    }
    return 2;
  } catch (const hogel::InputError& e) {
    std::fprintf(stderr, "hogel: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hogel: error: %s\n", e.what());
    const hogel::Progress* p = hogel::cmd::RunningProgress();
    return p && p->Cancelled() ? 130 : 1;
  }
}
