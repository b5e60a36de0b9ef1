# Hogel files, manifests and stats (lean: libtiff, libpng, OpenEXR, nlohmann-json).
add_library(hogel_formats STATIC
  encode.cpp
  hogel_writer.cpp
  image_files.cpp
  lightfield.cpp
  manifest_header.cpp
  manifest.cpp
  output_dir.cpp
  output_layout.cpp
  pyramid.cpp
  stats_file.cpp)
target_link_libraries(hogel_formats
  PUBLIC hogel_common hogel_printers nlohmann_json::nlohmann_json
  PRIVATE hogel_warnings TIFF::TIFF PNG::PNG OpenEXR::OpenEXR Imath::Imath)

# Texture decoding needs OpenImageIO, which is heavy to load (about 0.5 s per process): its own target,
# linked only by the programs that import textured meshes.
add_library(hogel_textures STATIC texture.cpp)
target_link_libraries(hogel_textures
  PUBLIC hogel_common
  PRIVATE hogel_warnings hogel_formats OpenImageIO::OpenImageIO)
