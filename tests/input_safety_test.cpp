// Inputs that hang, crash or run away: textures referenced the Windows way or missing, devices and
// FIFOs where files belong, TOML nested or dotted beyond what a recursive parser survives, values
// too long to echo, coordinates the tracer cannot hold, and jobs whose bookkeeping alone would not
// fit in memory. Each is either handled or refused with one message naming the file.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "formats/image_files.h"
#include "formats/stats_file.h"
#include "jobs/job.h"
#include "jobs/runner.h"
#include "jobs/scene_setup.h"
#include "tests/test_util.h"

namespace hogel {
namespace {

namespace fs = std::filesystem;

std::string JobText(const std::string& mesh, const std::string& out,
                    const std::string& scene_extra = "",
                    const std::string& hologram = "hogels = [2, 2]\nprinter = \"tiny\"\n") {
  return "[scene]\nmesh = \"" + mesh + "\"\n" + scene_extra + "\n[hologram]\n" + hologram +
         "\n[method]\nname = \"2pp\"\n\n[output]\ndir = \"" + out + "\"\n";
}

const std::string kFit = "fit = { center_mm = [0.0, 0.0, -1.0], radius_mm = 3.0 }\n";

RunStats RunQuiet(const Job& job) {
  RunOptions o;
  o.show_progress = o.log = false;
  Progress progress;
  return RunJob(job, o, &progress);
}

// A textured triangle: OBJ + MTL naming `texture` as written, and the texture file at `file`.
void TexturedTriangle(const test::TempDir& dir, const std::string& texture,
                      const std::string& file) {
  test::WriteText(dir.File("tri.obj"),
                  "mtllib tri.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                  "usemtl m\nf 1/1 2/2 3/3\n");
  test::WriteText(dir.File("tri.mtl"), "newmtl m\nKd 0.5 0.5 0.5\nmap_Kd " + texture + "\n");
  if (file.empty()) return;
  EncodedImage img;
  img.width = img.height = 2;
  img.bytes = {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255};
  fs::create_directories(fs::path(dir.File(file)).parent_path());
  WriteImageFile(dir.File(file), img, FileFormat::kPng, Compression::kDeflate);
}

TEST(Textures, WindowsSeparatorsAndOtherCaseAreFound) {
  // Debian's spider names its texture ".\wal67ar_small.jpg".
  Job spider =
      ParseJob(JobText(std::string(HOGEL_TEST_MODELS) + "/OBJ/spider.obj", "/tmp/unused", kFit),
               "job.toml", "/tmp");
  SceneDesc s = BuildScene(spider);
  ASSERT_FALSE(s.texture_sources.empty());
  for (const TextureSource& t : s.texture_sources) EXPECT_TRUE(t.found) << t.reference;
  EXPECT_TRUE(s.warnings.empty());
  test::TempDir dir;
  TexturedTriangle(dir, "Maps\\TEX.PNG", "maps/tex.png");
  SceneDesc tri = BuildScene(
      ParseJob(JobText(dir.File("tri.obj"), dir.File("out"), kFit), "j.toml", dir.Path()));
  ASSERT_EQ(tri.texture_sources.size(), 1u);
  EXPECT_TRUE(tri.texture_sources[0].found);
  EXPECT_EQ(tri.texture_sources[0].path, dir.File("maps/tex.png"));
  ASSERT_EQ(tri.meshes.size(), 1u);
  EXPECT_EQ(tri.materials[size_t(tri.meshes[0].material)].texture, 0);
}

TEST(Textures, AMissingTextureIsAWarningUnlessStrict) {
  test::TempDir dir;
  TexturedTriangle(dir, "nope.png", "");
  Job job = ParseJob(JobText(dir.File("tri.obj"), dir.File("out"), kFit), "j.toml", dir.Path());
  RunStats s = RunQuiet(job);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("nope.png"), std::string::npos) << s.warnings[0];
  EXPECT_EQ(ReadStats(dir.File("out/stats.json")).warnings, s.warnings);
  nlohmann::json m = nlohmann::json::parse(test::ReadText(dir.File("out/manifest.json")));
  EXPECT_EQ(m["warnings"].size(), 1u);
  // The texture's absence is part of the job hash: once it exists, the output is another job's.
  const std::string without = s.job_hash;
  TexturedTriangle(dir, "nope.png", "nope.png");
  EXPECT_NE(JobHashWithScene(job), without);
  fs::remove(dir.File("nope.png"));
  Job strict =
      ParseJob(JobText(dir.File("tri.obj"), dir.File("strict"), kFit + "strict_textures = true\n"),
               "j.toml", dir.Path());
  try {
    RunQuiet(strict);
    ADD_FAILURE() << "strict_textures accepted a missing texture";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nope.png"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir.File("strict")));
}

TEST(Inputs, DevicesAndFifosAreRefusedNotReadForever) {
  test::TempDir dir;
  const std::string job =
      JobText(std::string(HOGEL_TEST_MODELS) + "/Collada/duck.dae", dir.File("out"), kFit,
              "hogels = [2, 2]\nprinter = \"/dev/zero\"\n");
  test::WriteText(dir.File("zero.toml"), job);
  test::CommandResult r = test::RunHogel("check " + dir.File("zero.toml"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("/dev/zero"), std::string::npos) << r.output;
  // The job file itself a FIFO (nobody writes to it: reading it would block for ever).
  ASSERT_EQ(mkfifo(dir.File("fifo.toml").c_str(), 0644), 0);
  r = test::RunHogel("check " + dir.File("fifo.toml"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("not a regular file"), std::string::npos) << r.output;
  // A texture that is a FIFO: not used, with a warning.
  TexturedTriangle(dir, "pipe.png", "");
  ASSERT_EQ(mkfifo(dir.File("pipe.png").c_str(), 0644), 0);
  SceneDesc s = BuildScene(
      ParseJob(JobText(dir.File("tri.obj"), dir.File("out"), kFit), "j.toml", dir.Path()));
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("not a regular file"), std::string::npos) << s.warnings[0];
}

TEST(Inputs, TomlTooDeepToParseSafelyIsRefused) {
  test::TempDir dir;
  auto refused = [&](const std::string& text, const std::string& fragment) {
    test::WriteText(dir.File("deep.toml"), text);
    test::CommandResult r = test::RunHogel("check " + dir.File("deep.toml"));
    EXPECT_EQ(r.exit_code, 2) << r.output.substr(0, 300);
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output.substr(0, 300);
    EXPECT_NE(r.output.find(fragment), std::string::npos) << r.output.substr(0, 300);
    EXPECT_LT(r.output.size(), 500u);
  };
  std::string dotted = "a";
  for (int i = 0; i < 100000; ++i) dotted += ".a";
  refused(dotted + " = 1\n", "dotted parts");
  refused("[" + dotted + "]\n", "dotted parts");
  refused("x = " + std::string(100000, '[') + std::string(100000, ']') + "\n", "nests");
  std::string inline_tables = "x = ";
  for (int i = 0; i < 50000; ++i) inline_tables += "{a = ";
  refused(inline_tables + "1" + std::string(50000, '}') + "\n", "nests");
  // Ordinary floats and strings with dots are not keys.
  Diagnostics d;
  EXPECT_TRUE(ConfigTable::ParseText(
      "x = [1.5, 2.5, 3.5]\ny = \"a.b.c.d.e\"\n[t]\nz = {p.q = 1.25}\n", "ok.toml", &d));
  EXPECT_TRUE(d.Empty());
  // A huge value is echoed shortened, on one line; a file beyond 1 MiB is not read at all.
  const std::string job =
      JobText(std::string(HOGEL_TEST_MODELS) + "/Collada/duck.dae", dir.File("out"), kFit);
  const size_t at = job.find("name = \"2pp\"");
  refused(std::string(job).replace(at, 12, "name = \"" + std::string(900000, 'x') + "\""),
          "(900000 bytes)");
  refused(std::string(job).replace(at, 12, "name = \"" + std::string(1400000, 'x') + "\""),
          "at most 1.0 MiB");
}

TEST(Inputs, CoordinatesTheTracerCannotHoldAreRefused) {
  test::TempDir dir;
  test::WriteText(dir.File("far.obj"), "v 0 0 0\nv 1e20 0 0\nv 0 1 0\nf 1 2 3\n");
  try {
    BuildScene(ParseJob(JobText(dir.File("far.obj"), dir.File("out")), "j.toml", dir.Path()));
    ADD_FAILURE() << "a vertex at 1e20 mm reached the tracer";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("far.obj"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("beyond"), std::string::npos) << e.what();
  }
}

TEST(Inputs, JobsTooBigAreRefusedFromWhatTheyWouldAllocate) {
  test::TempDir dir;
  const std::string duck = std::string(HOGEL_TEST_MODELS) + "/Collada/duck.dae";
  // 10^10 hogels: refused from the estimate, before any list of hogels exists.
  const std::string vast =
      JobText(duck, dir.File("vast"), kFit,
              "hogels = [100000, 100000]\n[printer]\nname = \"vast\"\nhogel_pitch_mm = 0.5\n"
              "max_hogels = [100000, 100000]\nslm_resolution_px = [4, 4]\n"
              "fov_deg = [60.0, 60.0]\nfiles = { pattern = \"{row:05}/{col:05}.{ext}\", "
              "format = \"png\", compression = \"deflate\" }\n");
  try {
    RunQuiet(ParseJob(vast, "vast.toml", dir.Path()));
    ADD_FAILURE() << "10^10 hogels accepted";
  } catch (const RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("working memory"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir.File("vast")));
  // `plan` of a job `run` refuses says so, without building what it would refuse: a level-9 DPP
  // table for a 16384 x 16384 printer (gigabytes of taps).
  test::WriteText(dir.File("dpp9.toml"),
                  "[scene]\nbuiltin = \"demo\"\n[hologram]\nhogels = [4, 4]\n"
                  "[method]\nname = \"dpp\"\nlevel = 9\n[output]\ndir = \"" +
                      dir.File("dpp9") +
                      "\"\n"
                      "[printer]\nname = \"wide\"\nhogel_pitch_mm = 1.0\nmax_hogels = [8, 8]\n"
                      "slm_resolution_px = [16384, 16384]\nfov_deg = [90.0, 90.0]\n"
                      "files = { pattern = \"{row}/{col}.{ext}\", format = \"png\", compression = "
                      "\"deflate\" }\n");
  pid_t pid = fork();
  if (pid == 0) {
    const int null = open("/dev/null", O_WRONLY);
    dup2(null, 1);
    dup2(null, 2);
    execl(HOGEL_BIN, HOGEL_BIN, "plan", dir.File("dpp9.toml").c_str(), nullptr);
    _exit(127);
  }
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);  // as `run` exits for a job too big for this machine
  EXPECT_LT(usage.ru_maxrss, 400 << 10) << "kB: plan allocated what run refuses";
  // A generous orthogonal-planes budget on a small job is what the job allocates, not the budget.
  Job generous = ParseJob(JobText(duck, dir.File("generous"), kFit) + "", "g.toml", dir.Path());
  generous.method.planes = Planes::kOrthogonal;
  generous.method.memory_budget_mb = 16000000;
  EXPECT_LT(PlanJob(generous, std::nullopt).working_memory_bytes, int64_t(1) << 30);
  EXPECT_EQ(RunQuiet(generous).hogels, 4);
}

// A job whose scene is the mesh at `mesh`, for importing it the way a run does.
Job MeshJob(const std::string& mesh, const test::TempDir& dir, const std::string& extra = "") {
  return ParseJob(JobText(mesh, dir.File("out"), kFit + extra), "j.toml", dir.Path());
}

// Imports `mesh`: true when it reads, false when it is refused with one message naming it. A
// crash of the importer would end this test process; it must come back as a refusal instead.
bool ReadsOrIsRefused(const std::string& mesh, const test::TempDir& dir, std::string* why) {
  try {
    BuildScene(MeshJob(mesh, dir));
    return true;
  } catch (const InputError& e) {
    *why = e.what();
    EXPECT_NE(why->find(mesh), std::string::npos) << *why;
    EXPECT_EQ(why->find('\n'), std::string::npos) << *why;
    return false;
  }
}

// Under the sanitizers, every seventh point (a fork of an instrumented process costs more).
#if defined(__SANITIZE_ADDRESS__)
constexpr size_t kTruncationStride = 7;
#else
constexpr size_t kTruncationStride = 1;
#endif

TEST(Meshes, EveryTruncationOfAPlyIsReadOrRefused) {
  test::TempDir dir;
  const std::string source = std::string(HOGEL_TEST_MODELS) + "/PLY/cube_uv.ply";
  const std::string bytes = test::ReadText(source);
  ASSERT_GT(bytes.size(), 1000u);
  int read = 0, refused = 0, crashed = 0;
  std::string why;
  for (size_t n = 1; n < bytes.size(); n += kTruncationStride) {
    test::WriteText(dir.File("cut.ply"), bytes.substr(0, n));
    if (ReadsOrIsRefused(dir.File("cut.ply"), dir, &why)) {
      ++read;
    } else {
      ++refused;
      crashed += why.find("crashed") != std::string::npos;
    }
  }
  // The header and most of the body announce more than a cut file holds; only cuts in the last
  // faces' trailing text leave a file that reads.
  EXPECT_GT(refused, 9 * (read + refused) / 10);
  test::WriteText(dir.File("cut.ply"), bytes.substr(0, 800));  // once an abort inside Assimp
  EXPECT_FALSE(ReadsOrIsRefused(dir.File("cut.ply"), dir, &why));
  std::printf("%d truncations of %s: %d read, %d refused, %d of those by a crash of the reader\n",
              read + refused, source.c_str(), read, refused, crashed);
}

TEST(Meshes, MutatedMeshesAreReadOrRefused) {
  test::TempDir dir;
  const std::string models = HOGEL_TEST_MODELS;
  const std::vector<std::string> sources = {
      "PLY/cube_uv.ply",  "PLY/Wuson.ply",         "OBJ/box.obj",
      "OBJ/spider.obj",   "STL/Spider_binary.stl", "STL/sphereWithHole.stl",
      "Collada/duck.dae", "OFF/Cube.off",          "glTF2/BoxTextured-glTF-Binary/BoxTextured.glb",
      "3DS/fels.3ds"};
  uint64_t state = 0x9e3779b97f4a7c15ull;  // xorshift64: the same corpus every run
  auto next = [&] {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return state;
  };
  int read = 0, refused = 0, crashed = 0, files = 0;
  std::string why;
  for (const std::string& rel : sources) {
    const std::string source = models + "/" + rel;
    if (!fs::exists(source)) continue;
    const std::string bytes = test::ReadText(source);
    const std::string ext = fs::path(source).extension().string();
    for (int k = 0; k < 45; k += int(kTruncationStride)) {
      std::string m = bytes;
      const int kind = int(next() % 3);
      if (kind == 0) {  // a few bytes overwritten
        for (int i = 0, flips = 1 + int(next() % 8); i < flips; ++i)
          m[next() % m.size()] = char(next());
      } else if (kind == 1) {  // cut short
        m.resize(size_t(next() % m.size()));
      } else {  // a stretch repeated
        const size_t at = next() % m.size(), len = 1 + next() % std::min<size_t>(64, m.size() - at);
        m.insert(at, m.substr(at, len));
      }
      const std::string file = dir.File("m" + std::to_string(k) + ext);
      test::WriteText(file, m);
      ++files;
      if (ReadsOrIsRefused(file, dir, &why)) {
        ++read;
      } else {
        ++refused;
        crashed += why.find("crashed") != std::string::npos;
      }
    }
  }
  EXPECT_GE(files, 400 / int(kTruncationStride));
  std::printf("%d mutated meshes: %d read, %d refused (%d by a crash of the reader)\n", files, read,
              refused, crashed);
}

TEST(Textures, AnUndecodableEmbeddedTextureFollowsStrictTextures) {
  test::TempDir dir;
  std::string glb = test::ReadText(std::string(HOGEL_TEST_MODELS) +
                                   "/glTF2/BoxTextured-glTF-Binary/BoxTextured.glb");
  const size_t png = glb.find("\x89PNG");
  ASSERT_NE(png, std::string::npos);
  for (size_t i = png + 8; i < png + 40; ++i) glb[i] = 'x';  // the header chunk: not a PNG now
  test::WriteText(dir.File("box.glb"), glb);
  const SceneDesc lenient = BuildScene(MeshJob(dir.File("box.glb"), dir));
  ASSERT_EQ(lenient.warnings.size(), 1u);
  EXPECT_NE(lenient.warnings[0].find("not used"), std::string::npos) << lenient.warnings[0];
  EXPECT_TRUE(lenient.textures.empty());
  try {
    BuildScene(MeshJob(dir.File("box.glb"), dir, "strict_textures = true\n"));
    ADD_FAILURE() << "strict_textures accepted an undecodable embedded texture";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("box.glb"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hogel
