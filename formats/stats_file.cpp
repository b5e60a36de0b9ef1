#include "formats/stats_file.h"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <type_traits>

#include "common/error.h"
#include "common/stats.h"
#include "formats/output_dir.h"

namespace hogel {
namespace {

enum class Combine { kSum, kMax, kMinSet, kFirst, kUnion };

template <typename T>
nlohmann::json ToJson(const T& v) {
  if constexpr (std::is_enum_v<T>) {
    return NameOf(v);
  } else {
    return v;
  }
}

template <typename T>
void FromJson(const nlohmann::json& j, const char* key, T* out, const std::string& path) {
  if constexpr (std::is_enum_v<T>) {
    const std::string name = j.at(key).get<std::string>();
    const std::optional<T> e = FromName<T>(name);
    if (!e) throw RuntimeError(path + ": '" + key + "' is \"" + name.substr(0, 40) + "\"");
    *out = *e;
  } else {
    j.at(key).get_to(*out);
  }
}

template <typename T>
void Sum(T* total, const T& v, const char* name) {
  if constexpr (std::is_integral_v<T>) {
    if (__builtin_add_overflow(*total, v, total)) {
      throw RuntimeError(std::string("stats: the runs' ") + name + " do not fit in " +
                         std::to_string(8 * sizeof(T)) +
                         " bits when added up (a corrupt stats file?)");
    }
  } else if constexpr (std::is_floating_point_v<T>) {
    *total += v;
  } else {
    static_assert(std::is_same_v<T, std::vector<int64_t>>, "kSum adds numbers or lists of them");
    if (total->size() < v.size()) total->resize(v.size(), 0);
    for (size_t i = 0; i < v.size(); ++i) Sum(&(*total)[i], v[i], name);
  }
}

// Each rule at compile time, so that a rule given to a type it cannot combine does not build.
template <Combine C, typename T>
void CombineInto(T* total, const T& v, const char* name) {
  if constexpr (C == Combine::kSum) {
    Sum(total, v, name);
  } else if constexpr (C == Combine::kMax) {
    static_assert(std::is_arithmetic_v<T> || std::is_enum_v<T>, "kMax needs an ordered value");
    *total = std::max(*total, v);
  } else if constexpr (C == Combine::kMinSet) {
    static_assert(std::is_arithmetic_v<T>, "kMinSet needs a number");
    if (v != 0) *total = *total == 0 ? v : std::min(*total, v);
  } else if constexpr (C == Combine::kUnion) {
    static_assert(std::is_same_v<T, std::vector<std::string>>, "kUnion needs lines");
    for (const std::string& line : v) {
      if (std::find(total->begin(), total->end(), line) == total->end()) total->push_back(line);
    }
  }
}

}  // namespace

double RunStats::PositionalSaving() const {
  return MeasuredPositionalSaving(ortho_lattice_samples, ortho_per_hogel_samples);
}

double RunStats::CompressionRatio() const {
  return bytes_on_disk > 0 ? double(bytes_uncompressed) / double(bytes_on_disk) : 0.0;
}

nlohmann::json StatsToJson(const RunStats& s) {
  nlohmann::json j;
  j["stats_version"] = kStatsVersion;
#define HOGEL_TO_JSON(type, name, init, combine) j[#name] = ToJson(s.name);
  HOGEL_RUN_STATS(HOGEL_TO_JSON)
#undef HOGEL_TO_JSON
  j["positional_saving"] = s.PositionalSaving();
  j["compression_ratio"] = s.CompressionRatio();
  return j;
}

RunStats StatsFromJson(const nlohmann::json& j, const std::string& path) {
  RunStats s;
  try {
    int version = j.at("stats_version").get<int>();
    if (version != kStatsVersion) {
      throw RuntimeError(path + ": stats_version " + std::to_string(version) + ", expected " +
                         std::to_string(kStatsVersion));
    }
#define HOGEL_FROM_JSON(type, name, init, combine) FromJson(j, #name, &s.name, path);
    HOGEL_RUN_STATS(HOGEL_FROM_JSON)
#undef HOGEL_FROM_JSON
  } catch (const nlohmann::json::exception& e) {
    throw RuntimeError(path + ": bad stats file: " + e.what());
  }
  return s;
}

RunStats MergeRunStats(const std::vector<RunStats>& runs) {
  RunStats total = runs.front();
  for (size_t i = 1; i < runs.size(); ++i) {
#define HOGEL_COMBINE(type, name, init, combine) \
  CombineInto<Combine::combine>(&total.name, runs[i].name, #name);
    HOGEL_RUN_STATS(HOGEL_COMBINE)
#undef HOGEL_COMBINE
  }
  return total;
}

void WriteStats(const std::string& path, const RunStats& s) {
  WriteFileAtomically(path, StatsToJson(s).dump(1) + "\n");
}

RunStats StatsFromText(const std::string& text, const std::string& where) {
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) throw RuntimeError(where + ": not valid JSON");
  return StatsFromJson(j, where);
}

RunStats ReadStats(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw RuntimeError(path + ": cannot open");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return StatsFromText(text, path);
}

}  // namespace hogel
