#include "preview/outputs.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/text.h"
#include "formats/encode.h"
#include "formats/image_files.h"
#include "formats/output_dir.h"

namespace hogel {
namespace {

std::vector<uint8_t> ToSrgb8(const ImageF& view, int scale, int* w, int* h) {
  *w = view.width * scale;
  *h = view.height * scale;
  std::vector<uint8_t> out(size_t(*w) * *h * 3);
  for (int y = 0; y < *h; ++y)
    for (int x = 0; x < *w; ++x)
      for (int k = 0; k < 3; ++k) {
        out[(size_t(y) * *w + x) * 3 + k] =
            uint8_t(std::lround(255 * LinearToSrgb(view.Pixel(x / scale, y / scale)[k])));
      }
  return out;
}

std::string PngBytes(const std::vector<uint8_t>& px, int w, int h) {
  EncodedImage img;
  img.width = w;
  img.height = h;
  img.channels = 3;
  img.bit_depth = 8;
  img.bytes = px;
  return EncodePng(img);
}

void WriteRgb8(const OutputDir& dir, const std::string& name, const std::vector<uint8_t>& px, int w,
               int h) {
  dir.WriteAtomically(name, PngBytes(px, w, h));
}

std::string Base64(const std::string& bytes) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    uint32_t v = uint8_t(bytes[i]) << 16 | uint8_t(bytes[i + 1]) << 8 | uint8_t(bytes[i + 2]);
    out += {t[v >> 18], t[(v >> 12) & 63], t[(v >> 6) & 63], t[v & 63]};
  }
  if (i + 1 == bytes.size()) {
    uint32_t v = uint8_t(bytes[i]) << 16;
    out += {t[v >> 18], t[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == bytes.size()) {
    uint32_t v = uint8_t(bytes[i]) << 16 | uint8_t(bytes[i + 1]) << 8;
    out += {t[v >> 18], t[(v >> 12) & 63], t[(v >> 6) & 63], '='};
  }
  return out;
}

std::string PngDataUri(const ImageF& view, int scale) {
  int w, h;
  std::vector<uint8_t> px = ToSrgb8(view, scale, &w, &h);
  return "data:image/png;base64," + Base64(PngBytes(px, w, h));
}

}  // namespace

void WriteViewPng(const OutputDir& dir, const std::string& name, const ImageF& view, int scale) {
  int w, h;
  std::vector<uint8_t> px = ToSrgb8(view, scale, &w, &h);
  WriteRgb8(dir, name, px, w, h);
}

void WriteContactSheet(const OutputDir& dir, const std::string& name,
                       const std::vector<ImageF>& views, int columns, int scale) {
  const int gap = 2, vw = views[0].width * scale, vh = views[0].height * scale;
  const int rows = int((views.size() + columns - 1) / columns);
  const int w = columns * vw + (columns + 1) * gap, h = rows * vh + (rows + 1) * gap;
  std::vector<uint8_t> sheet(size_t(w) * h * 3, 24);
  for (size_t i = 0; i < views.size(); ++i) {
    int tw, th;
    std::vector<uint8_t> px = ToSrgb8(views[i], scale, &tw, &th);
    const int ox = gap + int(i % columns) * (vw + gap), oy = gap + int(i / columns) * (vh + gap);
    for (int y = 0; y < th; ++y)
      std::copy_n(&px[size_t(y) * tw * 3], tw * 3, &sheet[(size_t(oy + y) * w + ox) * 3]);
  }
  WriteRgb8(dir, name, sheet, w, h);
}

void WriteSweepGif(const OutputDir& dir, const std::string& name, const std::vector<ImageF>& views,
                   int scale, int fps) {
  // OIIO writes by name: into the temporary file, created exclusively first and named through
  // its descriptor, so that the name leads to that file and nowhere else.
  PendingFile out = dir.Create(name);
  const std::string temp = "/proc/self/fd/" + std::to_string(out.RawFd());
  auto file = OIIO::ImageOutput::create("gif");
  int w, h;
  ToSrgb8(views[0], scale, &w, &h);
  OIIO::ImageSpec spec(w, h, 3, OIIO::TypeDesc::UINT8);
  spec.attribute("FramesPerSecond", OIIO::TypeRational, std::vector<int>{fps, 1}.data());
  spec.attribute("oiio:Movie", 1);
  spec.attribute("gif:LoopCount", 0);
  std::vector<OIIO::ImageSpec> specs(views.size(), spec);
  bool ok = file && file->open(temp, int(specs.size()), specs.data());
  for (size_t i = 0; ok && i < views.size(); ++i) {
    if (i > 0) ok = file->open(temp, specs[i], OIIO::ImageOutput::AppendSubimage);
    std::vector<uint8_t> px = ToSrgb8(views[i], scale, &w, &h);
    ok = ok && file->write_image(OIIO::TypeDesc::UINT8, px.data());
  }
  ok = ok && file->close();
  if (!ok) throw RuntimeError(out.Path() + ": cannot write the animation: " + OIIO::geterror());
  out.Commit();
}

void WriteSweepTables(const OutputDir& dir, const std::vector<SweepEntry>& entries,
                      const std::string& method) {
  std::ostringstream csv;
  csv << "eye_x_mm,eye_y_mm,eye_z_mm,angle_x_deg,angle_y_deg,angle_deg,psnr_db,ssim,max_abs,"
         "floor_psnr_db,floor_ssim\n";
  nlohmann::json j = {{"method", method}, {"views", nlohmann::json::array()}};
  for (const SweepEntry& e : entries) {
    char line[512];
    std::snprintf(line, sizeof line, "%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%s,%s,%s,%s,%s\n", e.eye.x,
                  e.eye.y, e.eye.z, e.angle_x_deg, e.angle_y_deg, e.angle_deg,
                  e.has_truth ? std::to_string(e.metrics.psnr_db).c_str() : "",
                  e.has_truth ? std::to_string(e.metrics.ssim).c_str() : "",
                  e.has_truth ? std::to_string(e.metrics.max_abs).c_str() : "",
                  e.has_floor ? std::to_string(e.floor_metrics.psnr_db).c_str() : "",
                  e.has_floor ? std::to_string(e.floor_metrics.ssim).c_str() : "");
    csv << line;
    nlohmann::json v = {{"eye_mm", {e.eye.x, e.eye.y, e.eye.z}},
                        {"angle_x_deg", e.angle_x_deg},
                        {"angle_y_deg", e.angle_y_deg},
                        {"angle_deg", e.angle_deg}};
    if (e.has_truth) {
      v["psnr_db"] = e.metrics.psnr_db;
      v["ssim"] = e.metrics.ssim;
      v["max_abs"] = e.metrics.max_abs;
    }
    if (e.has_floor) {
      v["floor_psnr_db"] = e.floor_metrics.psnr_db;
      v["floor_ssim"] = e.floor_metrics.ssim;
    }
    j["views"].push_back(v);
  }
  dir.WriteAtomically("metrics.csv", csv.str());
  dir.WriteAtomically("metrics.json", j.dump(1) + "\n");
}

void WriteSweepPage(const OutputDir& dir, const std::string& name, const std::vector<ImageF>& views,
                    const std::vector<SweepEntry>& entries, int columns, int rows, int scale,
                    const std::string& title) {
  nlohmann::json data = nlohmann::json::array();
  for (size_t i = 0; i < views.size(); ++i) {
    const SweepEntry& e = entries[i];
    char label[160];
    if (e.has_truth) {
      std::snprintf(label, sizeof label,
                    "eye %.0f, %.0f, %.0f mm; %.1f deg off axis; %.1f dB, SSIM %.3f", e.eye.x,
                    e.eye.y, e.eye.z, e.angle_deg, e.metrics.psnr_db, e.metrics.ssim);
    } else {
      std::snprintf(label, sizeof label, "eye %.0f, %.0f, %.0f mm; %.1f deg off axis", e.eye.x,
                    e.eye.y, e.eye.z, e.angle_deg);
    }
    data.push_back({{"src", PngDataUri(views[i], scale)}, {"label", label}});
  }
  std::ostringstream html;
  html << R"(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>)"
       << HtmlEscape(title) << R"(</title>
<style>
 body { background: #111; color: #ddd; font: 14px sans-serif; margin: 0; height: 100vh;
        display: flex; flex-direction: column; align-items: center; justify-content: center; }
 img { image-rendering: pixelated; border: 1px solid #444; }
 #label { margin-top: 8px; } .hint { color: #888; margin-top: 4px; }
</style></head><body>
<h3>)" << HtmlEscape(title)
       << R"(</h3>
<img id="view" alt="view of the hologram">
<div id="label"></div>
<div class="hint">Move the pointer across the page to move the eye across the viewing zone.</div>
<script>
const views = )"
       << data.dump() << R"(;
const columns = )"
       << columns << ", rows = " << rows << R"(;
