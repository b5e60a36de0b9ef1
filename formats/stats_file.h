// stats.json: what a run cost. Versioned; reports read it back, so every field is documented here
// with its unit, and a 2PP run and a direct run of the same job compare field by field.
//
// The fields are one table (HOGEL_RUN_STATS): each row declares a member of RunStats — its type,
// its name, which is also its JSON key, and its default — and how the stats of several runs of
// one job combine (the shards of a merge, the ranks of an MPI run):
//   kSum    counts, bytes and thread times: the runs' sum (64-bit, an overflow is an error)
//   kMax    wall times, peak memory, the largest tile: the runs ran side by side
//   kMinSet the smallest value a run set (0 = the run set none)
//   kFirst  what every run of the job shares (the job, its method, its tables, its scene)
//   kUnion  lists of lines (warnings): each line once, in the order first seen
// JSON reading, writing and merging are derived from the table, so adding a counter is one row
// here (and the code that counts it).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/run_kinds.h"
#include "formats/output_layout.h"

namespace hogel {

inline constexpr int kStatsVersion = 10;

// X(type, name, default, combine); units and meanings in the comments.
#define HOGEL_RUN_STATS(X)                                                                        \
  X(std::string, job_hash, , kFirst)                                                              \
  X(MethodKind, method, MethodKind::kTwoPlane, kFirst)                                            \
  X(std::string, printer, , kFirst) /* the profile's name */                                      \
  X(int, grid_nx, 0, kFirst)        /* the hologram's hogel grid */                               \
  X(int, grid_ny, 0, kFirst)                                                                      \
  X(int64_t, hogels, 0, kSum)         /* hogels rendered by this run */                           \
  X(int64_t, hogels_resumed, 0, kSum) /* skipped: complete files were found (--resume) */         \
  X(int, window_w, 0, kFirst)         /* traced window per hogel (direct: the printer's) */       \
  X(int, window_h, 0, kFirst)                                                                     \
  X(int, supersample, 1, kFirst)           /* directions per pixel axis */                        \
  X(int64_t, samples_per_hogel, 0, kFirst) /* lines per hogel before culling */                   \
  X(int64_t, samples_traced, 0, kSum)      /* lines handed to Embree, all hogels */               \
  X(int64_t, lines_culled, 0, kSum)        /* lines that missed the scene bounds: background */   \
  X(int64_t, lines_hit, 0, kSum)           /* of the traced, lines that met a surface */          \
  X(int64_t, printer_pixels, 0, kSum)      /* printer pixels written */                           \
  X(int64_t, files, 0, kSum)               /* printer files written */                            \
  X(int64_t, bytes_uncompressed, 0, kSum)  /* their encoded pixel bytes before compression */     \
  X(int64_t, bytes_on_disk, 0, kSum)       /* their bytes */                                      \
  X(int64_t, table_bytes, 0, kFirst)       /* precomputed resampling tables */                    \
  X(double, table_build_s, 0, kSum) /* to build them, or to read them from the cache (dpp) */     \
  X(TableSource, table_source, TableSource::kNone, kMax) /* built, read from cache/, or none */   \
  X(int, dpp_frequency, -1, kFirst) /* dpp: geodesic frequency n, 20 n^2 triangles; else -1 */    \
  X(int, dpp_level, -1, kFirst)     /* dpp: log2(n), the seed's level, for powers of two */       \
  X(int64_t, directions, 0, kFirst) /* dpp: D, selected isotropic samples per hogel */            \
  X(int64_t, directions_inside_window, 0, kFirst) /* dpp: of those, inside the printer window */  \
  X(int64_t, directions_margin, 0, kFirst)        /* dpp: outside it (kernel support or cone) */  \
  X(double, cone_half_angle_deg, 0, kFirst)       /* dpp cone selections */                       \
  X(int64_t, lightfield_bytes, 0, kSum)           /* dpp keep_lightfield: sample files' bytes */  \
  /* Adaptive DPP (method.adaptive): samples traced per hogel, fewest and most (directions,       \
     before supersampling and culling); leaves kept, all hogels; samples traced at each level     \
     (index = level), all hogels, whose sum over hogels is the mean. 0 / empty when uniform. */   \
  X(int64_t, adaptive_samples_min, 0, kMinSet)                                                    \
  X(int64_t, adaptive_samples_max, 0, kMax)                                                       \
  X(int64_t, adaptive_leaves, 0, kSum)                                                            \
  X(std::vector<int64_t>, adaptive_samples_by_level, , kSum)                                      \
  X(int64_t, depth_files, 0, kSum)     /* output.depth: depth files written */                    \
  X(int64_t, depth_bytes, 0, kSum)     /* their bytes */                                          \
  X(int64_t, pyramid_files, 0, kSum)   /* output.preview_pyramid: reduced images written */       \
  X(int64_t, pyramid_bytes, 0, kSum)   /* their bytes */                                          \
  X(double, pyramid_thread_s, 0, kSum) /* reducing, encoding, writing them (in encode_write) */   \
  X(int64_t, edge_pixels, 0, kSum)     /* depth filter/kernel: printer pixels traced at edges */  \
  X(Planes, planes, Planes::kPerHogel, kFirst)                                                    \
  X(int64_t, ortho_lattice_samples, 0, kSum)        /* orthogonal: orthographic samples set up */ \
  X(int64_t, ortho_per_hogel_samples, 0, kSum)      /* orthogonal: what per-hogel planes would */ \
  X(double, positional_saving_predicted, 0, kFirst) /* Table 6.2: 1 - mean cos over the window */ \
  X(int64_t, ortho_tiles, 0, kSum)                  /* orthogonal: hogel tiles rendered */        \
  X(int, ortho_tile_w, 0, kMax)                     /* orthogonal: tile size, hogels */           \
  X(int, ortho_tile_h, 0, kMax)                                                                   \
  X(int64_t, ortho_tile_buffer_bytes, 0, kMax) /* orthogonal: largest light-field tile buffer */  \
  X(int64_t, triangles, 0, kFirst)                                                                \
  X(int64_t, spheres, 0, kFirst)                                                                  \
  /* Mesh simplification (scene.simplify): the triangles before it, the error bounds given to     \
     the meshes it simplified (smallest, largest; mm), the largest error reached (mm), its time   \
     (part of scene_load_s). All 0 when nothing was simplified. */                                \
  X(int64_t, triangles_before_simplify, 0, kFirst)                                                \
  X(double, simplify_bound_min_mm, 0, kFirst)                                                     \
  X(double, simplify_bound_max_mm, 0, kFirst)                                                     \
  X(double, simplify_error_mm, 0, kFirst)                                                         \
  X(double, simplify_s, 0, kSum)                                                                  \
  /* Seconds. Wall clock for the run's stages; thread time (summed over workers) for the          \
     per-hogel stages, whose wall times overlap. */                                               \
  X(double, scene_load_s, 0, kSum)                                                                \
  X(double, bvh_build_s, 0, kSum)                                                                 \
  X(double, render_wall_s, 0, kMax) /* the render loop: trace + resample + write */               \
  X(double, trace_thread_s, 0, kSum)                                                              \
  X(double, resample_thread_s, 0, kSum)                                                           \
  X(double, encode_write_thread_s, 0, kSum)                                                       \
  X(double, total_wall_s, 0, kMax)                                                                \
  X(int64_t, peak_rss_bytes, 0, kMax)                                                             \
  X(int, threads, 0, kSum)                                                                        \
  X(std::vector<std::string>, warnings, , kUnion) /* what the run let pass */                     \
  /* window / level = "auto" (pipeline/auto_resolution.h): the depth it used (0 otherwise) and    \
     its reasoning, one line each. */                                                             \
  X(double, auto_depth_mm, 0, kFirst)                                                             \
  X(std::vector<std::string>, resolution, , kFirst)                                               \
  /* method.name = "auto" (jobs/method_planner.h): the target (dB over the printer floor), the    \
     choice and its measured cost, the pre-pass's wall time and lines (every process plans), the  \
     hogels it sampled ("col,row why") and its reasoning, a line per candidate. */                \
  X(double, planner_target_db, 0, kFirst)                                                         \
  X(std::string, planner_choice, , kFirst)                                                        \
  X(double, planner_cost_db, 0, kFirst)                                                           \
  X(double, planner_prepass_s, 0, kSum)                                                           \
  X(int64_t, planner_prepass_lines, 0, kSum)                                                      \
  X(std::vector<std::string>, planner_sample, , kFirst)                                           \
  X(std::vector<std::string>, planner, , kFirst)

struct RunStats {
#define HOGEL_STATS_MEMBER(type, name, init, combine) type name{init};
  HOGEL_RUN_STATS(HOGEL_STATS_MEMBER)
#undef HOGEL_STATS_MEMBER

  // Derived, written beside the fields: 1 - lattice / per-hogel samples (orthogonal planes, 0
  // otherwise), and uncompressed / on-disk bytes (0 without files).
  double PositionalSaving() const;
  double CompressionRatio() const;
};

nlohmann::json StatsToJson(const RunStats& s);
// Throws RuntimeError naming `path` for a missing field, a wrong type or another version.
RunStats StatsFromJson(const nlohmann::json& j, const std::string& path);
// stats.json text (StatsFromJson of it; RuntimeError naming `where` when it is not JSON).
RunStats StatsFromText(const std::string& text, const std::string& where);
void WriteStats(const std::string& path, const RunStats& s);
RunStats ReadStats(const std::string& path);

// The stats of runs of one job (at least one) as one, each field by its rule. Throws RuntimeError
// naming the field when a sum does not fit its type.
RunStats MergeRunStats(const std::vector<RunStats>& runs);

}  // namespace hogel
