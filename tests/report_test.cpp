// Reports: the seed's tables to their printed digits, a compare run whose numbers are its stats
// files', the documented refusals of the stability sweep, and every page in headless Chromium.
#include <gtest/gtest.h>

#include <algorithm>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>

#include <nlohmann/json.hpp>

#include "common/process.h"
#include "formats/stats_file.h"
#include "jobs/job.h"
#include "preview/views.h"
#include "reports/compare.h"
#include "reports/sample_counts.h"
#include "reports/stability.h"
#include "tests/test_util.h"

namespace hogel {
namespace {

namespace fs = std::filesystem;

std::string FileUrl(const std::string& path) {
  std::string url = "file://";
  for (unsigned char c : path) {
    if (std::isalnum(c) || c == '/' || c == '-' || c == '_' || c == '.') {
      url += char(c);
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      url += buf;
    }
  }
  return url;
}

std::string DumpDom(const std::string& page, const std::string& profile) {
  ProgramResult r =
      RunProgram({"timeout", "120", "/usr/bin/chromium", "--headless", "--no-sandbox",
                  "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--user-data-dir=" + profile, "--dump-dom", FileUrl(page)});
  return r.output;
}

// RFC 4180, strictly: quoted fields may hold commas, quotes (doubled) and line breaks; an unquoted
// field may hold no quote. Returns the rows; fails the test on a malformed file.
std::vector<std::vector<std::string>> ParseCsvStrictly(const std::string& text,
                                                       const std::string& name) {
  std::vector<std::vector<std::string>> rows(1);
  std::string field;
  bool quoted = false, was_quoted = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
      continue;
    }
    if (c == '"') {
      EXPECT_TRUE(field.empty() && !was_quoted) << name << ": a quote inside an unquoted field";
      quoted = was_quoted = true;
    } else if (c == ',') {
      rows.back().push_back(field);
      field.clear();
      was_quoted = false;
    } else if (c == '\n') {
      rows.back().push_back(field);
      field.clear();
      was_quoted = false;
      rows.emplace_back();
    } else {
      EXPECT_FALSE(was_quoted) << name << ": text after a closing quote";
      field += c;
    }
  }
  EXPECT_FALSE(quoted) << name << ": an unclosed quote";
  EXPECT_TRUE(rows.back().empty() && field.empty()) << name << ": the last line has no newline";
  rows.pop_back();
  return rows;
}

// Every CSV below `dir` has the header's column count on every row.
int ExpectCsvsWellFormed(const std::string& dir) {
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().extension() != ".csv") continue;
    ++files;
    const auto rows = ParseCsvStrictly(test::ReadText(e.path().string()), e.path().string());
    EXPECT_GE(rows.size(), 2u) << e.path();
    for (size_t r = 1; r < rows.size(); ++r) {
      EXPECT_EQ(rows[r].size(), rows[0].size()) << e.path() << " row " << r;
    }
  }
  return files;
}

TEST(Report, CsvParserIsStrict) {
  EXPECT_EQ(ParseCsvStrictly("a,\"b, c\",\"say \"\"hi\"\"\"\n", "ok"),
            (std::vector<std::vector<std::string>>{{"a", "b, c", "say \"hi\""}}));
  // The malformed files the reports used to write: a comma inside an unquoted field.
  const auto rows = ParseCsvStrictly("series,x,y\nDPP, window,1,2\n", "old");
  EXPECT_NE(rows[1].size(), rows[0].size());
}

void ExpectPageRenders(const std::string& page, const std::string& title,
                       const test::TempDir& dir) {
  ASSERT_TRUE(fs::exists("/usr/bin/chromium")) << "scripts/deps.sh installs chromium";
  std::string dom = DumpDom(page, dir.File("chrome"));
  EXPECT_NE(dom.find("id=\"report-title\">" + title), std::string::npos) << dom.substr(0, 300);
  EXPECT_NE(dom.find("<svg"), std::string::npos) << "the charts are in the page";
}

