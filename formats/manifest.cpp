#include "formats/manifest.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>

#include "common/error.h"
#include "formats/atomic_file.h"

namespace hogel {

nlohmann::json EntryToJson(const ManifestEntry& e) {
  nlohmann::json j = {{"path", e.path}, {"row", e.row}};
  if (e.col1 == e.col0 + 1) {
    j["col"] = e.col0;
  } else {
    j["cols"] = {e.col0, e.col1};
  }
  j["bytes"] = e.bytes;
  j["xxh3"] = e.xxh3;
  return j;
}

ManifestEntry EntryFromJson(const nlohmann::json& j, const std::string& where) {
  try {
    ManifestEntry e;
    e.path = j.at("path").get<std::string>();
    e.row = j.at("row").get<int>();
    if (j.contains("col")) {
      e.col0 = j.at("col").get<int>();
      e.col1 = e.col0 + 1;
    } else {
      e.col0 = j.at("cols").at(0).get<int>();
      e.col1 = j.at("cols").at(1).get<int>();
    }
    e.bytes = j.at("bytes").get<int64_t>();
    e.xxh3 = j.at("xxh3").get<std::string>();
    return e;
  } catch (const nlohmann::json::exception& ex) {
    throw RuntimeError(where + ": bad manifest entry: " + ex.what());
  }
}

Journal::Journal(const std::string& path, const std::string& job_hash, bool append) : path_(path) {
  bool exists = append && std::ifstream(path).good();
  file_ = std::fopen(path.c_str(), exists ? "a" : "w");
  if (!file_) throw RuntimeError(path + ": cannot open the journal for writing");
  if (!exists) {
    std::fprintf(file_, "%s\n", nlohmann::json({{"job_hash", job_hash}}).dump().c_str());
    std::fflush(file_);
  }
}

Journal::~Journal() {
  if (file_) std::fclose(file_);
}

void Journal::Append(const ManifestEntry& entry) {
  std::string line = EntryToJson(entry).dump() + "\n";
  std::lock_guard<std::mutex> lock(mutex_);
  if (std::fputs(line.c_str(), file_) < 0 || std::fflush(file_) != 0) {
    throw RuntimeError(path_ + ": cannot append to the journal: " + std::strerror(errno));
  }
}

std::vector<ManifestEntry> ReadJournal(const std::string& path, const std::string& job_hash) {
  std::vector<ManifestEntry> entries;
  std::ifstream in(path);
  if (!in) return entries;
  std::string line;
  bool first = true;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded()) continue;  // torn line from an interrupted write
    if (first) {
      first = false;
      std::string hash = j.value("job_hash", "");
      if (job_hash != kAnyJob && hash != job_hash) {
        throw RuntimeError(path + ": this output folder holds a different job (hash " + hash +
                           ", this job is " + job_hash +
                           "); write to another folder, or run without --resume");
      }
      continue;
    }
    entries.push_back(EntryFromJson(j, path + ":" + std::to_string(number)));
  }
  return entries;
}

std::vector<ManifestEntry> ReadManifestEntries(const std::string& path,
                                               const std::string& job_hash) {
  std::vector<ManifestEntry> entries;
  std::ifstream in(path);
  if (!in) return entries;
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded()) throw RuntimeError(path + ": not valid JSON");
  std::string hash = j.value("job_hash", "");
  if (job_hash != kAnyJob && hash != job_hash) {
    throw RuntimeError(path + ": this output folder holds a different job (hash " + hash +
                       ", this job is " + job_hash +
                       "); write to another folder, or run without --resume");
  }
  for (const auto& e : j.value("files", nlohmann::json::array())) {
    entries.push_back(EntryFromJson(e, path));
  }
  return entries;
}

void WriteManifest(const std::string& path, nlohmann::json info,
                   std::vector<ManifestEntry> entries) {
  std::sort(entries.begin(), entries.end(), [](const ManifestEntry& a, const ManifestEntry& b) {
    return std::tie(a.row, a.col0) < std::tie(b.row, b.col0);
  });
  info["manifest_version"] = kManifestVersion;
  nlohmann::json files = nlohmann::json::array();
  for (const ManifestEntry& e : entries) files.push_back(EntryToJson(e));
  info["files"] = std::move(files);
  WriteFileAtomically(path, info.dump(1) + "\n");
}

}  // namespace hogel
