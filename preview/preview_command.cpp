#include "preview/preview_command.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <glm/geometric.hpp>

#include <nlohmann/json.hpp>
#include "common/error.h"
#include "common/progress.h"
#include "common/text.h"

#include "formats/lightfield.h"
#include "formats/output_dir.h"
#include "formats/output_layout.h"
#include "formats/stats_file.h"
#include "jobs/job.h"
#include "jobs/scene_setup.h"
#include "pipeline/direction_set.h"
#include "pipeline/dpp_table.h"
#include "pipeline/ray_scene.h"
#include "preview/hologram.h"
#include "preview/outputs.h"
#include "preview/views.h"

namespace hogel {
namespace {

namespace fs = std::filesystem;

double PlateSize(const HogelGrid& g) {
  return std::max(g.nx, g.ny) * g.pitch_mm;
}

// Image pixels per view pixel.
int AutoScale(const HogelGrid& g, int subsamples, int requested) {
  if (requested > 0) return requested;
  return std::max(1, 512 / (std::max(g.nx, g.ny) * subsamples));
}

// The view options, with the pyramid level the rule allows (preview/views.h) unless --exact;
// says which it reads.
ViewOptions ViewOptionsOf(const PreviewOptions& o, const PrintedHologram& h) {
  ViewOptions vo;
  vo.pupil_mm = o.pupil_mm;
  vo.pupil_samples = o.pupil_samples;
  vo.subsamples = o.subsamples;
  std::string reason = "the full files (--exact)";
  const std::vector<int>& levels = h.PyramidLevels();
  if (o.pyramid > 1 && std::find(levels.begin(), levels.end(), o.pyramid) == levels.end()) {
    std::string have;
    for (int f : levels) have += " " + std::to_string(f);
    throw InputError("--pyramid",
                     "is " + std::to_string(o.pyramid) + "; this run's pyramid has " +
                         (levels.empty() ? std::string("no levels") : "the levels" + have) +
                         " (1 = the full files)");
  }
  if (o.pyramid > 0) {
    vo.pyramid_factor = o.pyramid;
    reason = o.pyramid == 1 ? "the full files (--pyramid 1)"
                            : "pyramid level 1/" + std::to_string(o.pyramid) + " (--pyramid)";
  } else if (!o.exact) {
    vo.pyramid_factor = PyramidFactorFor(h, o.subsamples, &reason);
  }
  std::printf("reading %s\n", reason.c_str());
  return vo;
}

// Views of the hologram; hogels whose pyramid level could not be used are read from their files
// and reported.
std::vector<ImageF> Views(const PrintedHologram& h, const std::vector<glm::dvec3>& eyes,
                          const ViewOptions& vo, bool show_progress) {
  Progress progress(int64_t(h.Grid().nx) * h.Grid().ny);
  std::optional<ProgressDisplay> display;
  if (show_progress) display.emplace(progress, "hogels read", ProgressDisplay::StderrIsTerminal());
  std::vector<std::string> fallbacks;
  std::vector<ImageF> views = SynthesizeViews(h, eyes, vo, &progress, &fallbacks);
  display.reset();
  if (!fallbacks.empty()) {
    std::sort(fallbacks.begin(), fallbacks.end());
    std::fprintf(stderr,
                 "hogel: warning: %zu hogel(s) read from their files instead of the pyramid; "
                 "first: %s\n",
                 fallbacks.size(), fallbacks[0].c_str());
  }
  return views;
}

// The printer floor of the views against their ground truth, with a line saying how it was made.
PrinterFloor Floor(const RayScene& truth, const PrintedHologram& h,
                   const std::vector<glm::dvec3>& eyes, const ViewOptions& vo,
                   const std::vector<ImageF>& truths) {
  PrinterFloor f = ComputePrinterFloor(truth, h.Grid(), h.CanonicalWindow(), eyes, vo, truths,
                                       h.QuantizationLevels());
  std::printf("printer floor: an ideal print (every pixel its pencil's mean, %dx%d lines) %s\n",
              f.supersample, f.supersample,
              f.converged ? ("(doubling changed it by " + Fmt(f.change_db, 2) + " dB)").c_str()
                          : ("not converged at the cap: the last doubling changed it by " +
                             Fmt(f.change_db, 2) + " dB")
                                .c_str());
  return f;
}

std::unique_ptr<RayScene> LoadTruthScene(const std::string& dir) {
  const std::string job_path = (fs::path(dir) / "job.resolved.toml").string();
  if (!fs::exists(job_path)) {
    throw InputError(job_path, "missing: ground truth needs the job (or use --no-truth)");
  }
  Job job = LoadJob(job_path);
  job.scene = job.scene.Unsimplified();  // a simplified run is judged against the real mesh
  return std::make_unique<RayScene>(BuildScene(job));
}

// Where preview outputs go: files STEM.* in `folder`. The defaults lie in the run's folder and its
// preview/ (hogel's own name there, reached without following a link); a path the user names is
// theirs to point where they like.
struct Destination {
  OutputDir folder;
  std::string stem;
  std::string Shown(const std::string& suffix) const { return folder.Display(stem + suffix); }
};

Destination InRunFolder(const std::string& run_dir, bool in_preview, const std::string& stem) {
  OutputDir run = OutputDir::Open(run_dir, /*create=*/false);
  if (!in_preview) return {std::move(run), stem};
  return {std::move(*run.Subfolder(kPreviewDir, /*create=*/true)), stem};
}

Destination AtPath(const std::string& path) {
  const fs::path p(path);
  const std::string parent = p.parent_path().empty() ? "." : p.parent_path().string();
  return {OutputDir::Open(parent, /*create=*/true), p.stem().string()};
}

SweepEntry Describe(const glm::dvec3& eye) {
  SweepEntry e;
  e.eye = eye;
  e.angle_x_deg = std::atan2(eye.x, eye.z) * 180 / M_PI;
  e.angle_y_deg = std::atan2(eye.y, eye.z) * 180 / M_PI;
  e.angle_deg = std::acos(glm::normalize(eye).z) * 180 / M_PI;
  return e;
}

// The hogel image, and for DPP output the boundaries of the sample pencils over it; with a kept
// light field, the kept samples shown through the constant kernel beside it.
void ShowHogel(const PrintedHologram& h, const PreviewOptions& o) {
  const HogelIndex hi = *o.hogel;
  if (hi.col < 0 || hi.row < 0 || hi.col >= h.Grid().nx || hi.row >= h.Grid().ny) {
    throw InputError("--hogel", "is " + std::to_string(hi.col) + "," + std::to_string(hi.row) +
                                    "; the grid is " + std::to_string(h.Grid().nx) + "x" +
                                    std::to_string(h.Grid().ny));
  }
  if (!h.Has(hi)) {
    throw InputError("--hogel", "is " + std::to_string(hi.col) + "," + std::to_string(hi.row) +
                                    ", which this output has no file for");
  }
  ImageF image = h.DecodeHogel(hi);
  const int scale = o.scale > 0 ? o.scale : 1;
  const Destination out =
      o.output.empty()
          ? InRunFolder(o.dir, true, fs::path(HogelPreviewStem(hi)).filename().string())
          : AtPath(o.output);
  const std::string base = out.Shown("");
  std::printf("hogel %d,%d: %s\n", hi.col, hi.row, h.FileOf(hi).first.c_str());
  const std::string stats_path = (fs::path(o.dir) / kStatsName).string();
  if (h.Method() == MethodKind::kDpp && fs::exists(stats_path)) {
    RunStats s = ReadStats(stats_path);
    const DirectionSet set = DirectionSet::AtFrequency(s.dpp_frequency);
    const Window& w = h.CanonicalWindow();
    // Boundaries are drawn at the output resolution (at least 8 image pixels per hogel pixel), so
    // that pencils only a pixel or two wide still show as thin lines, not solid colour.
    const int k_px = std::max(scale, 8);
    const int ow = w.width * k_px, oh = w.height * k_px;
    std::vector<int64_t> owner(size_t(ow) * oh);
    for (int y = 0; y < oh; ++y)
      for (int x = 0; x < ow; ++x) {
        glm::dvec2 t = w.PixelToTan((x + 0.5) / k_px - 0.5, (y + 0.5) / k_px - 0.5);
        owner[size_t(y) * ow + x] = set.Locate(Window::Direction(t));
      }
    ImageF outlined(ow, oh, 3);
    for (int y = 0; y < oh; ++y)
      for (int x = 0; x < ow; ++x) {
        const int64_t t = owner[size_t(y) * ow + x];
        const bool edge = (x + 1 < ow && t != owner[size_t(y) * ow + x + 1]) ||
                          (y + 1 < oh && t != owner[size_t(y + 1) * ow + x]);
        const float* src = image.Pixel(x / k_px, y / k_px);
        float* p = outlined.Pixel(x, y);
        for (int c = 0; c < 3; ++c) p[c] = edge ? (c == 0 ? 1.0f : 0.1f) : src[c];
      }
    WriteViewPng(out.folder, out.stem + ".pencils.png", outlined, 1);
    std::printf("  with the frequency-%d pencil boundaries: %s.pencils.png\n", s.dpp_frequency,
                base.c_str());
    const std::string kept = (fs::path(o.dir) / HogelSamplesPath(hi)).string();
    if (fs::exists(kept)) {
      DirectionTable table = ReadDirectionTable((fs::path(o.dir) / kDirectionTableName).string());
      HogelSamples samples = ReadHogelSamples(kept);
      const std::vector<float> values = samples.PerDirection(table);
      DppTable constant = BuildDppTable(DirectionSet::AtFrequency(table.frequency), w,
                                        DppKernel::kConstant, DppSelection::kWindow, 0);
      ImageF lf(w.width, w.height, 3);
      std::vector<float> scratch;
      // The kept samples are in the job's selection order; map the constant kernel's onto them.
      std::vector<float> reordered;
      std::vector<size_t> kept_index;  // per constant-kernel sample, its index in the kept table
      for (int64_t t : constant.triangles) {
        auto at = std::lower_bound(table.triangles.begin(), table.triangles.end(), t);
        size_t k = size_t(at - table.triangles.begin());
        kept_index.push_back(k);
        reordered.insert(reordered.end(), values.begin() + k * 3, values.begin() + k * 3 + 3);
      }
      constant.Gather(reordered.data(), &scratch, lf.pixels.data(), size_t(w.width) * w.height);
      WriteViewPng(out.folder, out.stem + ".lightfield.png", lf, scale);
      std::printf("  the kept light field (%zu samples, constant kernel): %s.lightfield.png\n",
                  table.triangles.size(), base.c_str());
      if (!samples.leaf_starts.empty()) {
        // Adaptive DPP: each pixel coloured by the level of the leaf that holds its direction,
        // from dark blue (the coarsest leaf of this hogel) to yellow (the finest).
        const std::vector<uint8_t> level = samples.LevelPerDirection();
        const int coarsest =
            *std::min_element(samples.leaf_levels.begin(), samples.leaf_levels.end());
        const int finest_level =
            *std::max_element(samples.leaf_levels.begin(), samples.leaf_levels.end());
        const glm::vec3 coarse(0.02f, 0.04f, 0.35f), finest(1.0f, 0.85f, 0.05f);
        ImageF levels(w.width, w.height, 3);
        for (size_t i = 0; i < size_t(w.width) * w.height; ++i) {
          const int l = level[kept_index[constant.Containing(i)]];
          const float f =
              finest_level > coarsest ? float(l - coarsest) / float(finest_level - coarsest) : 1.0f;
          const glm::vec3 c = coarse + (finest - coarse) * f;
          std::copy_n(&c.x, 3, &levels.pixels[i * 3]);
        }
        WriteViewPng(out.folder, out.stem + ".levels.png", levels, scale);
        std::printf(
            "  adaptive DPP's leaf levels (%zu leaves; level %d dark blue .. %d yellow): "
            "%s.levels.png\n",
            samples.leaf_starts.size(), coarsest, finest_level, base.c_str());
      }
    }
  }
  WriteViewPng(out.folder, out.stem + ".png", image, scale);
  std::printf("  image: %s.png\n", base.c_str());
}

void Sweep(const PrintedHologram& h, const PreviewOptions& o, double distance,
           const RayScene* truth) {
  const Window& w = h.CanonicalWindow();
  std::vector<glm::dvec3> eyes;
  for (int r = 0; r < o.sweep_rows; ++r)
    for (int c = 0; c < o.sweep_columns; ++c) {
      double fx = o.sweep_columns > 1 ? 2.0 * c / (o.sweep_columns - 1) - 1 : 0;
      double fy = o.sweep_rows > 1 ? 1 - 2.0 * r / (o.sweep_rows - 1) : 0;
      glm::dvec2 t(0.95 * w.tan_half_x * fx, 0.95 * w.tan_half_y * fy);
      eyes.push_back(distance * Window::Direction(t));
    }
  const ViewOptions vo = ViewOptionsOf(o, h);
  const std::vector<ImageF> views = Views(h, eyes, vo, o.show_progress);
  std::vector<SweepEntry> entries;
  std::vector<ImageF> truths;
  std::optional<PrinterFloor> floor;
  if (truth) truths = GroundTruthViews(*truth, h.Grid(), w, eyes, vo);
  if (truth && o.floor) floor = Floor(*truth, h, eyes, vo, truths);
  for (size_t i = 0; i < eyes.size(); ++i) {
    SweepEntry e = Describe(eyes[i]);
    if (truth) {
      e.has_truth = true;
      e.metrics = CompareViews(views[i], truths[i]);
    }
    if (floor) {
      e.has_floor = true;
      e.floor_metrics = CompareViews(floor->views[i], truths[i]);
    }
    entries.push_back(e);
  }
  const OutputDir dir = o.sweep_dir.empty() ? InRunFolder(o.dir, true, "").folder
                                            : OutputDir::Open(o.sweep_dir, /*create=*/true);
  const int scale = AutoScale(h.Grid(), vo.subsamples, o.scale);
  const int small = std::max(1, scale / 2);
  WriteContactSheet(dir, "contact.png", views, o.sweep_columns, small);
  // Serpentine order: the eye moves smoothly across the zone.
  std::vector<ImageF> frames;
  for (int r = 0; r < o.sweep_rows; ++r)
    for (int k = 0; k < o.sweep_columns; ++k) {
      int c = r % 2 == 0 ? k : o.sweep_columns - 1 - k;
      frames.push_back(views[size_t(r) * o.sweep_columns + c]);
    }
  WriteSweepGif(dir, "sweep.gif", frames, scale, 6);
  WriteSweepTables(dir, entries, NameOf(h.Method()));
  WriteSweepPage(dir, "index.html", views, entries, o.sweep_columns, o.sweep_rows, scale,
                 "hogel preview: " + fs::path(o.dir).filename().string());
  if (truth) WriteContactSheet(dir, "truth.png", truths, o.sweep_columns, small);
  std::printf("sweep: %zu eye positions at %.0f mm over the viewing zone -> %s/\n", eyes.size(),
              distance, dir.Path().c_str());
  std::printf(
      "  contact.png%s, sweep.gif, metrics.csv, metrics.json, index.html (open it in a browser)\n",
      truth ? ", truth.png" : "");
  if (truth) {
    std::printf("  %8s %8s %8s %9s %7s %8s %9s\n", "x deg", "y deg", "off deg", "PSNR dB", "SSIM",
                "max err", floor ? "floor dB" : "");
    for (const SweepEntry& e : entries) {
      std::printf("  %8.1f %8.1f %8.1f %9.2f %7.4f %8.4f %9s\n", e.angle_x_deg, e.angle_y_deg,
                  e.angle_deg, e.metrics.psnr_db, e.metrics.ssim, e.metrics.max_abs,
                  e.has_floor ? Fmt(e.floor_metrics.psnr_db, 2).c_str() : "");
    }
  }
}

// The views, their ground truth and the floor are held in memory as floats: refuse sizes that
// would not fit before anything is decoded.
void CheckViewMemory(const HogelGrid& g, const PreviewOptions& o) {
  const int eyes = o.sweep ? o.sweep_columns * o.sweep_rows : 1;
  const double bytes = double(g.nx) * o.subsamples * double(g.ny) * o.subsamples * 3 *
                       sizeof(float) * eyes * (o.truth ? (o.floor ? 4 : 2) : 1);
  constexpr double kLimit = 4.0 * (1 << 30);
  if (bytes > kLimit) {
    throw InputError("--subsamples", "is " + std::to_string(o.subsamples) + ": " +
                                         std::to_string(eyes) + " views of " +
                                         std::to_string(g.nx * o.subsamples) + " x " +
                                         std::to_string(g.ny * o.subsamples) +
                                         " pixels would take " + Fmt(bytes / (1 << 30), 1) +
                                         " GiB (at most 4); use fewer "
                                         "subsamples or eye positions");
  }
}

}  // namespace

void RunPreview(const PreviewOptions& o) {
  PrintedHologram h = PrintedHologram::Open(o.dir, o.verify, o.allow_missing);
  if (!h.Missing().empty()) {
    std::string list;
    for (size_t i = 0; i < h.Missing().size() && i < 10; ++i) {
      list += (i ? ", " : "") + std::string("(") + std::to_string(h.Missing()[i].col) + ", " +
              std::to_string(h.Missing()[i].row) + ")";
    }
    std::fprintf(stderr,
                 "hogel: %zu of %lld hogels have no file and are shown dark (column, row): %s%s\n",
                 h.Missing().size(), (long long)h.Grid().nx * h.Grid().ny, list.c_str(),
                 h.Missing().size() > 10 ? ", ..." : "");
  }
  if (o.hogel) {
    ShowHogel(h, o);
    return;
  }
  CheckViewMemory(h.Grid(), o);
  const double distance = o.distance_mm > 0 ? o.distance_mm
                          : o.eye           ? glm::length(*o.eye)
                                            : std::max(300.0, 4 * PlateSize(h.Grid()));
  std::unique_ptr<RayScene> truth = o.truth ? LoadTruthScene(o.dir) : nullptr;
  if (o.sweep) {
    Sweep(h, o, distance, truth.get());
    return;
  }
  const glm::dvec3 eye = o.eye ? *o.eye : glm::dvec3(0, 0, distance);
  if (!(eye.z > 0)) throw InputError("--eye", "must be in front of the plate (z > 0)");
  const ViewOptions vo = ViewOptionsOf(o, h);
  const std::vector<ImageF> views = Views(h, {eye}, vo, o.show_progress);
  const Destination out =
      o.output.empty() ? InRunFolder(o.dir, false, kPreviewDir) : AtPath(o.output);
  const std::string stem = out.Shown("");
  const std::string image =
      o.output.empty() ? out.stem + ".png" : fs::path(o.output).filename().string();
  const int scale = AutoScale(h.Grid(), vo.subsamples, o.scale);
  WriteViewPng(out.folder, image, views[0], scale);
  std::printf("view from (%.1f, %.1f, %.1f) mm%s: %s\n", eye.x, eye.y, eye.z,
              o.pupil_mm > 0 ? (", pupil " + std::to_string(o.pupil_mm) + " mm").c_str() : "",
              out.folder.Display(image).c_str());
  if (truth) {
    const std::vector<ImageF> truths =
        GroundTruthViews(*truth, h.Grid(), h.CanonicalWindow(), {eye}, vo);
    const ImageF& t = truths[0];
    ViewMetrics m = CompareViews(views[0], t);
    WriteViewPng(out.folder, out.stem + ".truth.png", t, scale);
    WriteViewPng(out.folder, out.stem + ".error.png", ErrorMap(views[0], t, 4.0f), scale);
    std::printf("ground truth: %s.truth.png, error x4: %s.error.png\n", stem.c_str(), stem.c_str());
    std::printf(
        "PSNR %.2f dB, SSIM %.4f, max error %.4f (sRGB, 0..1; %dx%d view pixels per hogel)\n",
        m.psnr_db, m.ssim, m.max_abs, vo.subsamples, vo.subsamples);
    SweepEntry e = Describe(eye);
    nlohmann::json j = {{"method", NameOf(h.Method())}, {"eye_mm", {eye.x, eye.y, eye.z}},
                        {"angle_deg", e.angle_deg},     {"pupil_mm", o.pupil_mm},
                        {"subsamples", vo.subsamples},  {"pyramid_factor", vo.pyramid_factor},
                        {"psnr_db", m.psnr_db},         {"ssim", m.ssim},
                        {"max_abs", m.max_abs}};
    if (o.floor) {
      PrinterFloor f = Floor(*truth, h, {eye}, vo, truths);
      ViewMetrics fm = CompareViews(f.views[0], t);
      WriteViewPng(out.folder, out.stem + ".floor.png", f.views[0], scale);
      const double gap = fm.psnr_db - m.psnr_db;
      std::printf(
          "  the floor: PSNR %.2f dB, SSIM %.4f against ground truth (%s.floor.png); this print "
          "is %.2f dB %s it (PSNR %.2f dB against the floor's view)\n",
          fm.psnr_db, fm.ssim, stem.c_str(), std::abs(gap), gap >= 0 ? "below" : "above",
          SrgbPsnr(views[0], f.views[0]));
      j["floor"] = {
          {"psnr_db", fm.psnr_db},    {"ssim", fm.ssim},
          {"max_abs", fm.max_abs},    {"supersample", f.supersample},
          {"converged", f.converged}, {"psnr_vs_floor_db", SrgbPsnr(views[0], f.views[0])}};
    }
    out.folder.WriteAtomically(out.stem + ".json", j.dump(1) + "\n");
  }
}

}  // namespace hogel
