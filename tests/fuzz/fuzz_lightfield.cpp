// Kept light-field files: every input decodes or is refused with InputError naming the file; what
// decodes encodes back to the same bytes.
#include "formats/lightfield.h"
#include "tests/fuzz/fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace hogel;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    uint64_t sum = 0;
    DirectionTable t = DecodeDirectionTable(bytes, "fuzz.hdt", &sum);
    fuzz::Check(EncodeDirectionTable(t) == bytes, "a direction table does not encode back");
  } catch (const InputError& e) {
    fuzz::CheckClearError(e);
  }
  try {
    HogelSamples s = DecodeHogelSamples(bytes, "fuzz.hls");
    fuzz::Check(EncodeHogelSamples(s) == bytes, "a sample file does not encode back");
  } catch (const InputError& e) {
    fuzz::CheckClearError(e);
  }
  return 0;
}
