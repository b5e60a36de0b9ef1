# The scene as plain data and where it comes from: procedural objects, meshes imported with
# Assimp (in a child process), their precheck, simplification and transforms.
add_library(hogel_scene STATIC
  mesh_import.cpp
  mesh_precheck.cpp
  mesh_simplify.cpp
  mesh_tools.cpp
  procedural.cpp
  scene.cpp)
target_link_libraries(hogel_scene
  PUBLIC hogel_common glm::glm
  PRIVATE hogel_warnings assimp::assimp meshoptimizer::meshoptimizer)
