// `hogel plan`: what a job would produce — hogels, samples, bytes, memory, and for DPP and
// orthogonal planes the counts against the seed's tables — without rendering.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include <sys/statvfs.h>
#include <unistd.h>

#include "common/error.h"
#include "common/parallel.h"
#include "common/stats.h"
#include "common/text.h"
#include "jobs/output_folder.h"
#include "jobs/plan.h"
#include "jobs/scene_setup.h"
#include "jobs/table_cache.h"
#include "pipeline/adaptive_dpp.h"
#include "pipeline/direction_set.h"
#include "pipeline/dpp_table.h"
#include "pipeline/method.h"
#include "pipeline/ortho.h"

namespace hogel {
namespace {

// `directions` receives the selected samples' directions (for planning orthogonal planes).
JobPlan::Dpp PlanDpp(const Job& job, std::vector<glm::dvec3>* directions) {
  const PrinterProfile& p = job.printer;
  const MethodOptions& m = job.method;
  Window printer = PrinterWindow(p);
  JobPlan::Dpp d;
  d.frequency = ResolveDppFrequency(m, printer);
  const DirectionSet set = DirectionSet::AtFrequency(d.frequency);
  // Through the output folder's cache, read only: plan writes nothing.
  FolderTableCache cache(job.output.dir);
  Stopwatch watch;
  TableSource source = TableSource::kBuilt;
  DppTable table = FindOrBuildDppTable(set, printer, m.kernel, m.selection, m.cone_half_angle_deg,
                                       &cache, &source);
  d.table_seconds = watch.Seconds();
  d.table_file = CacheTablePath(
      "dpp", DppTableKey(d.frequency, printer, m.kernel, m.selection, m.cone_half_angle_deg));
  d.table_cached = source == TableSource::kCache;
  d.table_warnings = cache.Warnings();
  d.directions = table.Directions();
  for (int64_t t : table.triangles) directions->push_back(set.Sample(t));
  if (m.adaptive.Enabled()) {
    std::vector<int64_t> coarse;
    SelectionAncestors(table.triangles, m.adaptive.max_level - m.adaptive.CoarseLevel(), &coarse);
    d.adaptive_coarse = int64_t(coarse.size());
  }
  d.inside_window = table.inside_window;
  d.margin = table.margin;
  d.max_sample_sr = set.MaxSolidAngle();
  if (m.frequency < 0) {
    d.n2 = int64_t(m.match_2pp_x) * m.match_2pp_y;
  } else {
    // The 2PP window whose centre pixel is as large as this set's largest sample.
    d.n2 = int64_t(std::llround(4 * printer.tan_half_x * printer.tan_half_y / d.max_sample_sr));
  }
  d.ratio = double(d.directions) / double(d.n2);
  d.predicted_seed =
      PredictedDppRatio(SeedWindowSolidAngle(p.fov_x_deg, p.fov_y_deg), p.fov_x_deg, p.fov_y_deg);
  d.predicted_exact =
      PredictedDppRatio(ExactWindowSolidAngle(p.fov_x_deg, p.fov_y_deg), p.fov_x_deg, p.fov_y_deg);
  return d;
}

}  // namespace

JobPlan PlanJob(const Job& job, const std::optional<HogelRect>& hogels, bool detailed) {
  HogelRect rect = ResolveRect(job, hogels);
  const PrinterProfile& p = job.printer;
  const MethodOptions& m = job.method;
  JobPlan plan;
  plan.hogels = rect.Count();
  const Window printer_window = PrinterWindow(p);
  std::vector<glm::dvec3> dpp_directions;
  if (m.name == MethodKind::kDpp && detailed) plan.dpp = PlanDpp(job, &dpp_directions);
  const Footprint footprint =
      MethodFootprint(m, printer_window, plan.dpp ? plan.dpp->directions : -1);
  plan.samples_per_hogel = footprint.samples_per_hogel;
  if (detailed && m.planes == Planes::kOrthogonal) {
    const Window printer = PrinterWindow(p);
    std::vector<glm::dvec3> dirs;
    if (m.name == MethodKind::kTwoPlane) {
      dirs = WindowDirections(printer.WithPixels(m.window_x, m.window_y));
    } else if (m.name == MethodKind::kDirect) {
      dirs = WindowDirections(printer);
    } else {
      dirs = dpp_directions;  // the DPP plan's selection, not built twice
    }
    OrthoOptions o;
    o.spacing_factor = m.ortho_spacing;
    o.nearest = m.ortho_reconstruction == OrthoReconstruction::kNearest;
    JobPlan::Ortho ortho;
    ortho.lattice_samples =
        CountOrthoSamples(dirs, HogelGrid{job.hogels_x, job.hogels_y, p.hogel_pitch_mm}, rect, o);
    ortho.per_hogel_samples = int64_t(dirs.size()) * rect.Count();
    ortho.saving = MeasuredPositionalSaving(ortho.lattice_samples, ortho.per_hogel_samples);
    ortho.predicted = PredictedPositionalSaving(WindowDirections(printer));
    ortho.tile_hogels = (m.memory_budget_mb << 20) / (int64_t(dirs.size()) * 12);
    plan.ortho = ortho;
  }
  plan.samples_total = plan.samples_per_hogel * plan.hogels;
  const int64_t printer_px = int64_t(p.slm_width_px) * p.slm_height_px;
  plan.printer_pixels = printer_px * plan.hogels;
  const int channels = p.pixel_format == PixelFormat::kGray ? 1 : 3;
  const int64_t encoded = printer_px * channels * (job.output.bit_depth / 8);
  plan.bytes_uncompressed = encoded * plan.hogels;
  if (job.output.depth) {
    plan.depth_bytes_uncompressed =
        printer_px * (TraitsOf(job.output.depth_format).linear_half ? 4 : 2) * plan.hogels;
  }
  plan.pyramid_factors = PyramidFactorsOf(job);
  for (int f : plan.pyramid_factors)
    plan.pyramid_bytes_uncompressed += printer_px / (f * f) * 3 * plan.hogels;
  plan.files = p.layout == Layout::kPerRow ? (rect.row1 - rect.row0) : plan.hogels;
  // Per thread: the float hogel image, its oriented copy and the encoded bytes, and the method's
  // scratch (the traced window, the resampler's rows). Per-row layouts also hold a row of pages.
  int64_t per_thread = printer_px * 3 * 4 * 2 + encoded + footprint.thread_bytes;
  // Depth: the printer-size depth image and its encoded copy.
  if (job.output.depth || footprint.traces_edges) per_thread += printer_px * 4 * 2;
  plan.working_memory_bytes = per_thread * ThreadsInUse();
  // Per hogel of the run: its place in the render list, the resume set and its manifest entry.
  plan.working_memory_bytes += plan.hogels * 256;
  if (m.planes == Planes::kOrthogonal) {
    // The tile buffer holds at most the whole rectangle's light field, whatever the budget says.
    const int64_t light_field = plan.hogels * plan.samples_per_hogel * 12;
    plan.working_memory_bytes += std::min<int64_t>(m.memory_budget_mb << 20, light_field);
  }
  plan.working_memory_bytes += footprint.table_bytes;
  if (p.layout == Layout::kPerRow)
    plan.working_memory_bytes += encoded * (rect.col1 - rect.col0) * 2;
  return plan;
}

namespace {

// The printer, hologram, method, output and memory lines.
std::string SummaryLines(const Job& job, const JobPlan& plan) {
  const PrinterProfile& p = job.printer;
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "printer      %s: %dx%d px over %gx%g deg, %g mm hogels\n"
                "hologram     %dx%d hogels (%lld in this run), %g x %g mm\n"
                "method       %s, %lld samples per hogel, %.4g samples in all\n"
                "output       %lld files (%s %d-bit, %s) in %s\n"
                "             %.4g printer pixels, %s uncompressed\n"
                "memory       about %s working set",
                p.name.c_str(), p.slm_width_px, p.slm_height_px, p.fov_x_deg, p.fov_y_deg,
                p.hogel_pitch_mm, job.hogels_x, job.hogels_y, (long long)plan.hogels,
                job.hogels_x * p.hogel_pitch_mm, job.hogels_y * p.hogel_pitch_mm,
                Name(job.method.name).data(), (long long)plan.samples_per_hogel,
                double(plan.samples_total), (long long)plan.files, Name(job.output.format).data(),
                job.output.bit_depth, Name(job.output.compression).data(), job.output.dir.c_str(),
                double(plan.printer_pixels), FormatBytes(double(plan.bytes_uncompressed)).c_str(),
                FormatBytes(double(plan.working_memory_bytes)).c_str());
  return buf;
}

// The method's resolution, and what adaptive DPP and the depth filter add.
std::string MethodLines(const Job& job, const JobPlan& plan) {
  const PrinterProfile& p = job.printer;
  std::string out;
  const int quarter_x = std::max(1, p.slm_width_px / 4),
            quarter_y = std::max(1, p.slm_height_px / 4);
  const bool quarter =
      job.method.name == MethodKind::kTwoPlane
          ? job.method.window_x == quarter_x && job.method.window_y == quarter_y
      : job.method.name == MethodKind::kDpp && job.method.frequency < 0
          ? job.method.match_2pp_x == quarter_x && job.method.match_2pp_y == quarter_y
          : false;
  if (job.method.name == MethodKind::kTwoPlane) {
    out += "\nwindow       " + std::to_string(job.method.window_x) + "x" +
           std::to_string(job.method.window_y) +
           (quarter ? " (a quarter of the printer's " + std::to_string(p.slm_width_px) + "x" +
                          std::to_string(p.slm_height_px) + " per axis, the default)"
                    : "");
  } else if (job.method.name == MethodKind::kDpp && job.method.frequency < 0) {
    out += "\nmatch_2pp    " + std::to_string(job.method.match_2pp_x) + "x" +
           std::to_string(job.method.match_2pp_y) +
           (quarter ? " (a quarter of the printer's " + std::to_string(p.slm_width_px) + "x" +
                          std::to_string(p.slm_height_px) + " per axis, the default)"
                    : "");
  }
  if (job.method.adaptive.Enabled()) {
    const AdaptiveOptions& a = job.method.adaptive;
    char tolerance[32];
    std::snprintf(tolerance, sizeof tolerance, "%g", a.tolerance);
    out += "\nadaptive     levels " + std::to_string(a.CoarseLevel()) + ".." +
           std::to_string(a.max_level) + ", tolerance " + tolerance + ": each hogel traces level " +
           std::to_string(a.CoarseLevel()) +
           (plan.dpp ? " (" + std::to_string(plan.dpp->adaptive_coarse) + " samples)"
                     : std::string()) +
           " and refines where neighbours differ; the samples above are the most (uniform level " +
           std::to_string(a.max_level) + "), the run counts them (stats adaptive_samples_*)";
  }
  if ((job.method.name == MethodKind::kTwoPlane && job.method.filter == Filter::kDepth) ||
      (job.method.name == MethodKind::kDpp && job.method.kernel == DppKernel::kDepth)) {
    out += std::string(
               "\nedges        depth-corrected: plus the printer pixels whose samples' depths "
               "show an edge, traced on their own lines (counted by the run: stats "
               "edge_pixels)") +
           (job.method.name == MethodKind::kTwoPlane
                ? "; the window is traced with a one-sample margin"
                : "");
  }
  return out;
}

// Depth files and the preview pyramid.
std::string FileLines(const Job& job, const JobPlan& plan) {
  std::string out;
  if (job.output.depth) {
    out += "\ndepth        " + std::to_string(plan.files) + " files (" +
           NameOf(job.output.depth_format) +
           (TraitsOf(job.output.depth_format).linear_half ? ", float Z" : ", 16-bit") + ") in " +
           job.output.dir + "/depth, " + FormatBytes(double(plan.depth_bytes_uncompressed)) +
           " uncompressed";
  }
  if (!plan.pyramid_factors.empty()) {
    std::string levels;
    for (int f : plan.pyramid_factors)
      levels += (levels.empty() ? "1/" : ", 1/") + std::to_string(f);
    out += "\npyramid      " + std::to_string(plan.pyramid_factors.size() * size_t(plan.hogels)) +
           " preview files (" + levels + " per axis, 8-bit RGB) in " + job.output.dir +
           "/pyramid, " + FormatBytes(double(plan.pyramid_bytes_uncompressed)) + " uncompressed";
  }
  return out;
}

std::string DppLines(const Job& job, const JobPlan::Dpp& d) {
  char buf[1024];
  std::snprintf(
      buf, sizeof buf,
      "\ndpp          frequency %d%s (%lld triangles, largest sample %.4g sr), %s, %s kernel\n"
      "             D = %lld directions: %lld inside the window, %lld margin\n"
      "             N^2 = %lld (2PP %s), D/N^2 = %.3f\n"
      "             seed Table 6.1 prediction D/N^2 = %.3f (2 fov sin(fov/2)), "
      "%.3f (exact window solid angle)\n"
      "             resampling table %s in %.2f s",
      d.frequency,
      DirectionSet::LevelOf(d.frequency) >= 0
          ? (" = level " + std::to_string(DirectionSet::LevelOf(d.frequency))).c_str()
          : "",
      (long long)DirectionSet::TriangleCount(d.frequency), d.max_sample_sr,
      Name(job.method.selection).data(), Name(job.method.kernel).data(), (long long)d.directions,
      (long long)d.inside_window, (long long)d.margin, (long long)d.n2,
      job.method.frequency < 0 ? (std::to_string(job.method.match_2pp_x) + "x" +
                                  std::to_string(job.method.match_2pp_y) + ", matched")
                                     .c_str()
                               : "window with pixels as large as the set's samples",
      d.ratio, d.predicted_seed, d.predicted_exact,
      d.table_cached ? "read from the output folder's cache" : "built", d.table_seconds);
  std::string out = buf;
  out += std::string("\n             ") + (d.table_cached ? "" : "a run keeps it as ") +
         job.output.dir + "/" + d.table_file;
  for (const std::string& w : d.table_warnings) out += "\n             warning: " + w;
  return out;
}

std::string OrthoLines(const Job& job, const JobPlan::Ortho& o) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "\northogonal   %.4g lattice samples against %.4g per hogel: saving %.1f%% on this "
                "grid, without tile margins (Table 6.2 for the printer window: %.1f%%)\n"
                "             %lld hogels per tile under memory_budget_mb = %lld",
                double(o.lattice_samples), double(o.per_hogel_samples), 100 * o.saving,
                100 * o.predicted, (long long)o.tile_hogels,
                (long long)job.method.memory_budget_mb);
  return buf;
}

}  // namespace

std::string FormatPlan(const Job& job, const JobPlan& plan) {
  std::string out = SummaryLines(job, plan) + MethodLines(job, plan) + FileLines(job, plan);
  if (plan.dpp) out += DppLines(job, *plan.dpp);
  if (plan.ortho) out += OrthoLines(job, *plan.ortho);
  return out;
}

}  // namespace hogel
