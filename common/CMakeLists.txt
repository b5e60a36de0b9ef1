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

# toml++ 3.3's formatter casts log10 of a float below 1 (negative) to size_t when it measures an
# array for line breaking (toml_formatter.inl, toml_formatter_count_inline_columns): undefined
# behaviour that clang's UndefinedBehaviorSanitizer reports on every resolved job. It only decides
# whether an array is wrapped; the check is switched off for the one file that uses the formatter.
set_source_files_properties(toml_text.cpp PROPERTIES COMPILE_OPTIONS "-fno-sanitize=float-cast-overflow")
