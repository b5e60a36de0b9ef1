// The closed sets that describe how a run sampled its light field. The pipeline implements them
// (pipeline/method.h) and the files of a run record them (formats/manifest.h, stats_file.h), so
// they are vocabulary shared by both rather than part of either.
#pragma once

#include <array>
#include <string_view>
#include <utility>

#include "common/enum_names.h"

namespace hogel {

// direct: every printer pixel traced (the reference); 2pp: a planar window traced and resampled;
// dpp: isotropic icosahedral samples gathered into the printer's window.
enum class MethodKind { kDirect, kTwoPlane, kDpp };
template <>
struct EnumNames<MethodKind> {
  static constexpr std::array<std::pair<MethodKind, std::string_view>, 3> kNames{
      {{MethodKind::kDirect, "direct"}, {MethodKind::kTwoPlane, "2pp"}, {MethodKind::kDpp, "dpp"}}};
};

// kPerHogel: a pinhole view from every hogel; kOrthogonal: one orthographic image per direction on
// a plane orthogonal to it (pipeline/ortho.h).
enum class Planes { kPerHogel, kOrthogonal };
template <>
struct EnumNames<Planes> {
  static constexpr std::array<std::pair<Planes, std::string_view>, 2> kNames{
      {{Planes::kPerHogel, "per_hogel"}, {Planes::kOrthogonal, "orthogonal"}}};
};

// Where a method's precomputed tables came from: none (direct), read from the output folder's
// cache, or built by this run. In this order: runs of one job combine to the last that any of
// them reports (one shard that built its table makes the job's "built").
enum class TableSource { kNone, kCache, kBuilt };
template <>
struct EnumNames<TableSource> {
  static constexpr std::array<std::pair<TableSource, std::string_view>, 3> kNames{
      {{TableSource::kNone, "none"},
       {TableSource::kCache, "cache"},
       {TableSource::kBuilt, "built"}}};
};

}  // namespace hogel
