// method.name = "auto": the planner on scenes whose answer is known, its determinism, and what a
// run records of it. Real scenes, real renders of the candidates, the tiny printer (64 x 48).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <set>

#include "common/error.h"
#include "common/parallel.h"
#include "jobs/method_planner.h"
#include "jobs/scene_setup.h"
#include "printers/profile.h"
#include "scene/mesh_tools.h"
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

// The candidates of one family, measured on every hogel (each rendered for certain).
std::vector<PlannerMeasure> FamilyOnEveryHogel(const Job& job, PlannerFamily family) {
  const RayScene scene(BuildScene(job));
  const PlannerResult r = PlanMethod(scene, job);
  std::vector<PlannerCandidate> ladder;
  for (const PlannerCandidate& c : PlannerCandidates(job))
    if (c.family == family) ladder.push_back(c);
  return MeasureOnEveryHogel(scene, job, ladder, r);
}

TEST(Planner, AdaptiveDppTracesWhatTheSceneNeeds) {
  // Its lines are measured, not taken from its footprint: on a plain rect nothing splits and
  // each hogel traces its coarse level only (1/16 of the finest samples where the selection is
  // dense, up to a third where the printer's pixels thin it out); a fine checkerboard far behind
  // the plate makes it refine.
  test::TempDir dir;
  const std::vector<PlannerMeasure> plain =
      FamilyOnEveryHogel(AutoJob(dir, RectScene(-0.5, 0)), PlannerFamily::kDppAdaptive);
  const std::vector<PlannerMeasure> fine =
      FamilyOnEveryHogel(AutoJob(dir, RectScene(-20, 40)), PlannerFamily::kDppAdaptive);
  ASSERT_EQ(plain.size(), fine.size());
  ASSERT_FALSE(plain.empty());
  double plain_lines = 0, fine_lines = 0;
  for (size_t i = 0; i < plain.size(); ++i) {
    const PlannerMeasure &p = plain[i], &f = fine[i];
    ASSERT_TRUE(p.rendered && f.rendered);
    EXPECT_GT(p.traced_lines_per_hogel, 0.0) << p.candidate.name;
    EXPECT_LE(p.traced_lines_per_hogel, double(p.lines_per_hogel) / 3) << p.candidate.name;
    plain_lines += p.traced_lines_per_hogel;
    fine_lines += f.traced_lines_per_hogel;
    EXPECT_LE(f.hit_lines_per_hogel, f.traced_lines_per_hogel);
    EXPECT_EQ(p.lines_per_hogel, f.lines_per_hogel);  // the same finest selection
  }
  EXPECT_GT(fine_lines, 2 * plain_lines);  // measured 3.2 x over the ladder
}

TEST(Planner, APredictionIsItsCountedWorkTimesTheCoefficients) {
  // One rule for every candidate, rendered or only priced: hogels x (work . coefficients), plus
  // DPP's table once per run. predicted_s is arithmetic on counts and fixed constants (no clock
  // is read), so it is exact and the same on every machine; what runs take is bench/'s to
  // measure.
  test::TempDir dir;
  const Job job = AutoJob(dir, RectScene(-0.5, 0));
  const PlannerResult r = Plan(job);
  const Window printer = PrinterWindow(job.printer);
  int rendered = 0, priced = 0;
  for (const PlannerMeasure& m : r.tried) {
    const std::array<double, kPlannerCoefficientCount> work = HogelWork(m, job);
    double per_hogel = 0;
    for (size_t i = 0; i < kPlannerCoefficientCount; ++i)
      per_hogel += work[i] * (r.coefficients.*kPlannerCoefficients[i].value);
    const bool dpp = m.candidate.method.name == MethodKind::kDpp;
    const double table = dpp ? double(printer.width) * printer.height *
                                   r.coefficients.table_pixel_s
                             : 0.0;
    EXPECT_NEAR(m.predicted_s, 64 * per_hogel + table, 1e-9 * m.predicted_s) << m.candidate.name;
    EXPECT_GT(m.predicted_s, 0.0) << m.candidate.name;
    (m.rendered ? rendered : priced) += 1;
  }
  EXPECT_GT(rendered, 0);
  EXPECT_GT(priced, 0);
  // Every family is on the ladders the planner searches, adaptive DPP among them.
  std::set<PlannerFamily> families;
  for (const PlannerCandidate& c : PlannerCandidates(job)) families.insert(c.family);
  EXPECT_EQ(families.size(), 5u);
  EXPECT_TRUE(families.count(PlannerFamily::kDppAdaptive));
}

