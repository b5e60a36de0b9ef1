// method.name = "auto": the planner on scenes whose answer is known, its determinism, and what a
// run records of it. Real scenes, real renders of the candidates, the tiny printer (64 x 48).
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "common/error.h"
#include "common/parallel.h"
#include "jobs/method_planner.h"
#include "jobs/scene_setup.h"
#include "run_util.h"
#include "test_util.h"

namespace hogel {
namespace {

namespace fs = std::filesystem;

// A rect filling the view at depth z: plain (checker 0) or a checkerboard of `checker` squares
// across its 400 mm.
std::string RectScene(double z, int checker) {
  return "[scene]\nambient = 1.0\nbackground = [0.0, 0.0, 0.0]\n[[scene.objects]]\ntype = "
         "\"rect\"\ncenter_mm = [0.0, 0.0, " +
         std::to_string(z) + "]\nsize_mm = [400.0, 400.0]\nchecker = " + std::to_string(checker) +
         "\nspecular = 0.0\n";
}

Job AutoJob(const test::TempDir& dir, const std::string& scene, double target = -1,
            int hogels = 8) {
  std::string text = scene + "[hologram]\nhogels = [" + std::to_string(hogels) + ", " +
                     std::to_string(hogels) + "]\nprinter = \"tiny\"\n[method]\nname = \"auto\"\n";
  if (target >= 0) text += "within_floor_db = " + std::to_string(target) + "\n";
  text += "[output]\ndir = \"" + dir.File("out") + "\"\n";
  return ParseJob(text, "job.toml", dir.Path());
}

PlannerResult Plan(const Job& job) {
  const RayScene scene(BuildScene(job));
  return PlanMethod(scene, job);
}

const PlannerMeasure& Chosen(const PlannerResult& r) {
  return r.tried[size_t(r.chosen)];
}

TEST(Planner, AFlatPlainRectGetsTheCoarsestRung) {
  test::TempDir dir;
  // Every direction sees the same colour: every candidate is the floor.
  const PlannerResult r = Plan(AutoJob(dir, RectScene(-0.5, 0)));
  ASSERT_GE(r.chosen, 0);
  EXPECT_EQ(Chosen(r).candidate.rung, 0) << Chosen(r).candidate.name;
  EXPECT_NEAR(Chosen(r).cost_db, 0.0, 1e-9);
  EXPECT_NE(Chosen(r).candidate.method.name, MethodKind::kDirect);
}

TEST(Planner, FineTextureFarBehindThePlateNeedsMoreSamples) {
  test::TempDir dir;
  const PlannerResult plain = Plan(AutoJob(dir, RectScene(-0.5, 0)));
  const PlannerResult fine = Plan(AutoJob(dir, RectScene(-20, 40)));
  EXPECT_GT(Chosen(fine).predicted_samples, Chosen(plain).predicted_samples)
      << Chosen(fine).candidate.name << " against " << Chosen(plain).candidate.name;
  EXPECT_LE(Chosen(fine).cost_db, fine.target_db);
  // Its reasoning names the sample, every rendered candidate and the choice.
  const std::vector<std::string> lines = fine.Explain();
  ASSERT_GE(lines.size(), 3u);
  EXPECT_NE(lines.front().find("sample: "), std::string::npos) << lines.front();
  EXPECT_NE(lines.back().find("chose " + Chosen(fine).candidate.name), std::string::npos);
}

TEST(Planner, ATargetOfZeroChoosesDirect) {
  test::TempDir dir;
  const PlannerResult r = Plan(AutoJob(dir, RectScene(-40, 160), 0.0));
  EXPECT_EQ(Chosen(r).candidate.method.name, MethodKind::kDirect);
  EXPECT_EQ(r.method.name, MethodKind::kDirect);
}

TEST(Planner, ALooserTargetNeverCostsMore) {
  test::TempDir dir;
  double last = std::numeric_limits<double>::infinity();
  for (double target : {0.02, 0.1, 0.5, 2.0}) {
    const PlannerResult r = Plan(AutoJob(dir, RectScene(-40, 160), target));
    EXPECT_LE(Chosen(r).predicted_s, last)
        << "target " << target << ": " << Chosen(r).candidate.name;
    last = Chosen(r).predicted_s;
  }
}

TEST(Planner, TheSameChoiceOnEveryRerunAndThreadCount) {
  test::TempDir dir;
  const Job job = AutoJob(dir, "[scene]\nbuiltin = \"demo\"\n");
  std::set<std::string> chosen;
  std::vector<double> costs;
  for (int threads : {1, 2, 0, 2}) {
    ThreadLimit limit(threads);
    const PlannerResult r = Plan(job);
    chosen.insert(Chosen(r).candidate.name);
    costs.push_back(Chosen(r).cost_db);
  }
  EXPECT_EQ(chosen.size(), 1u) << *chosen.begin() << " and " << *chosen.rbegin();
  for (double c : costs) EXPECT_EQ(c, costs.front()) << "the measurement is not deterministic";
}

TEST(Planner, ARunRecordsItsChoiceAndSample) {
  test::TempDir dir;
  const Job job = AutoJob(dir, "[scene]\nbuiltin = \"demo\"\n");
  const RunStats s = test::RunQuietly(job);
  const PlannerResult r = Plan(job);
  EXPECT_EQ(s.planner_choice, Chosen(r).candidate.name);
  EXPECT_EQ(s.method, Chosen(r).candidate.method.name);
  EXPECT_DOUBLE_EQ(s.planner_cost_db, Chosen(r).cost_db);
  EXPECT_EQ(s.planner_sample.size(), r.sample.size());
  EXPECT_EQ(s.planner.size(), r.Explain().size());
  EXPECT_GT(s.planner_prepass_lines, 0);
  const RunStats read = ReadStats(dir.File("out/stats.json"));
  EXPECT_EQ(read.planner_choice, s.planner_choice);
  EXPECT_EQ(read.planner_sample, s.planner_sample);
  // The job as written keeps "auto": its hash is not the chosen configuration's.
  const std::string resolved = test::ReadText(dir.File("out/job.resolved.toml"));
  EXPECT_NE(resolved.find("name = \"auto\""), std::string::npos) << resolved;
  Job fixed = job;
  fixed.method = r.method;
  EXPECT_NE(JobHash(fixed, {}), JobHash(job, {}));
  // A resumed run plans again and finds the folder's configuration: nothing is redone.
  const RunStats again = test::RunQuietly(job, 0, /*resume=*/true);
  EXPECT_EQ(again.hogels, 0);
  EXPECT_EQ(again.hogels_resumed, 64);
}

TEST(Planner, AutoTakesNoKeysItChooses) {
  test::TempDir dir;
  const std::string text =
      "[scene]\nbuiltin = \"demo\"\n[hologram]\nhogels = [4, 4]\nprinter = \"tiny\"\n"
      "[method]\nname = \"auto\"\nwindow = [16, 12]\n[output]\ndir = \"out\"\n";
  try {
    ParseJob(text, "job.toml", dir.Path());
    FAIL() << "accepted a window beside name = \"auto\"";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("job.toml:8"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cannot be combined with name = \"auto\""),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(
      ParseJob("[scene]\nbuiltin = \"demo\"\n[hologram]\nhogels = [4, 4]\nprinter = "
               "\"tiny\"\n[method]\nname = \"auto\"\nwithin_floor_db = -1\n[output]\ndir = "
               "\"out\"\n",
               "job.toml", dir.Path()),
      InputError);
  // Any method's key is refused, a misspelt target is named with the key it resembles.
  for (const auto& [key, message] :
       std::vector<std::pair<std::string, std::string>>{
           {"kernel = \"depth\"", "'method.kernel' cannot be combined with name = \"auto\""},
           {"ortho_spacing = 2.0", "'method.ortho_spacing' cannot be combined"},
           {"within_flor_db = 0.2", "did you mean 'within_floor_db'?"}}) {
    try {
      ParseJob("[scene]\nbuiltin = \"demo\"\n[hologram]\nhogels = [4, 4]\nprinter = "
               "\"tiny\"\n[method]\nname = \"auto\"\n" +
                   key + "\n[output]\ndir = \"out\"\n",
               "job.toml", dir.Path());
      ADD_FAILURE() << "accepted " << key;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("job.toml:8"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace hogel
