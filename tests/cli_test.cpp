// The command line's conventions: --version and examples in every --help, exit code 2 with the
// "hogel: error:" prefix for every command-line mistake, -j/-q wherever work is done, `run --out`,
// machine-readable `plan --json` and `check --json`, numbers parsed without overflow, unknown
// commands and misspelt keys named, `check` loading the mesh, defaults that follow the printer, and
// Ctrl-C while a scene loads.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "formats/stats_file.h"
#include "tests/test_util.h"

namespace hogel {
namespace {

namespace fs = std::filesystem;

const std::string kDuck = std::string(HOGEL_TEST_MODELS) + "/Collada/duck.dae";

std::string JobText(const std::string& out,
                    const std::string& method = "name = \"2pp\"\nwindow = [16, 12]\n",
                    const std::string& mesh = kDuck) {
  return "[scene]\nmesh = \"" + mesh +
         "\"\nfit = { center_mm = [0.0, 0.0, -1.0], radius_mm = 3.0 }\n"
         "\n[hologram]\nhogels = [4, 3]\nprinter = \"tiny\"\n\n[method]\n" +
         method + "\n[output]\ndir = \"" + out + "\"\n";
}

std::string Write(const test::TempDir& dir, const std::string& name, const std::string& text) {
  test::WriteText(dir.File(name), text);
  return dir.File(name);
}

void ExpectUsageError(const std::string& args, const std::string& fragment) {
  test::CommandResult r = test::RunHogel(args);
  EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
  EXPECT_EQ(r.output.rfind("hogel: error: ", 0), 0u) << args << "\n" << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << args << "\n" << r.output;
  EXPECT_NE(r.output.find(fragment), std::string::npos) << args << "\n" << r.output;
}

TEST(Cli, VersionAndExamplesInEveryHelp) {
  test::CommandResult v = test::RunHogel("--version");
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_EQ(v.output, std::string("hogel ") + HOGEL_VERSION + "\n");
  for (const std::string command :
       {"", "run", "plan", "check", "preview", "report", "report compare", "report stability",
        "report sample-counts", "formats"}) {
    test::CommandResult h = test::RunHogel(command + " --help");
    EXPECT_EQ(h.exit_code, 0) << command;
    EXPECT_NE(h.output.find(std::string("hogel ") + HOGEL_VERSION), std::string::npos) << command;
    if (command.empty()) continue;
    EXPECT_NE(h.output.find("Examples:\n  hogel " + command), std::string::npos) << command << "\n"
                                                                                 << h.output;
    // Each command shows its own examples, not every command's.
    if (command != "preview") {
      EXPECT_EQ(h.output.find("hogel preview out/demo --sweep"), std::string::npos) << command;
    }
  }
}

TEST(Cli, EveryCommandLineMistakeIsExitTwoWithOneMessage) {
  test::TempDir dir;
  const std::string job = Write(dir, "job.toml", JobText(dir.File("out")));
  ExpectUsageError("frobnicate", "unknown command 'frobnicate'");
  ExpectUsageError("run", "JOB is required");
  ExpectUsageError("run " + job + " --frob", "--frob");
  ExpectUsageError("run " + job + " -j many", "many");
  ExpectUsageError("run " + job + " -j 5000", "5000");
  ExpectUsageError("report", "subcommand");
  ExpectUsageError("report frob",
                   "unknown report 'frob'; the reports are sample-counts, compare, stability");
  // Numbers are parsed without overflow: the text is echoed, never a wrapped value.
  ExpectUsageError("run " + job + " --hogels 0,0,99999999999,2", "\"0,0,99999999999,2\"");
  ExpectUsageError("run " + job + " --hogels 0,0,4", "COL0,ROW0,COL1,ROW1");
  ExpectUsageError("run " + job + " --hogels 0,0,4,3,", "COL0,ROW0,COL1,ROW1");
  ExpectUsageError("preview " + dir.File("out") + " --grid 99999999999x2", "--grid");
  ExpectUsageError("preview " + dir.File("out") + " --hogel 1,-1", "--hogel");
  ExpectUsageError("preview " + dir.File("out") + " --eye 0,0,300,x", "--eye");
  ExpectUsageError("preview " + dir.File("out") + " --subsamples 0", "--subsamples");
  ExpectUsageError("report compare " + job + " --details 2,x", "--details");
  ExpectUsageError("report compare " + job + " --details 0", "detail factors in (0, 64)");
  EXPECT_FALSE(fs::exists(dir.File("out")));
}

TEST(Cli, ThreadsQuietAndOutEverywhereWorkIsDone) {
  test::TempDir dir;
  const std::string job = Write(dir, "job.toml", JobText(dir.File("unused")));
  test::CommandResult r = test::RunHogel("run " + job + " -j 1 -q --out " + dir.File("elsewhere"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "");
  EXPECT_FALSE(fs::exists(dir.File("unused")));
  EXPECT_EQ(ReadStats(dir.File("elsewhere/stats.json")).threads, 1);
  r = test::RunHogel("run " + job + " --threads 2 --quiet --out " + dir.File("elsewhere"));
  EXPECT_EQ(ReadStats(dir.File("elsewhere/stats.json")).threads, 2) << r.output;
  r = test::RunHogel("preview " + dir.File("elsewhere") + " -j 1 -q --no-truth");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir.File("elsewhere/preview.png")));
  // The preview pyramid: a level asked for is read; one the run did not write is refused with the
  // ones it did; --exact and --pyramid together are a command-line mistake.
  r = test::RunHogel("preview " + dir.File("elsewhere") + " -q --no-truth --pyramid 16 -o " +
                     dir.File("p16.png"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("reading pyramid level 1/16 (--pyramid)"), std::string::npos) << r.output;
  r = test::RunHogel("preview " + dir.File("elsewhere") + " -q --no-truth --pyramid 8");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("this run's pyramid has the levels 4 16"), std::string::npos) << r.output;
  r = test::RunHogel("preview " + dir.File("elsewhere") + " -q --no-truth --exact --pyramid 4");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = test::RunHogel("plan " + job + " -j 1");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  r = test::RunHogel("report sample-counts -j 1 -q --out " + dir.File("counts"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "");
}

// `plan` explains an "auto" window in one line per step and chooses what `run` then uses.
TEST(Cli, PlanExplainsAutoAndRunAgrees) {
  test::TempDir dir;
  const std::string job =
      Write(dir, "job.toml", JobText(dir.File("out"), "name = \"2pp\"\nwindow = \"auto\"\n"));
  test::CommandResult r = test::RunHogel("plan " + job);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* line :
       {"auto depth: ", "auto spacing: ", "auto window: ", "auto dpp frequency: "}) {
    EXPECT_NE(r.output.find(line), std::string::npos) << line << "\n" << r.output;
  }
  r = test::RunHogel("plan --json " + job);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json plan = nlohmann::json::parse(r.output);
  ASSERT_EQ(plan["auto"]["reasoning"].size(), 4u);
  r = test::RunHogel("run -q " + job);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const RunStats stats = ReadStats(dir.File("out/stats.json"));
  const std::string window =
      "window: " + std::to_string(stats.window_w) + " x " + std::to_string(stats.window_h);
  EXPECT_NE(plan["auto"]["reasoning"][2].get<std::string>().find(window), std::string::npos)
      << window << " vs " << plan["auto"]["reasoning"][2];
  EXPECT_EQ(stats.resolution, plan["auto"]["reasoning"].get<std::vector<std::string>>());
}

TEST(Cli, PlanAndCheckSpeakJson) {
  test::TempDir dir;
  const std::string job =
      Write(dir, "job.toml", JobText(dir.File("out"), "name = \"dpp\"\nlevel = 3\n"));
  test::CommandResult r = test::RunHogel("plan --json " + job);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json plan = nlohmann::json::parse(r.output);
  EXPECT_EQ(plan["hogels"], 12);
  EXPECT_EQ(plan["method"], "dpp");
  EXPECT_EQ(plan["dpp"]["level"], 3);
  EXPECT_GT(plan["dpp"]["directions"].get<int>(), 0);
  EXPECT_TRUE(plan["refused"].is_null());
  for (const char* key :
       {"samples_per_hogel", "samples_total", "printer_pixels", "files", "bytes_uncompressed",
        "working_memory_bytes", "output_dir", "hogel_grid"}) {
    EXPECT_TRUE(plan.contains(key)) << key;
  }
  r = test::RunHogel("check --json " + job);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json check = nlohmann::json::parse(r.output);
  EXPECT_EQ(check["ok"], true);
  EXPECT_GT(check["triangles"].get<int>(), 1000);
  EXPECT_EQ(check["textures"].size(), 1u);  // the duck's texture file
  EXPECT_EQ(check["job_hash"].get<std::string>().size(), 16u);
  // A bad job: the errors as data, with their lines, and exit 2.
  const std::string bad =
      Write(dir, "bad.toml",
            JobText(dir.File("out"), "name = \"2pp\"\nwindow = [0, 12]\nfliter = \"nearest\"\n"));
  r = test::RunHogel("check --json " + bad);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  nlohmann::json failed = nlohmann::json::parse(r.output);
  EXPECT_EQ(failed["ok"], false);
  ASSERT_EQ(failed["errors"].size(), 2u) << r.output;
  EXPECT_EQ(failed["errors"][0]["file"], bad);
  EXPECT_GT(failed["errors"][0]["line"].get<int>(), 0);
}

TEST(Cli, MisspeltKeysAndCrossFieldProblemsAreReportedTogether) {
  test::TempDir dir;
  // A misspelt key, and a grid beyond the printer (a cross-field check): both, in one pass.
  std::string text =
      JobText(dir.File("out"), "name = \"2pp\"\nwindow = [16, 12]\nfliter = \"nearest\"\n");
  text.replace(text.find("hogels = [4, 3]"), 15, "hogels = [65, 3]");
  test::CommandResult r = test::RunHogel("check " + Write(dir, "job.toml", text));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown key 'method.fliter'; did you mean 'filter'?"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("at most [64, 64]"), std::string::npos) << r.output;
}

TEST(Cli, CheckLoadsTheMeshAndItsTextures) {
  test::TempDir dir;
  test::WriteText(dir.File("corrupt.obj"), "v 1 2\nf 1 2 x\n\x01\x02 garbage\n");
  test::CommandResult r = test::RunHogel(
      "check " + Write(dir, "job.toml",
                       JobText(dir.File("out"), "name = \"2pp\"\n", dir.File("corrupt.obj"))));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("corrupt.obj"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir.File("out")));
}