TEST(Planner, SimplifiesOnlyWhatTheJobLeavesToIt) {
  test::TempDir dir;
  // A scene without meshes has nothing to simplify.
  EXPECT_EQ(Plan(AutoJob(dir, RectScene(-0.5, 0))).simplify.why, "no mesh has 4096 triangles");
  // A job that says simplify = "none" keeps its meshes; the choice survives the resolved job
  // (job.resolved.toml), so that a resumed run decides alike.
  WritePly(Icosphere({0, 0, -20}, 8, 6), dir.File("ball.ply"));  // 81 920 triangles
  const std::string mesh = "[scene]\nmesh = \"" + dir.File("ball.ply") + "\"\n";
  const Job stated = AutoJob(dir, mesh + "simplify = \"none\"\n");
  EXPECT_FALSE(PlannerDecidesSimplify(stated));
  const PlannerResult kept = Plan(stated);
  EXPECT_EQ(kept.simplify.why, "the job sets simplify");
  EXPECT_FALSE(kept.simplify.tried);
  const Job again = ParseJob(JobToToml(stated), "job.toml", dir.Path());
  EXPECT_EQ(again, stated);
  EXPECT_FALSE(PlannerDecidesSimplify(again));
  // Left out, the planner decides; on this small hologram simplifying cannot pay.
  const Job left = AutoJob(dir, mesh);
  EXPECT_TRUE(PlannerDecidesSimplify(left));
  const PlannerResult r = Plan(left);
  EXPECT_FALSE(r.simplify.chosen);
  EXPECT_EQ(r.simplify.why.rfind("not tried: it could save at most", 0), 0u) << r.simplify.why;
  EXPECT_EQ(ParseJob(JobToToml(left), "job.toml", dir.Path()), left);
  // A job of another method never leaves it to a planner.
  EXPECT_FALSE(PlannerDecidesSimplify(
      ParseJob(mesh + "[hologram]\nhogels = [2, 2]\nprinter = \"tiny\"\n[output]\ndir = \"o\"\n",
               "job.toml", dir.Path())));
}

// A checkerboard of `squares` x `squares` squares of `cell` mm at depth z, each square a grid of
// n x n quads (2 n^2 triangles), the black and the white squares two materials: an OBJ file and
// its MTL beside it. Its triangles are far finer than any view shows; its squares are not.
void WriteFineChecker(const std::string& path, int squares, double cell, double z, int n) {
  std::FILE* mtl = std::fopen((path + ".mtl").c_str(), "w");
  std::fprintf(mtl, "newmtl white\nKd 0.9 0.9 0.9\nnewmtl black\nKd 0.05 0.05 0.05\n");
  std::fclose(mtl);
  std::FILE* obj = std::fopen(path.c_str(), "w");
  const std::string name = fs::path(path).filename().string();
  std::fprintf(obj, "mtllib %s.mtl\n", name.c_str());
  const double half = squares * cell / 2;
  int64_t base = 1;
  for (int colour = 0; colour < 2; ++colour) {
    std::fprintf(obj, "usemtl %s\n", colour == 0 ? "white" : "black");
    for (int j = 0; j < squares; ++j)
      for (int i = 0; i < squares; ++i) {
        if ((i + j) % 2 != colour) continue;
        for (int y = 0; y <= n; ++y)
          for (int x = 0; x <= n; ++x)
            std::fprintf(obj, "v %.6f %.6f %.6f\n", -half + (i + double(x) / n) * cell,
                         -half + (j + double(y) / n) * cell, z);
        for (int y = 0; y < n; ++y)
          for (int x = 0; x < n; ++x) {
            const int64_t a = base + y * (n + 1) + x, b = a + 1, c = a + n + 1, d = c + 1;
            std::fprintf(obj, "f %lld %lld %lld\nf %lld %lld %lld\n", (long long)a,
                         (long long)b, (long long)d, (long long)a, (long long)d, (long long)c);
          }
        base += (n + 1) * (n + 1);
      }
  }
  std::fclose(obj);
}

TEST(Planner, SimplifiesAMeshWhoseTrianglesNoViewSees) {
  // 204 800 triangles on a flat, evenly lit checkerboard behind the plate: simplified (each
  // square to a few triangles, their borders kept), its views hardly change, and on 40 x 40
  // hogels the traversal it saves outweighs simplifying. The run traces the simplified scene and
  // records it; a resumed run decides alike.
  test::TempDir dir;
  WriteFineChecker(dir.File("checker.obj"), 40, 2.0, -20, 8);
  const Job job = AutoJob(dir,
                          "[scene]\nmesh = \"" + dir.File("checker.obj") +
                              "\"\nspecular = 0.0\nambient = 1.0\nbackground = [0.0, 0.0, 0.0]\n",
                          -1, 40);
  const RayScene scene(BuildScene(job));
  ASSERT_EQ(scene.Triangles(), 204800);
  Job resolved = job;
  const std::optional<PlannerResult> r = ResolvePlannedMethod(scene, &resolved);
  ASSERT_TRUE(r);
  ASSERT_TRUE(r->simplify.tried) << r->simplify.why;
  EXPECT_TRUE(r->simplify.chosen) << r->simplify.why;
  ASSERT_TRUE(r->simplified_scene);
  EXPECT_LT(r->simplified_scene->Triangles(), 204800 / 10);
  EXPECT_TRUE(Chosen(*r).candidate.simplify);
  EXPECT_LE(Chosen(*r).cost_db, 0.8 * r->target_db);
  EXPECT_EQ(resolved.scene.simplify, SimplifyMode::kAuto);
  const RunStats s = test::RunQuietly(job);
  EXPECT_EQ(s.planner_choice, Chosen(*r).candidate.name);
  EXPECT_EQ(s.triangles_before_simplify, 204800);
  EXPECT_EQ(s.triangles, r->simplified_scene->Triangles());
  const RunStats again = test::RunQuietly(job, 0, /*resume=*/true);
  EXPECT_EQ(again.hogels_resumed, 1600);
  EXPECT_EQ(again.triangles, s.triangles);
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
