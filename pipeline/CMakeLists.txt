add_library(hogel_pipeline STATIC
  adaptive_dpp.cpp
  auto_resolution.cpp
  direction_set.cpp
  dpp_table.cpp
  methods.cpp
  ortho.cpp
  ray_scene.cpp
  render.cpp
  resample.cpp
  viewer_model.cpp
  window_tracer.cpp)
# Lets the compiler turn shading's branch-free lane loops into vector code (it may evaluate both
# sides of a select). Values are unchanged: IEEE results do not depend on it, only whether
# floating-point exception flags could be raised where the source does not raise them.
set_source_files_properties(ray_scene.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
target_link_libraries(hogel_pipeline
  PUBLIC hogel_common hogel_printers hogel_scene glm::glm
  PRIVATE hogel_warnings embree)
