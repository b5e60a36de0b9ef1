// Manifests and journals: every input is read or refused with RuntimeError/InputError; what reads
// is bounded by the grid and writes back to a manifest that reads back equal. The preview's reading
// of the manifest's geometry is exercised too.
#include "formats/manifest.h"
#include "preview/hologram.h"
#include "tests/fuzz/fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace hogel;
  const std::string text(reinterpret_cast<const char*>(data), size);
  const GridBounds grid{12, 12};
  for (bool journal : {false, true}) {
    std::vector<ManifestEntry> entries;
    try {
      entries = journal ? ParseJournal(text, "fuzz.journal", kAnyJob, grid)
                        : ParseManifest(text, "fuzz.json", kAnyJob, grid);
    } catch (const RuntimeError& e) {
      fuzz::Check(std::string(e.what()).find("fuzz.") == 0,
                  std::string("an error without the file: ") + e.what());
      continue;
    }
    for (const ManifestEntry& e : entries) {
      fuzz::Check(
          e.row >= 0 && e.row < grid.ny && e.col0 >= 0 && e.col0 < e.col1 && e.col1 <= grid.nx,
          "an entry outside the grid: " + e.path);
    }
    std::vector<ManifestEntry> back =
        ParseManifest(ManifestText({{"job_hash", "x"}}, entries), "m", "x", grid);
    fuzz::Check(back.size() == entries.size(), "entries lost writing the manifest back");
  }
  try {
    PrintedHologram::FromManifest("/nonexistent-hologram", text, true);
  } catch (const InputError& e) {
    fuzz::CheckClearError(e);
  }
  return 0;
}
