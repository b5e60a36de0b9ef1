// stats.json: what a run cost. Versioned; reports read it back, so every field is documented here
// with its unit, and a 2PP run and a direct run of the same job compare field by field.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace hogel {

inline constexpr int kStatsVersion = 8;
inline constexpr const char* kStatsName = "stats.json";

struct RunStats {
  std::string job_hash;
  std::string method;                 // "direct", "2pp"
  std::string printer;                // profile name
  int grid_nx = 0, grid_ny = 0;       // the hologram's hogel grid
  int64_t hogels = 0;                 // hogels rendered by this run
  int64_t hogels_resumed = 0;         // hogels skipped because complete files were found (--resume)
  int window_w = 0, window_h = 0;     // traced window per hogel (direct: the printer's)
  int supersample = 1;                // directions per pixel axis
  int64_t samples_per_hogel = 0;      // lines per hogel before culling
  int64_t samples_traced = 0;         // lines handed to Embree, all hogels
  int64_t lines_culled = 0;           // lines that missed the scene bounds: background, not traced
  int64_t printer_pixels = 0;         // printer pixels written
  int64_t files = 0;                  // files written
  int64_t bytes_uncompressed = 0;     // encoded pixel bytes before compression
  int64_t bytes_on_disk = 0;          // bytes of the files written
  int64_t table_bytes = 0;            // precomputed resampling tables
  double table_build_s = 0;           // seconds to build them, or to read them from the cache (dpp)
  std::string table_source = "none";  // "built" by this run, read from the output folder's
                                      // "cache", or "none" (direct)
  int dpp_frequency = -1;  // dpp: geodesic frequency n, D_all = 20 n^2 (-1 for other methods)
  int dpp_level = -1;      // dpp: log2(n), the seed's level, where n is a power of two; else -1
  int64_t directions = 0;  // dpp: D, selected isotropic samples per hogel
  int64_t directions_inside_window = 0;  // dpp: of those, inside the printer window
  int64_t directions_margin = 0;         // dpp: outside it (kernel support or cone)
  double cone_half_angle_deg = 0;        // dpp cone selections
  int64_t lightfield_bytes = 0;          // dpp keep_lightfield: bytes of sample files
  // Adaptive DPP (method.adaptive): samples traced per hogel, fewest and most (directions, before
  // supersampling and culling); the leaves kept, all hogels; samples traced at each hierarchy level
  // (index = level), all hogels. Their mean per hogel is the sum over levels / hogels. All 0 /
  // empty for uniform sampling.
  int64_t adaptive_samples_min = 0, adaptive_samples_max = 0;
  int64_t adaptive_leaves = 0;
  std::vector<int64_t> adaptive_samples_by_level;
  int64_t depth_files = 0;              // output.depth: depth files written
  int64_t depth_bytes = 0;              // output.depth: their bytes
  int64_t pyramid_files = 0;            // output.preview_pyramid: reduced images written
  int64_t pyramid_bytes = 0;            // their bytes
  double pyramid_thread_s = 0;          // reducing, encoding and writing them (part of
                                        // encode_write_thread_s)
  int64_t edge_pixels = 0;              // depth filter/kernel: printer pixels traced at edges
  std::string planes = "per_hogel";     // "per_hogel" or "orthogonal"
  int64_t ortho_lattice_samples = 0;    // orthogonal: orthographic samples set up (traced+culled)
  int64_t ortho_per_hogel_samples = 0;  // orthogonal: what per-hogel planes would set up
  double positional_saving = 0;         // orthogonal: 1 - lattice / per-hogel samples, measured
  double positional_saving_predicted = 0;  // Table 6.2: 1 - mean cos over the printer window
  int64_t ortho_tiles = 0;                 // orthogonal: hogel tiles rendered
  int ortho_tile_w = 0, ortho_tile_h = 0;  // orthogonal: tile size, hogels
  int64_t ortho_tile_buffer_bytes = 0;     // orthogonal: largest light-field tile buffer
  int64_t triangles = 0, spheres = 0;
  // Mesh simplification (scene.simplify): the triangles before it, the error bounds given to the
  // meshes it simplified (smallest and largest, mm), the largest error it reached (mm), its time
  // (part of scene_load_s). All 0 when nothing was simplified.
  int64_t triangles_before_simplify = 0;
  double simplify_bound_min_mm = 0, simplify_bound_max_mm = 0, simplify_error_mm = 0;
  double simplify_s = 0;
  // Seconds. Wall clock for the run's stages; thread time (summed over workers) for the per-hogel
  // stages, whose wall times overlap.
  double scene_load_s = 0;
  double bvh_build_s = 0;
  double render_wall_s = 0;  // wall time of the render loop (trace + resample + write)
  double trace_thread_s = 0;
  double resample_thread_s = 0;
  double encode_write_thread_s = 0;
  double total_wall_s = 0;
  int64_t peak_rss_bytes = 0;
  int threads = 0;
  std::vector<std::string> warnings;  // what the run let pass, e.g. a texture it could not use
  // window / level = "auto" (pipeline/auto_resolution.h): the depth it used (0 otherwise) and its
  // reasoning, one line each.
  double auto_depth_mm = 0;
  std::vector<std::string> resolution;
};

nlohmann::json StatsToJson(const RunStats& s);
// Throws RuntimeError naming `path` for a missing field, a wrong type or another version.
RunStats StatsFromJson(const nlohmann::json& j, const std::string& path);
void WriteStats(const std::string& path, const RunStats& s);
RunStats ReadStats(const std::string& path);

}  // namespace hogel
