// preview: what a viewer sees, and how far it is from ground truth (preview/preview_command.h).
#include <memory>

#include <glm/vec3.hpp>

#include "cmd/cli.h"
#include "common/error.h"
#include "common/parallel.h"
#include "common/text.h"
#include "preview/preview_command.h"

namespace hogel::cmd {
namespace {

struct PreviewArgs {
  PreviewOptions o;
  std::string eye, hogel, grid = "7x5";
  bool no_truth = false, no_verify = false, no_floor = false;
  Common common;
};

// --grid COLSxROWS: at most 400 eye positions.
void ParseGrid(const std::string& grid, PreviewOptions* o) {
  const size_t x = grid.find('x');
  if (x == std::string::npos) {
    throw InputError("--grid", "is \"" + ShortValue(grid) + "\"; expected COLSxROWS, e.g. 7x5");
  }
  const auto cols = ParseInts("--grid", grid.substr(0, x), 1, 1, 400, "COLSxROWS, e.g. 7x5");
  const auto rows = ParseInts("--grid", grid.substr(x + 1), 1, 1, 400, "COLSxROWS, e.g. 7x5");
  if (cols[0] * rows[0] > 400) {
    throw InputError("--grid", "is \"" + grid + "\"; at most 400 eye positions");
  }
  o->sweep_columns = int(cols[0]);
  o->sweep_rows = int(rows[0]);
}

int RunPreviewCommand(const PreviewArgs& a) {
  ThreadLimit limit(a.common.threads);
  PreviewOptions o = a.o;
  if (!a.eye.empty()) {
    const std::vector<double> e = ParseNumbers("--eye", a.eye, 3);
    o.eye = glm::dvec3(e[0], e[1], e[2]);
  }
  if (!a.hogel.empty()) {
    const auto h = ParseInts("--hogel", a.hogel, 2, 0, 100000, "COL,ROW");
    o.hogel = HogelIndex{int(h[0]), int(h[1])};
  }
  ParseGrid(a.grid, &o);
  o.truth = !a.no_truth;
  o.floor = !a.no_floor;
  o.verify = !a.no_verify;
  o.show_progress = !a.common.quiet;
  RunPreview(o);
  return 0;
}

void AddViewOptions(CLI::App* p, PreviewArgs* a) {
  AddText(p, "--eye", &a->eye, "eye position X,Y,Z in mm (default on axis, 4 plate widths away)");
  AddNumber(p, "--pupil", &a->o.pupil_mm, 0, 100, "pupil diameter, mm (default 0: a pinhole)");
  AddInt(p, "--pupil-samples", &a->o.pupil_samples, 1, 1024, "points over the pupil");
  AddInt(
      p, "--subsamples", &a->o.subsamples, 1, kMaxSubsamples,
      "view pixels per hogel along each axis: the eye resolves inside hogels (1 = one per hogel)");
  AddInt(p, "--scale", &a->o.scale, 0, 64, "image pixels per view pixel (default: ~512 px wide)");
  AddText(p, "-o,--output", &a->o.output, "view image (default OUTDIR/preview.png)");
  p->add_flag("--no-truth", a->no_truth, "skip ground truth and metrics");
  p->add_flag("--no-floor", a->no_floor,
              "skip the printer floor (the same view of an ideal print)");
  p->add_flag("--no-verify", a->no_verify,
              "do not check the hogel files' checksums against the manifest");
  p->add_flag(
      "--allow-missing", a->o.allow_missing,
      "preview a partial output (hogel merge --allow-missing): hogels without files are dark");
  CLI::Option* exact =
      p->add_flag("--exact", a->o.exact,
                  "read the full hogel files, not the run's preview pyramid (by default a reduced "
                  "level is read where its blur stays within a view pixel)");
  AddInt(p, "--pyramid", &a->o.pyramid, 1, 16384,
         "read the run's 1/F preview-pyramid level whatever the rule says (a quick coarse look; "
         "1 = the full files)")
      ->excludes(exact);
}

}  // namespace

Command AddPreviewCommand(CLI::App& app) {
  auto a = std::make_shared<PreviewArgs>();
  CLI::App* p =
      app.add_subcommand("preview", "What a viewer sees, and how far it is from ground truth");
  p->add_option("OUTDIR", a->o.dir, "output folder of a finished run")->required();
  AddViewOptions(p, a.get());
  p->add_flag("--sweep", a->o.sweep, "a grid of eye positions across the viewing zone");
  AddNumber(p, "--distance", &a->o.distance_mm, 1, 1e7, "sweep distance, mm");
  AddText(p, "--grid", &a->grid, "sweep grid COLSxROWS (default 7x5)");
  AddText(p, "--out-dir", &a->o.sweep_dir, "sweep folder (default OUTDIR/preview)");
  AddText(p, "--hogel", &a->hogel,
          "show hogel COL,ROW instead of a view (default OUTDIR/preview/hogel_COL_ROW.png)");
  AddThreads(p, &a->common);
  AddQuiet(p, &a->common, "no progress display");
  p->footer(
      Footer("  hogel preview out/demo                    the view from on axis, with ground truth "
             "and error\n"
             "  hogel preview out/demo --eye 40,0,300 --pupil 4 -o left.png\n"
             "  hogel preview out/demo --sweep            views across the viewing zone: sheet, "
             "GIF, page, table\n"
             "  hogel preview out/demo --hogel 8,8 --scale 1   one hogel image (DPP: with pencil "
             "boundaries)\n"));
  return {p, [a] { return RunPreviewCommand(*a); }};
}

}  // namespace hogel::cmd
