// Cached tables (jobs/table_cache.h): every input is a table cache file whose payload is returned
// only when intact, or a DPP table payload that decodes to a usable table (and encodes back to the
// same bytes) or is refused with InputError naming the file — never indexed out of range.
#include <cstring>

#include "jobs/table_cache.h"
#include "pipeline/dpp_table.h"
#include "tests/fuzz/fuzz.h"

namespace {

template <typename T>
T At(const std::string& bytes, size_t offset) {
  T v{};
  if (offset + sizeof v <= bytes.size()) std::memcpy(&v, bytes.data() + offset, sizeof v);
  return v;
}

// A payload as DecodeDppTable reads it, with the frequency, pixels and kernel it announces (a run
// passes its own; here the header's, so that mutations reach the checks behind them).
void DecodeTable(const std::string& bytes) {
  using namespace hogel;
  const uint32_t frequency = At<uint32_t>(bytes, 0), taps_per_pixel = At<uint32_t>(bytes, 4);
  const uint64_t taps = At<uint64_t>(bytes, 32);
  if (frequency < 1 || frequency > 512 || taps_per_pixel < 1 || taps % taps_per_pixel != 0) return;
  const DppKernel kernel = taps_per_pixel == 1 ? DppKernel::kConstant : DppKernel::kLinear;
  try {
    const DppTable t =
        DecodeDppTable(bytes, "fuzz.table", int(frequency), size_t(taps / taps_per_pixel), kernel);
    const LargeVector<char> again = EncodeDppTable(t);
    fuzz::Check(std::string(again.data(), again.size()) == bytes, "a table does not encode back");
  } catch (const InputError& e) {
    fuzz::CheckClearError(e);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace hogel;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  DecodeTable(bytes);
  try {
    // The key a file was kept under is in the file; a run asks for its own.
    const uint32_t key_bytes = At<uint32_t>(bytes, 12);
    const std::string key =
        bytes.size() >= 24 + size_t(key_bytes) ? bytes.substr(24, key_bytes) : "";
    const std::string_view payload = FolderTableCache::Payload(bytes, "fuzz.cache", key);
    DecodeTable(std::string(payload));
  } catch (const InputError& e) {
    fuzz::CheckClearError(e);
  }
  return 0;
}
