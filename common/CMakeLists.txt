add_library(hogel_common STATIC
  config.cpp
  error.cpp
  file_io.cpp
  hash.cpp
  parallel.cpp
  process.cpp
  progress.cpp
  stats.cpp
  text.cpp
  toml_text.cpp)
target_link_libraries(hogel_common
  PUBLIC hogel_includes
  PRIVATE hogel_warnings hogel_toml nlohmann_json::nlohmann_json TBB::tbb xxhash_lib)
