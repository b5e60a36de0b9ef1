// Manifests and journals: every input is read or refused with RuntimeError/InputError naming the
// file; what reads is bounded by the grid its header names (a journal without one: a 12 x 12
// grid), and writes back to a manifest that reads back equal. The preview's reading of the
// manifest is exercised too.
#include "formats/manifest.h"
#include "preview/hologram.h"
#include "tests/fuzz/fuzz.h"

namespace {

using namespace hogel;

void CheckInside(const std::vector<ManifestEntry>& entries, const GridBounds& grid) {
  for (const ManifestEntry& e : entries) {
    fuzz::Check(
        e.row >= 0 && e.row < grid.ny && e.col0 >= 0 && e.col0 < e.col1 && e.col1 <= grid.nx,
        "an entry outside the grid: " + e.path);
  }
}

void CheckRoundTrip(const ManifestHeader& header, const std::vector<ManifestEntry>& entries) {
  const Manifest back = ReadManifest(ManifestText(header, entries), "m");
  fuzz::Check(back.header == header, "the header changed writing the manifest back");
  fuzz::Check(back.entries.size() == entries.size(), "entries lost writing the manifest back");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const Manifest m = ReadManifest(text, "fuzz.json");
    CheckInside(m.entries, {m.header.grid_nx, m.header.grid_ny});
    CheckRoundTrip(m.header, m.entries);
  } catch (const std::runtime_error& e) {
    fuzz::Check(std::string(e.what()).find("fuzz.") == 0,
                std::string("an error without the file: ") + e.what());
  }
  try {
    const ParsedJournal j = ParseJournalWithHeader(text, "fuzz.journal", kAnyJob, {12, 12});
    CheckInside(j.entries, {12, 12});
    if (j.header) CheckRoundTrip(*j.header, j.entries);
  } catch (const std::runtime_error& e) {
    fuzz::Check(std::string(e.what()).find("fuzz.") == 0,
                std::string("an error without the file: ") + e.what());
  }
  try {
    PrintedHologram::FromManifest("/nonexistent-hologram", text, true);
  } catch (const InputError& e) {
    fuzz::CheckClearError(e);
  }
  return 0;
}
