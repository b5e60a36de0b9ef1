add_library(hogel_pipeline STATIC
  direction_set.cpp
  dpp_table.cpp
  mesh_import.cpp
  mesh_precheck.cpp
  ortho.cpp
  methods.cpp
  procedural.cpp
  ray_scene.cpp
  render.cpp
  resample.cpp
  scene.cpp
  window_tracer.cpp
  auto_resolution.cpp)
target_link_libraries(hogel_pipeline
  PUBLIC hogel_common hogel_printers glm::glm
  PRIVATE hogel_warnings embree assimp::assimp)
