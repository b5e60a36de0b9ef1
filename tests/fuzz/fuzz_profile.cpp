// Printer profiles: every input is read or refused with clear diagnostics; a profile that reads
// writes back to TOML that reads back equal.
#include "common/config.h"
#include "printers/profile.h"
#include "tests/fuzz/fuzz.h"

namespace {

hogel::PrinterProfile Read(const std::string& text, const std::string& file,
                           hogel::Diagnostics* diags) {
  hogel::PrinterProfile p;
  if (std::optional<hogel::ConfigTable> t = hogel::ConfigTable::ParseText(text, file, diags)) {
    p = hogel::ReadPrinter(*t);
    t->ReportUnused();
  }
  return p;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace hogel;
  const std::string text(reinterpret_cast<const char*>(data), size);
  Diagnostics diags;
  PrinterProfile p = Read(text, "fuzz-printer.toml", &diags);
  if (!diags.Empty()) {
    fuzz::CheckClearError(InputError(diags.Items()));
    return 0;
  }
  const std::string written = PrinterToToml(p);
  Diagnostics again_diags;
  PrinterProfile again = Read(written, "written.toml", &again_diags);
  fuzz::Check(again_diags.Empty(), "a profile written back does not read: " + written);
  fuzz::Check(again == p, "a profile written back reads different:\n" + written);
  return 0;
}