const img = document.getElementById('view'), label = document.getElementById('label');
let current = -1;
function show(i) {
  if (i === current) return;
  current = i;
  img.src = views[i].src;
  label.textContent = views[i].label;
}
function onMove(x, y) {
  // Pointer at the left of the page: the eye at the left of the zone (as seen by the viewer).
  const c = Math.min(columns - 1, Math.max(0, Math.floor(x / window.innerWidth * columns)));
  const r = Math.min(rows - 1, Math.max(0, Math.floor(y / window.innerHeight * rows)));
  show(r * columns + c);
}
document.addEventListener('pointermove', e => onMove(e.clientX, e.clientY));
document.addEventListener('mousemove', e => onMove(e.clientX, e.clientY));
show(Math.floor(rows / 2) * columns + Math.floor(columns / 2));
if (location.hash === '#selftest') {
  const errors = [];
  window.addEventListener('error', e => errors.push(String(e.message)));
  const first = img.src;
  document.dispatchEvent(new MouseEvent('mousemove', {clientX: 1, clientY: 1}));
  const topLeft = img.src;
  document.dispatchEvent(new MouseEvent('mousemove', {clientX: window.innerWidth - 2, clientY: window.innerHeight - 2}));
  const bottomRight = img.src;
  const ok = errors.length === 0 && views.length > 1 && topLeft !== bottomRight && first.length > 100;
  const result = document.createElement('div');
  result.id = 'selftest';
  result.textContent = ok ? 'selftest-ok' : 'selftest-failed ' + errors.join('; ');
  document.body.appendChild(result);
}
</script></body></html>
)";
  dir.WriteAtomically(name, html.str());
}

}  // namespace hogel
