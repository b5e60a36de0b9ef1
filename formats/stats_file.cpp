#include "formats/stats_file.h"

#include <fstream>

#include "common/error.h"
#include "formats/output_dir.h"

namespace hogel {

// One list of (json key, member) pairs drives both directions, so they cannot drift apart.
#define HOGEL_STATS_FIELDS(X)                                                                      \
  X(job_hash)                                                                                      \
  X(method) X(printer) X(grid_nx) X(grid_ny) X(hogels) X(hogels_resumed) X(window_w) X(window_h)   \
      X(supersample) X(samples_per_hogel) X(samples_traced) X(lines_culled) X(printer_pixels) X(   \
          files) X(bytes_uncompressed) X(bytes_on_disk) X(table_bytes) X(table_build_s)            \
          X(table_source) X(dpp_frequency) X(dpp_level) X(directions) X(directions_inside_window)  \
              X(directions_margin) X(cone_half_angle_deg) X(lightfield_bytes)                      \
                  X(adaptive_samples_min) X(adaptive_samples_max) X(adaptive_leaves) X(            \
                      adaptive_samples_by_level) X(depth_files) X(depth_bytes) X(pyramid_files)    \
                      X(pyramid_bytes) X(pyramid_thread_s) X(edge_pixels) X(planes)                \
                          X(ortho_lattice_samples) X(ortho_per_hogel_samples) X(positional_saving) \
                              X(positional_saving_predicted) X(ortho_tiles) X(ortho_tile_w)        \
                                  X(ortho_tile_h) X(ortho_tile_buffer_bytes) X(triangles)          \
                                      X(spheres) X(triangles_before_simplify)                      \
                                          X(simplify_bound_min_mm) X(simplify_bound_max_mm)        \
                                              X(simplify_error_mm) X(simplify_s) X(scene_load_s)   \
                                                  X(bvh_build_s) X(render_wall_s)                  \
                                                      X(trace_thread_s) X(resample_thread_s)       \
                                                          X(encode_write_thread_s) X(total_wall_s) \
                                                              X(peak_rss_bytes) X(threads)         \
                                                                  X(warnings) X(auto_depth_mm)     \
                                                                      X(resolution)

nlohmann::json StatsToJson(const RunStats& s) {
  nlohmann::json j;
  j["stats_version"] = kStatsVersion;
#define HOGEL_TO_JSON(name) j[#name] = s.name;
  HOGEL_STATS_FIELDS(HOGEL_TO_JSON)
#undef HOGEL_TO_JSON
  j["compression_ratio"] =
      s.bytes_on_disk > 0 ? double(s.bytes_uncompressed) / double(s.bytes_on_disk) : 0.0;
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
#define HOGEL_FROM_JSON(name) j.at(#name).get_to(s.name);
    HOGEL_STATS_FIELDS(HOGEL_FROM_JSON)
#undef HOGEL_FROM_JSON
  } catch (const nlohmann::json::exception& e) {
    throw RuntimeError(path + ": bad stats file: " + e.what());
  }
  return s;
}

void WriteStats(const std::string& path, const RunStats& s) {
  WriteFileAtomically(path, StatsToJson(s).dump(1) + "\n");
}

RunStats ReadStats(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw RuntimeError(path + ": cannot open");
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded()) throw RuntimeError(path + ": not valid JSON");
  return StatsFromJson(j, path);
}

}  // namespace hogel
