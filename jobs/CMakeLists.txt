add_library(hogel_jobs STATIC
  job.cpp
  job_toml.cpp
  lightfield_keeper.cpp
  output_folder.cpp
  plan.cpp
  runner.cpp
  scene_setup.cpp
  shards.cpp
  table_cache.cpp
  verify.cpp)
target_link_libraries(hogel_jobs
  PUBLIC hogel_common hogel_printers hogel_pipeline hogel_formats
  PRIVATE hogel_warnings hogel_toml hogel_textures)
