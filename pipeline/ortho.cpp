#include "pipeline/ortho.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

#include <glm/geometric.hpp>

#include "common/parallel.h"
#include "common/stats.h"
#include "pipeline/window_tracer.h"

namespace hogel {

OrthoLattice::OrthoLattice(const glm::dvec3& d, const HogelGrid& grid, double spacing_mm) {
  const glm::dvec3 ex(1, 0, 0), ey(0, 1, 0);
  const glm::dvec3 u = glm::normalize(ex - d.x * d);
  const glm::dvec3 v = glm::cross(d, u);
  origin_ = grid.Center(0, 0);
  su_ = spacing_mm * u;
  sv_ = spacing_mm * v;
  // Hogel (col, row) sits at origin + col * pitch * ex - row * pitch * ey.
  const double k = grid.pitch_mm / spacing_mm;
  a_col_ = k * glm::dot(ex, u);
  a_row_ = -k * glm::dot(ey, u);
  b_col_ = k * glm::dot(ex, v);
  b_row_ = -k * glm::dot(ey, v);
}

std::vector<OrthoLattice::Span> OrthoLattice::Needed(const HogelRect& rect, bool nearest) const {
  // The lattice rows the rect can touch: beta is affine in (col, row), so its extremes are at the
  // rect's corners.
  double beta_lo = 1e300, beta_hi = -1e300;
  for (int row : {rect.row0, rect.row1 - 1})
    for (int col : {rect.col0, rect.col1 - 1}) {
      beta_lo = std::min(beta_lo, HogelCoords(col, row).y);
      beta_hi = std::max(beta_hi, HogelCoords(col, row).y);
    }
  const int64_t first = int64_t(std::floor(beta_lo)) - 1;
  const size_t count = size_t(int64_t(std::floor(beta_hi)) + 3 - first);
  std::vector<Span> rows(count, Span{0, INT64_MAX, INT64_MIN});
  auto need = [&](int64_t n, int64_t m0, int64_t m1) {
    Span& s = rows[size_t(n - first)];
    s.m0 = std::min(s.m0, m0);
    s.m1 = std::max(s.m1, m1);
  };
  for (int row = rect.row0; row < rect.row1; ++row) {
    // One hogel row is a segment in lattice coordinates; take its bounding box.
    glm::dvec2 a = HogelCoords(rect.col0, row), b = HogelCoords(rect.col1 - 1, row);
    double alo = std::min(a.x, b.x), ahi = std::max(a.x, b.x);
    double blo = std::min(a.y, b.y), bhi = std::max(a.y, b.y);
    if (nearest) {
      for (int64_t n = std::llround(blo); n <= std::llround(bhi); ++n) {
        need(n, std::llround(alo), std::llround(ahi));
      }
    } else {
      for (int64_t n = int64_t(std::floor(blo)); n <= int64_t(std::floor(bhi)) + 1; ++n) {
        need(n, int64_t(std::floor(alo)), int64_t(std::floor(ahi)) + 1);
      }
    }
  }
  // Every row from the first to the last, empty ones (m0 > m1) included, so that row n is
  // spans[n - spans.front().n].
  for (size_t i = 0; i < rows.size(); ++i) rows[i].n = first + int64_t(i);
  return rows;
}

int64_t CountOrthoSamples(const std::vector<glm::dvec3>& dirs, const HogelGrid& grid,
                          const HogelRect& rect, const OrthoOptions& o) {
  std::vector<int64_t> per_slot(MaxWorkerSlots(), 0);
  ParallelFor(dirs.size(), 256, [&](size_t begin, size_t end, int slot) {
    for (size_t k = begin; k < end; ++k) {
      OrthoLattice lattice(dirs[k], grid, grid.pitch_mm * o.spacing_factor);
      for (const auto& s : lattice.Needed(rect, o.nearest)) {
        per_slot[slot] += s.Count();
      }
    }
  });
  int64_t total = 0;
  for (int64_t n : per_slot) total += n;
  return total;
}

double PredictedPositionalSaving(const std::vector<glm::dvec3>& dirs) {
  double sum = 0;
  for (const glm::dvec3& d : dirs) sum += d.z;
  return 1.0 - sum / double(dirs.size());
}

namespace {

// One direction's lattice samples for a tile: traced, then read back at each hogel.
struct LatticeImage {
  std::vector<OrthoLattice::Span> spans;
  std::vector<size_t> row_start;  // offset of each span's first sample, in samples
  std::vector<float> rgb;

