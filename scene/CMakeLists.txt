# The scene as plain data and where it comes from: procedural objects, meshes imported with
# Assimp, their precheck, simplification and transforms.

# Assimp's side of mesh import, and the helper program that runs it in its own process
# (hogel-mesh-reader, in build/libexec/hogel as in PREFIX/libexec/hogel, where ImportMesh looks).
add_library(hogel_mesh_reader STATIC mesh_handover.cpp mesh_reader.cpp)
target_link_libraries(hogel_mesh_reader
  PUBLIC hogel_common glm::glm
  PRIVATE hogel_warnings assimp::assimp)
add_executable(hogel-mesh-reader mesh_reader_main.cpp)
target_link_libraries(hogel-mesh-reader PRIVATE hogel_mesh_reader hogel_warnings)
set_target_properties(hogel-mesh-reader PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBEXECDIR}/hogel)

add_library(hogel_scene STATIC
  mesh_import.cpp
  mesh_precheck.cpp
  mesh_simplify.cpp
  mesh_tools.cpp
  procedural.cpp
  scene.cpp)
target_link_libraries(hogel_scene
  PUBLIC hogel_common hogel_mesh_reader glm::glm
  PRIVATE hogel_warnings meshoptimizer::meshoptimizer)
target_compile_definitions(hogel_scene PRIVATE HOGEL_LIBEXEC_DIR="${CMAKE_INSTALL_LIBEXECDIR}")
# Whatever links the scene imports meshes, so the reader is built with it.
add_dependencies(hogel_scene hogel-mesh-reader)