TEST(Report, Table61MatchesTheSeed) {
  std::vector<Table61Row> rows = Table61(32);
  auto at = [&](double fov) {
    for (const auto& r : rows)
      if (r.fov_deg == fov) return r;
    throw std::runtime_error("no row");
  };
  EXPECT_NEAR(at(90).ratio_seed, 0.555, 5e-4);
  EXPECT_NEAR(at(110).ratio_seed, 0.386, 5e-4);
  EXPECT_NEAR(at(90).n2_omega, 4.000, 5e-4);
  EXPECT_NEAR(at(110).n2_omega, 8.158, 5e-4);
  EXPECT_NEAR(at(90).d_omega_seed, 2.221, 5e-4);
  EXPECT_NEAR(at(110).d_omega_seed, 3.145, 5e-4);
  EXPECT_LT(at(110).ratio_exact, at(110).ratio_seed);  // the exact window is smaller
  for (const auto& r : rows) {
    EXPECT_GE(r.level, 0) << r.fov_deg;
    EXPECT_GE(r.frequency, 1) << r.fov_deg;
    // Any frequency steps far more finely than the levels: never more samples than at the level.
    EXPECT_LE(r.d_window, r.d_window_level) << r.fov_deg;
    EXPECT_GE(r.d_cone, r.d_window);
  }
}

TEST(Report, Table62MatchesTheSeed) {
  const int seed[] = {1, 2, 3, 5, 8, 11, 14, 18, 23, 28, 34, 42, 50, 60, 71, 84};
  std::vector<Table62Row> rows = Table62(1280, 1024, 6);
  ASSERT_EQ(rows.size(), 16u);
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(std::lround(100 * rows[i].saving_2pp), seed[i]) << rows[i].fov_x_deg << " deg";
    // DPP saves less (at narrow fields both save about nothing; there they agree within 0.1%).
    if (rows[i].fov_x_deg >= 60) {
      EXPECT_LT(rows[i].saving_dpp, rows[i].saving_2pp) << rows[i].fov_x_deg;
    } else {
      EXPECT_NEAR(rows[i].saving_dpp, rows[i].saving_2pp, 0.01) << rows[i].fov_x_deg;
    }
  }
}

TEST(Report, SampleCountsPage) {
  test::TempDir dir;
  // A folder name a shell would expand: gnuplot must get it as it is.
  const std::string out = dir.File("counts $x 'q'");
  WriteSampleCountsReport(out, LoadPrinter(FindPrinterFile("seed-2mm", ".")));
  for (const char* f :
       {"index.html", "table61.csv", "table62.csv", "sample_counts.json", "table61_ratio.svg",
        "table61_ratio.csv", "table62_savings.svg", "table61_counts.csv", "table62_savings.csv"}) {
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  }
  EXPECT_GE(ExpectCsvsWellFormed(out), 5);
  ExpectPageRenders(out + "/index.html", "hogel report: sample counts", dir);
}

