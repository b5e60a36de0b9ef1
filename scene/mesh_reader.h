// The Assimp side of mesh import, which runs in the hogel-mesh-reader helper (its own process:
// some of Assimp's readers crash on corrupt files instead of failing). ImportMesh in
// scene/mesh_import.h is what the rest of hogel calls.
#pragma once

#include <string>
#include <vector>

namespace hogel {

// Reads every triangle of `path` with Assimp (points and lines dropped, the node transforms
// applied) and returns them with their materials as handover bytes (scene/mesh_handover.h).
// Throws InputError for a file Assimp refuses, with the reader's own words. Changes process-wide
// state while it reads (stdout and stderr are captured, the address space is limited), so only
// the helper calls it.
std::string ReadMeshForHandover(const std::string& path);

// The file extensions Assimp reads, lower case, without the dot, sorted.
std::vector<std::string> MeshExtensions();
// "5.2.5".
std::string AssimpVersion();

}  // namespace hogel