TEST(Cli, DefaultsFollowThePrinter) {
  test::TempDir dir;
  // tiny is 64 x 48: a bare 2pp job traces 16 x 12, a bare dpp job matches 16 x 12.
  test::CommandResult r = test::RunHogel(
      "plan --json " + Write(dir, "a.toml", JobText(dir.File("out"), "name = \"2pp\"\n")));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(nlohmann::json::parse(r.output)["window"], nlohmann::json({16, 12}));
  r = test::RunHogel("plan " + dir.File("a.toml"));
  EXPECT_NE(r.output.find("a quarter of the printer's 64x48 per axis"), std::string::npos)
      << r.output;
  r = test::RunHogel("plan --json " +
                     Write(dir, "b.toml", JobText(dir.File("out"), "name = \"dpp\"\n")));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json dpp = nlohmann::json::parse(r.output);
  EXPECT_EQ(dpp["dpp"]["n2"], 16 * 12);
  EXPECT_LT(dpp["dpp"]["directions"].get<int>(), 64 * 48)
      << "no more samples than the printer has pixels";
}

TEST(Cli, CtrlCWhileLoadingStopsAtOnce) {
  test::TempDir dir;
  // A mesh that takes a while to read: a few hundred thousand triangles of text.
  {
    std::string obj;
    for (int i = 0; i < 1500000; ++i) {
      obj += "v " + std::to_string(i % 1000) + " " + std::to_string(i / 1000) + " " +
             std::to_string(i % 7) + "\n";
    }
    for (int i = 1; i + 1001 < 1500000; i += 3) {
      obj += "f " + std::to_string(i) + " " + std::to_string(i + 1) + " " +
             std::to_string(i + 1000) + "\n";
    }
    test::WriteText(dir.File("big.obj"), obj);
  }
  const std::string job =
      Write(dir, "job.toml", JobText(dir.File("out"), "name = \"2pp\"\n", dir.File("big.obj")));
  // The run's log, in which `scene: N triangles, loaded in ...` marks the end of the import.
  const std::string log = dir.File("run.log");
  pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);  // its own process group, as a terminal's foreground job
    const int null = open("/dev/null", O_WRONLY);
    const int err = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(null, 1);
    dup2(err, 2);
    execl(HOGEL_BIN, HOGEL_BIN, "run", job.c_str(), nullptr);
    _exit(127);
  }
  setpgid(pid, pid);
  // The mesh is imported in a child process of the run (scene/mesh_import.cpp): wait until
  // that child has grown past what start-up needs, however slowly this machine runs today.
  auto rss_mb = [](pid_t p) {
    std::ifstream status("/proc/" + std::to_string(p) + "/status");
    std::string key;
    long kb = 0;
    while (status >> key) {
      if (key == "VmRSS:") {
        status >> kb;
        break;
      }
    }
    return kb / 1024;
  };
  auto importer = [pid]() -> pid_t {
    std::ifstream children("/proc/" + std::to_string(pid) + "/task/" + std::to_string(pid) +
                           "/children");
    pid_t child = 0;
    return children >> child ? child : 0;
  };
  // No deadline (ctest's timeout catches a hang): the only way out before 300 MB is the run ending.
  bool ended = false;
  pid_t child = 0;
  while (!ended && (child == 0 || rss_mb(child) < 300)) {
    child = importer();
    int early = 0;
    ended = waitpid(pid, &early, WNOHANG) == pid;
    if (!ended) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_FALSE(ended) << "the run ended before its import grew past 300 MB:\n"
                      << test::ReadText(log);
  // Still importing when the signal goes out: the end-of-import line is not in the log yet.
  ASSERT_EQ(test::ReadText(log).find("scene: "), std::string::npos) << "the import ended too soon";
  kill(-pid, SIGINT);  // Ctrl-C: the terminal signals the whole foreground group
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  // Without a clock: the run stopped inside the import, so the import never logged its end.
  const std::string text = test::ReadText(log);
  EXPECT_EQ(text.find("scene: "), std::string::npos) << "stopped at once, not after loading:\n"
                                                     << text;
  // The importer went too (it is not this test's child: init reaps it).
  for (int i = 0; i < 500 && rss_mb(child) > 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(rss_mb(child), 0) << "the import went on after the run stopped";
  EXPECT_FALSE(fs::exists(dir.File("out")));
}

}  // namespace
}  // namespace hogel
