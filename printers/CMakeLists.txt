add_library(hogel_printers STATIC
  file_pattern.cpp
  geometry.cpp
  profile.cpp)
target_link_libraries(hogel_printers
  PUBLIC hogel_common glm::glm
  PRIVATE hogel_warnings hogel_toml)