  const float* At(int64_t m, int64_t n) const {
    const size_t r = size_t(n - spans.front().n);
    return &rgb[(row_start[r] + size_t(m - spans[r].m0)) * 3];
  }
};

int64_t TraceLattice(const RayScene& scene, const OrthoLattice& lattice, const glm::dvec3& d,
                     LatticeImage* image, TraceCounters* counters) {
  image->row_start.clear();
  size_t total = 0;
  for (size_t r = 0; r < image->spans.size(); ++r) {
    image->row_start.push_back(total);
    total += size_t(image->spans[r].Count());
  }
  image->rgb.assign(total * 3, 0.0f);
  // 4 x 4 blocks of lattice samples per packet: compact footprints keep the traversal coherent
  // (16 samples of one row would spread over 16 pitches).
  glm::dvec3 points[16];
  float* outs[16];
  const auto& spans = image->spans;
  for (size_t r0 = 0; r0 < spans.size(); r0 += 4) {
    const size_t r1 = std::min(spans.size(), r0 + 4);
    int64_t lo = INT64_MAX, hi = INT64_MIN;
    for (size_t r = r0; r < r1; ++r) {
      if (spans[r].m0 > spans[r].m1) continue;
      lo = std::min(lo, spans[r].m0);
      hi = std::max(hi, spans[r].m1);
    }
    for (int64_t m0 = lo; m0 <= hi; m0 += 4) {
      int lanes = 0;
      for (size_t r = r0; r < r1; ++r) {
        for (int64_t m = std::max(m0, spans[r].m0); m <= std::min(m0 + 3, spans[r].m1); ++m) {
          points[lanes] = lattice.Point(m, spans[r].n);
          outs[lanes++] = &image->rgb[(image->row_start[r] + size_t(m - spans[r].m0)) * 3];
        }
      }
      if (lanes > 0) TraceParallelLines(scene, points, d, lanes, outs, counters);
    }
  }
  return int64_t(total);
}

}  // namespace

int64_t TraceOrthoTile(const RayScene& scene, const HogelGrid& grid, const HogelRect& tile,
                       const std::vector<glm::dvec3>& dirs, const OrthoOptions& o,
                       std::vector<float>* out, TraceCounters* counters, Progress* progress) {
  const size_t d_count = dirs.size();
  const int tw = tile.col1 - tile.col0;
  out->assign(size_t(tile.Count()) * d_count * 3, 0.0f);
  struct Slot {
    LatticeImage image;
    TraceCounters counters;
    int64_t samples = 0;
  };
  std::vector<Slot> slots(MaxWorkerSlots());
  ParallelFor(d_count, 16, [&](size_t begin, size_t end, int slot_index) {
    Slot& slot = slots[slot_index];
    for (size_t k = begin; k < end; ++k) {
      OrthoLattice lattice(dirs[k], grid, grid.pitch_mm * o.spacing_factor);
      slot.image.spans = lattice.Needed(tile, o.nearest);
      slot.samples += TraceLattice(scene, lattice, dirs[k], &slot.image, &slot.counters);
      for (int row = tile.row0; row < tile.row1; ++row) {
        for (int col = tile.col0; col < tile.col1; ++col) {
          const glm::dvec2 ab = lattice.HogelCoords(col, row);
          float* dst =
              &(*out)[((size_t(row - tile.row0) * tw + (col - tile.col0)) * d_count + k) * 3];
          if (o.nearest) {
            const float* s = slot.image.At(std::llround(ab.x), std::llround(ab.y));
            std::copy_n(s, 3, dst);
            continue;
          }
          const int64_t m = int64_t(std::floor(ab.x)), n = int64_t(std::floor(ab.y));
          const float fa = float(ab.x - m), fb = float(ab.y - n);
          const float* s00 = slot.image.At(m, n);
          const float* s10 = slot.image.At(m + 1, n);
          const float* s01 = slot.image.At(m, n + 1);
          const float* s11 = slot.image.At(m + 1, n + 1);
          for (int c = 0; c < 3; ++c) {
            dst[c] = (1 - fb) * ((1 - fa) * s00[c] + fa * s10[c]) +
                     fb * ((1 - fa) * s01[c] + fa * s11[c]);
          }
        }
      }
      if (progress) progress->Advance(tile.Count());
    }
  });
  int64_t samples = 0;
  for (const Slot& s : slots) {
    samples += s.samples;
    counters->Add(s.counters);
  }
  return samples;
}

int64_t OrthoTileHogels(size_t directions, const OrthoOptions& o) {
  const int64_t per_hogel_bytes = int64_t(directions) * 3 * int64_t(sizeof(float));
  const int64_t tile_hogels = o.memory_budget_bytes / per_hogel_bytes;
  if (tile_hogels < 1) {
    throw std::invalid_argument("memory_budget_mb is too small: one hogel's light field (" +
                                std::to_string(directions) + " directions) needs " +
                                std::to_string((per_hogel_bytes + (1 << 20) - 1) >> 20) + " MB");
  }
  return tile_hogels;
}

OrthoTotals RenderHogelsOrthogonal(Method& method, const RayScene& scene, const HogelGrid& grid,
                                   const HogelRect& rect, const std::vector<HogelIndex>& hogels,
                                   const OrthoOptions& o, HogelSink* sink, Progress* progress) {
  Stopwatch wall;
  const std::vector<glm::dvec3> dirs = method.SampleDirections();
  const int64_t tile_hogels = OrthoTileHogels(dirs.size(), o);
  OrthoTotals totals;
  const int width = rect.col1 - rect.col0, height = rect.row1 - rect.row0;
  // Square-ish tiles: the re-traced margin of a tile grows with its perimeter.
  const int64_t side = std::max<int64_t>(1, int64_t(std::sqrt(double(tile_hogels))));
  // Balanced: equal tiles rather than full ones plus a thin remainder.
  const int64_t tiles_x =
      (width + std::min<int64_t>(width, side) - 1) / std::min<int64_t>(width, side);
  totals.tile_w = int((width + tiles_x - 1) / tiles_x);
  const int64_t rows = std::max<int64_t>(1, std::min<int64_t>(height, tile_hogels / totals.tile_w));
  const int64_t tiles_y = (height + rows - 1) / rows;
  totals.tile_h = int((height + tiles_y - 1) / tiles_y);
  std::set<std::pair<int, int>> todo;
  for (HogelIndex h : hogels) todo.insert({h.row, h.col});
  // Units: 2 x D per hogel; a hogel's tile tracing one direction adds one unit per hogel, and
  // finishing the hogel adds D.
  const int64_t d_count = int64_t(dirs.size());
  progress->SetUnitsPerItem(2 * d_count);
  progress->SetTotal(int64_t(hogels.size()) * 2 * d_count);
  std::vector<float> buffer;
  struct Slot {
    std::vector<float> samples;
    ImageF image;
    HogelCounters counters;
    double sink_seconds = 0;
    int64_t hogels = 0, pixels = 0;
  };
  std::vector<Slot> slots(MaxWorkerSlots());
  TraceCounters trace;
  double trace_seconds = 0;
  for (int row0 = rect.row0; row0 < rect.row1; row0 += totals.tile_h) {
    for (int col0 = rect.col0; col0 < rect.col1; col0 += totals.tile_w) {
      if (progress->Cancelled()) break;
      HogelRect tile{col0, row0, std::min(rect.col1, col0 + totals.tile_w),
                     std::min(rect.row1, row0 + totals.tile_h)};
      std::vector<HogelIndex> in_tile;
      for (int r = tile.row0; r < tile.row1; ++r)
        for (int c = tile.col0; c < tile.col1; ++c)
          if (todo.count({r, c})) in_tile.push_back({c, r});
      if (in_tile.empty()) continue;
      Stopwatch t;
      // Tiles with resumed hogels trace for all of them; count the work of this run's hogels.
      totals.lattice_samples +=
          TraceOrthoTile(scene, grid, tile, dirs, o, &buffer, &trace,
                         in_tile.size() == size_t(tile.Count()) ? progress : nullptr);
      if (in_tile.size() != size_t(tile.Count()))
        progress->Advance(int64_t(in_tile.size()) * d_count);
      trace_seconds += t.Seconds() * ThreadsInUse();  // thread time, like the per-hogel path
      totals.tile_buffer_bytes = std::max(totals.tile_buffer_bytes, int64_t(buffer.size() * 4));
      ++totals.tiles;
      const int tw = tile.col1 - tile.col0;
      ParallelFor(in_tile.size(), 1, [&](size_t begin, size_t end, int slot_index) {
        Slot& slot = slots[slot_index];
        for (size_t i = begin; i < end; ++i) {
          const HogelIndex h = in_tile[i];
          const size_t offset =
              (size_t(h.row - tile.row0) * tw + (h.col - tile.col0)) * dirs.size() * 3;
          slot.samples.assign(buffer.begin() + offset, buffer.begin() + offset + dirs.size() * 3);
          method.FinishHogel(h, slot.samples, &slot.image, slot_index, &slot.counters);
          Stopwatch write;
          sink->Consume(h, slot.image,
                        nullptr);  // depth is refused with orthogonal planes (jobs/job.cpp)
          slot.sink_seconds += write.Seconds();
          ++slot.hogels;
          slot.pixels += int64_t(slot.image.width) * slot.image.height;
          progress->Advance(d_count);
        }
      });
    }
  }
  RenderTotals& t = totals.render;
  t.lines_traced = trace.traced;
  t.lines_culled = trace.culled;
  t.lines_hit = trace.hits;
  t.trace_seconds = trace_seconds;
  for (const Slot& s : slots) {
    t.hogels += s.hogels;
    t.printer_pixels += s.pixels;
    t.resample_seconds += s.counters.resample_seconds;
    t.sink_seconds += s.sink_seconds;
  }
  totals.per_hogel_samples = t.hogels * int64_t(dirs.size());
  t.wall_seconds = wall.Seconds();
  return totals;
}

}  // namespace hogel
