# Benchmarks: ratios measured in one process (ours vs raw Embree, method A vs B), not tests.
add_executable(hogel_bench_trace trace_vs_embree.cpp)
target_link_libraries(hogel_bench_trace PRIVATE hogel_jobs hogel_textures hogel_warnings embree)
add_executable(hogel_bench_dpp dpp_vs_2pp.cpp)
target_link_libraries(hogel_bench_dpp PRIVATE hogel_jobs hogel_warnings)
add_executable(hogel_bench_ortho ortho_vs_per_hogel.cpp)
target_link_libraries(hogel_bench_ortho PRIVATE hogel_preview hogel_pipeline hogel_formats hogel_textures hogel_warnings)
add_executable(hogel_bench_preview preview_views.cpp)
target_link_libraries(hogel_bench_preview PRIVATE hogel_preview hogel_jobs hogel_warnings)