TEST(Report, CompareNumbersAreTheStatsFiles) {
  test::TempDir dir;
  std::string text = test::ReadText(test::SourcePath("jobs/compare-small.toml"));
  text.replace(text.find("hogels = [12, 12]"), 17, "hogels = [6, 6]");
  Job job = ParseJob(text, "job.toml", dir.Path());
  const CompareReport report = RunCompareReport(job, dir.File("cmp"), false);
  const std::vector<CompareRow>& rows = report.rows;
  ASSERT_EQ(rows.size(), CompareConfigurations(job).size() + 1) << "and the direct reference";
  EXPECT_EQ(rows.back().name, "direct");
  nlohmann::json doc = nlohmann::json::parse(test::ReadText(dir.File("cmp/compare.json")));
  const nlohmann::json& j = doc["configurations"];
  ASSERT_EQ(j.size(), rows.size());
  ASSERT_GE(doc["eyes_mm"].size(), 9u) << "on axis, edges and corners";
  EXPECT_EQ(doc["subsamples"].get<int>(), kDefaultSubsamples);
  int pareto = 0;
  for (const auto& r : j) {
    RunStats s = ReadStats(dir.File("cmp/" + r["stats"].get<std::string>()));
    EXPECT_EQ(r["samples_traced"].get<int64_t>(), s.samples_traced) << r["name"];
    EXPECT_EQ(r["bytes_on_disk"].get<int64_t>(), s.bytes_on_disk);
    EXPECT_EQ(r["bytes_uncompressed"].get<int64_t>(), s.bytes_uncompressed);
    EXPECT_DOUBLE_EQ(r["total_wall_s"].get<double>(), s.total_wall_s);
    EXPECT_EQ(r["job_hash"], s.job_hash);
    const int64_t expected = s.planes == Planes::kOrthogonal ? s.ortho_lattice_samples
                                                             : s.samples_traced + s.lines_culled;
    EXPECT_EQ(r["samples"].get<int64_t>(), expected);
    // The spread is the per-eye numbers' and the mean lies inside it.
    const std::vector<double> eyes = r["eye_psnr_db"].get<std::vector<double>>();
    ASSERT_EQ(eyes.size(), doc["eyes_mm"].size());
    EXPECT_DOUBLE_EQ(r["view_psnr_min_db"].get<double>(),
                     *std::min_element(eyes.begin(), eyes.end()));
    EXPECT_DOUBLE_EQ(r["view_psnr_max_db"].get<double>(),
                     *std::max_element(eyes.begin(), eyes.end()));
    EXPECT_LE(r["view_psnr_min_db"].get<double>(), r["view_psnr_db"].get<double>());
    EXPECT_GE(r["view_psnr_max_db"].get<double>(), r["view_psnr_db"].get<double>());
    EXPECT_GT(r["view_psnr_db"].get<double>(), 10.0);
    EXPECT_GE(r["over_floor_db"].get<double>(), 0.0);
    EXPECT_LE(r["over_floor_db"].get<double>(), r["over_floor_max_db"].get<double>());
    pareto += r["pareto"].get<bool>();
  }
  EXPECT_GE(pareto, 1);
  // A mesh scene: the simplified configurations ran on fewer triangles (the duck has 4212, one
  // mesh, so it is simplified), every other one on the full mesh.
  int simplified = 0;
  for (const auto& r : j) {
    if (r["simplify_detail"].is_null()) {
      EXPECT_EQ(r["triangles"].get<int64_t>(), 4212) << r["name"];
    } else {
      ++simplified;
      EXPECT_LT(r["triangles"].get<int64_t>(), 4212) << r["name"];
      EXPECT_NE(r["name"].get<std::string>().find("-simplify-"), std::string::npos);
    }
  }
  EXPECT_EQ(simplified, 2);
  // Adaptive DPP at two tolerances: never more samples than all its levels hold (the finest
  // level's plus at most a third for the coarser ones), and on this tiny printer's coarse levels
  // (everything refines: measured 9969 and 9961 samples against uniform's 9072) the same views.
  std::map<std::string, const nlohmann::json*> by_name;
  for (const auto& r : j) by_name[r["name"].get<std::string>()] = &r;
  const auto uniform = std::find_if(by_name.begin(), by_name.end(), [](const auto& e) {
    return e.first.rfind("dpp-level", 0) == 0 && e.first.find("adaptive") == std::string::npos;
  });
  ASSERT_NE(uniform, by_name.end());
  EXPECT_TRUE((*uniform->second)["adaptive_tolerance"].is_null());
  const nlohmann::json& fine = *by_name.at(uniform->first + "-adaptive0.01");
  const nlohmann::json& loose = *by_name.at(uniform->first + "-adaptive0.04");
  EXPECT_EQ(fine["adaptive_tolerance"].get<double>(), 0.01);
  const int64_t uniform_samples = (*uniform->second)["samples"].get<int64_t>();
  for (const nlohmann::json* r : {&fine, &loose}) {
    EXPECT_LE((*r)["samples"].get<int64_t>() * 3, uniform_samples * 4) << (*r)["name"];
    EXPECT_NEAR((*r)["view_psnr_db"].get<double>(),
                (*uniform->second)["view_psnr_db"].get<double>(), 0.5);
  }
  // The direct run is an ideal print up to its files' quantisation and one line per pixel: at
  // the floor within the stated margin; the coarsest 2PP window is farther from it.
  EXPECT_LT(rows.back().floor_gap_db, kNearFloorDb);
  EXPECT_GT(rows.front().floor_gap_db, rows.back().floor_gap_db) << rows.front().name;
  ASSERT_GE(report.cheapest_near_floor, 0);
  EXPECT_LE(rows[size_t(report.cheapest_near_floor)].samples, rows.back().samples);
  EXPECT_EQ(report.cheapest_near_floor, CheapestWithin(rows, kNearFloorDb));
  // A tighter target never costs fewer samples.
  if (report.cheapest_close_to_floor >= 0) {
    EXPECT_LE(rows[size_t(report.cheapest_close_to_floor)].floor_gap_db, kCloseToFloorDb);
    EXPECT_GE(rows[size_t(report.cheapest_close_to_floor)].samples,
              rows[size_t(report.cheapest_near_floor)].samples);
  }
  for (const CompareRow& r : rows) {
    if (r.floor_gap_db <= kNearFloorDb) {
      EXPECT_GE(r.samples, rows[size_t(report.cheapest_near_floor)].samples) << r.name;
    }
  }
  // A second run reads the outputs already there: the same numbers.
  const CompareReport again = RunCompareReport(job, dir.File("cmp"), false);
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_DOUBLE_EQ(again.rows[i].stats.total_wall_s, rows[i].stats.total_wall_s) << "reused";
    EXPECT_EQ(again.rows[i].eye_psnr_db, rows[i].eye_psnr_db) << "measured alike";
  }
  EXPECT_GE(ExpectCsvsWellFormed(dir.File("cmp")), 3);
  ExpectPageRenders(dir.File("cmp/index.html"), "hogel report: compare", dir);
}

