// The compare report's files (reports/compare.h), written from its measured rows.
#pragma once

#include <string>

#include "jobs/job.h"
#include "reports/compare_rows.h"

namespace hogel {

// compare.csv, compare.json, differences.csv, the charts' SVGs and index.html in `dir`; `probes`
// is how many hogel images the hogel PSNR compares.
void WriteCompareOutputs(const Job& job, const CompareReport& report, size_t probes,
                         const std::string& dir);

}  // namespace hogel
