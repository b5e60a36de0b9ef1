// hogel: the command line. Every error reaches the user as one clear message and a non-zero exit:
// 2 for bad input (including the command line itself), 1 for runtime failures, 130 when
// interrupted.
#include <cstdio>
#include <cstring>

#include <CLI/CLI.hpp>

#include "cmd/cli.h"
#include "common/error.h"
#include "common/text.h"

namespace {

const char* kFooter = R"(
Run `hogel COMMAND --help` for a command's options and examples. Exit codes: 0 done, 1 failed,
2 bad input (job, profile, mesh or command line), 130 interrupted.
hogel )" HOGEL_VERSION "\n";

// Parses the command line; returns -1 to go on, or the exit code (help, version, or an error).
int Parse(CLI::App& app, const std::vector<hogel::cmd::Command>& commands, int argc, char** argv) {
  // An unknown command is named as such (CLI11 would call it an unexpected argument).
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    std::string names;
    for (const hogel::cmd::Command& c : commands) {
      const std::string top =
          c.app->get_parent() == &app ? c.app->get_name() : c.app->get_parent()->get_name();
      if (names.find(top) == std::string::npos) names += (names.empty() ? "" : ", ") + top;
      known = known || top == argv[1];
    }
    if (!known) {
      std::fprintf(stderr,
                   "hogel: error: unknown command '%s'; the commands are %s (hogel --help)\n",
                   argv[1], names.c_str());
      return 2;
    }
  }
  // The same one level down (`hogel report frob`).
  if (argc > 2 && argv[2][0] != '-') {
    const CLI::App* parent = nullptr;
    for (const hogel::cmd::Command& c : commands) {
      if (c.app->get_parent() != &app && c.app->get_parent()->get_name() == argv[1])
        parent = c.app->get_parent();
    }
    if (parent && !parent->get_subcommands({}).empty()) {
      std::string names;
      bool known = false;
      for (const CLI::App* sub : parent->get_subcommands({})) {
        names += (names.empty() ? "" : ", ") + sub->get_name();
        known = known || sub->get_name() == argv[2];
      }
      if (!known) {
        std::fprintf(stderr, "hogel: error: unknown %s '%s'; the %ss are %s (hogel %s --help)\n",
                     argv[1], argv[2], argv[1], names.c_str(), argv[1]);
        return 2;
      }
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // Point at the help of the (sub)command that was named: "hogel report compare --help".
    std::string command;
    for (int i = 1; i < argc && i <= 2 && argv[i][0] != '-'; ++i) {
      const bool is_command = i == 1 || std::string(argv[1]) == "report";
      if (is_command) command += std::string(" ") + argv[i];
    }
    std::fprintf(stderr, "hogel: error: %s (see hogel%s --help)\n", e.what(), command.c_str());
    return 2;
  }
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hogel " HOGEL_VERSION
               ": hogel images for one-step full-parallax holographic printers"};
  app.set_version_flag("--version", "hogel " HOGEL_VERSION);
  app.require_subcommand(1);
  std::vector<hogel::cmd::Command> commands = hogel::cmd::AddJobCommands(app);
  commands.push_back(hogel::cmd::AddPreviewCommand(app));
  for (auto& c : hogel::cmd::AddReportCommands(app)) commands.push_back(c);
  commands.push_back(hogel::cmd::AddFormatsCommand(app));
  app.footer(kFooter);
  if (int code = Parse(app, commands, argc, argv); code >= 0) return code;
  try {
    for (const hogel::cmd::Command& c : commands) {
      if (c.app->parsed()) return c.run();
    }
    return 2;
  } catch (const hogel::InputError& e) {
    std::fprintf(stderr, "hogel: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hogel: error: %s\n", hogel::OneLine(e.what()).c_str());
    const hogel::Progress* p = hogel::cmd::RunningProgress();
    return p && p->Cancelled() ? 130 : 1;
  }
}
