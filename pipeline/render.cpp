#include "pipeline/render.h"

#include <mutex>

#include "common/parallel.h"
#include "common/stats.h"

namespace hogel {

namespace {

// The sink's RowSink, timed (the sink's share of the thread time) and counting the pixels given.
class TimedRows : public RowSink {
 public:
  TimedRows(RowSink* inner, double* seconds, int64_t* pixels)
      : inner_(inner), seconds_(seconds), pixels_(pixels) {}
  void Begin(int width, int height, int channels) override {
    Stopwatch watch;
    inner_->Begin(width, height, channels);
    *seconds_ += watch.Seconds();
  }
  void Rows(int y0, const ImageF& band) override {
    Stopwatch watch;
    inner_->Rows(y0, band);
    *seconds_ += watch.Seconds();
    *pixels_ += int64_t(band.width) * band.height;
  }

 private:
  RowSink* inner_;
  double* seconds_;
  int64_t* pixels_;
};

}  // namespace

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
      const glm::dvec3 centre = grid.Center(h.col, h.row);
      ImageF* const depth_image = depth ? &slot.depth : nullptr;
      if (RowSink* rows = sink->BeginRows(h, slot_index)) {
        // Rows as they are computed, so that the float image never goes to memory whole.
        TimedRows timed(rows, &slot.sink_seconds, &slot.pixels);
        method.RenderRows(h, centre, &timed, slot_index, &slot.counters, depth_image);
        Stopwatch write;
        sink->EndRows(h, slot_index, depth_image);
        slot.sink_seconds += write.Seconds();
      } else {
        method.RenderHogel(h, centre, &slot.image, slot_index, &slot.counters, depth_image);
        Stopwatch write;
        sink->Consume(h, slot.image, depth_image);
        slot.sink_seconds += write.Seconds();
        slot.pixels += int64_t(slot.image.width) * slot.image.height;
      }
      ++slot.hogels;
      progress->Advance();
    }
  });
  RenderTotals t;
  for (const Slot& s : slots) {
    t.hogels += s.hogels;
    t.lines_traced += s.counters.trace.traced;
    t.lines_culled += s.counters.trace.culled;
    t.lines_hit += s.counters.trace.hits;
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
