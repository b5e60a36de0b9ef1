#include "pipeline/render.h"

#include <mutex>

#include "common/parallel.h"
#include "common/stats.h"

namespace hogel {

RenderTotals RenderHogels(Method& method, const HogelGrid& grid,
                          const std::vector<HogelIndex>& hogels, HogelSink* sink,
                          Progress* progress, bool depth) {
  Stopwatch wall;
  struct Slot {
    ImageF image, depth;
    HogelCounters counters;
    double sink_seconds = 0;
    int64_t hogels = 0;
    int64_t pixels = 0;
  };
  std::vector<Slot> slots(MaxWorkerSlots());
  ParallelFor(hogels.size(), 1, [&](size_t begin, size_t end, int slot_index) {
    Slot& slot = slots[slot_index];
    for (size_t i = begin; i < end; ++i) {
      if (progress->Cancelled()) return;
      const HogelIndex h = hogels[i];
      method.RenderHogel(h, grid.Center(h.col, h.row), &slot.image, slot_index, &slot.counters,
                         depth ? &slot.depth : nullptr);
      Stopwatch write;
      sink->Consume(h, slot.image, depth ? &slot.depth : nullptr);
      slot.sink_seconds += write.Seconds();
      ++slot.hogels;
      slot.pixels += int64_t(slot.image.width) * slot.image.height;
      progress->Advance();
    }
  });
  RenderTotals t;
  for (const Slot& s : slots) {
    t.hogels += s.hogels;
    t.lines_traced += s.counters.trace.traced;
    t.lines_culled += s.counters.trace.culled;
    t.printer_pixels += s.pixels;
    t.edge_pixels += s.counters.edge_pixels;
    t.trace_seconds += s.counters.trace_seconds;
    t.resample_seconds += s.counters.resample_seconds;
    t.sink_seconds += s.sink_seconds;
    t.adaptive.Add(s.counters.adaptive);
  }
  t.wall_seconds = wall.Seconds();
  return t;
}

}  // namespace hogel
