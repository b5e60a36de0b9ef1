# The preview tool: reads what a print job wrote, synthesises views, compares them with the scene.
add_library(hogel_preview STATIC
  hologram.cpp
  outputs.cpp
  preview_command.cpp
  views.cpp)
target_link_libraries(hogel_preview
  PUBLIC hogel_jobs hogel_formats hogel_pipeline
  PRIVATE hogel_warnings OpenImageIO::OpenImageIO)
