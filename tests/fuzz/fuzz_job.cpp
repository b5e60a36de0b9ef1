// Job files: every input parses, or is refused with clear diagnostics; a parsed job's resolved
// TOML reads back to the same job with the same hash.
#include "jobs/job.h"
#include "tests/fuzz/fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace hogel;
  const std::string text(reinterpret_cast<const char*>(data), size);
  Job job;
  try {
    job = ParseJob(text, "fuzz-job.toml", "/nonexistent-base");
  } catch (const InputError& e) {
    fuzz::CheckClearError(e);
    return 0;
  }
  const std::string resolved = JobToToml(job);
  Job again;
  try {
    again = ParseJob(resolved, "resolved.toml", "/");
  } catch (const InputError& e) {
    fuzz::FuzzFail(std::string("the resolved job does not read back: ") + e.what() + "\n" +
                   resolved);
  }
  fuzz::Check(again == job, "the resolved job reads back different:\n" + resolved);
  fuzz::Check(JobToToml(again) == resolved, "the resolved job is not stable");
  fuzz::Check(JobHash(again, {}) == JobHash(job, {}), "the hash changed through the resolved job");
  return 0;
}
