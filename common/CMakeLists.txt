add_library(hogel_common STATIC
  config.cpp
  error.cpp
  file_io.cpp
  hash.cpp
  parallel.cpp
  process.cpp
  progress.cpp
  stats.cpp
  text.cpp)
target_link_libraries(hogel_common
  PUBLIC hogel_includes
  PRIVATE hogel_warnings tomlplusplus::tomlplusplus TBB::tbb xxhash_lib)