TEST(Report, PairedDifferencesAreBeyondTheSpreadOnlyWhenEveryEyeAgrees) {
  EXPECT_TRUE(ComparePaired({30, 31, 29}, {29, 30.5, 28}).beyond_spread);
  EXPECT_FALSE(ComparePaired({30, 31, 29}, {29, 31.5, 28}).beyond_spread);
  EXPECT_TRUE(ComparePaired({20, 21}, {22, 21.5}).beyond_spread) << "negative, every eye";
  EXPECT_FALSE(ComparePaired({}, {}).beyond_spread);
  // Cost over the floor: an error 10 dB below the floor's costs 0.41 dB; equal errors cost 3.01 dB.
  EXPECT_NEAR(CostOverFloorFromPsnr(30, 20), 10 * std::log10(1.1), 1e-12);
  EXPECT_NEAR(CostOverFloorFromPsnr(20, 20), 10 * std::log10(2.0), 1e-12);
  const PairedDifference d = ComparePaired({30, 31, 29}, {29, 30.5, 28});
  EXPECT_DOUBLE_EQ(d.db.min, 0.5);
  EXPECT_DOUBLE_EQ(d.db.max, 1.0);
  EXPECT_NEAR(d.db.mean, 2.5 / 3, 1e-12);
}

TEST(Report, StabilityRefusesTheDocumentedConfigurations) {
  test::TempDir dir;
  std::vector<StabilityRow> rows = RunStabilityReport(dir.File("stab"));
  std::set<std::string> refused;
  for (const StabilityRow& r : rows) {
    if (r.refused) refused.insert(r.config);
    EXPECT_EQ(r.outcome.find("nan"), std::string::npos) << r.config << ": " << r.outcome;
  }
  const std::set<std::string> documented = {"square window 180.0 deg, DPP matched to 64x64",
                                            "DPP level 10",
                                            "DPP frequency 513",
                                            "2PP window 65x65",
                                            "DPP matched to a 16384x16384 window",
                                            "cone narrower than the window",
                                            "orthogonal planes, budget below one hogel",
                                            "field of view 200 deg",
                                            "pitch 0"};
  EXPECT_EQ(refused, documented);
  EXPECT_GE(ExpectCsvsWellFormed(dir.File("stab")), 1);
  ExpectPageRenders(dir.File("stab/index.html"), "hogel report: stability", dir);
}

}  // namespace
}  // namespace hogel
