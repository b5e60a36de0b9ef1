# Reports: tables and gnuplot charts from the pipeline's geometry, stats files and outputs.
add_library(hogel_reports STATIC
  charts.cpp
  compare.cpp
  compare_pages.cpp
  compare_rows.cpp
  sample_counts.cpp
  stability.cpp)
target_link_libraries(hogel_reports
  PUBLIC hogel_jobs hogel_pipeline hogel_formats hogel_preview
  PRIVATE hogel_warnings)
