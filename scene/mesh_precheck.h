// Sanity checks of mesh files before Assimp sees them. Some of Assimp's readers trust the counts a
// header declares: a 309-byte OFF file that declares billions of vertices makes it reserve
// gigabytes, and a PLY header without `end_header` makes its reader loop forever. For the formats
// whose headers state counts (PLY, OFF) the counts are checked against the bytes the file holds;
// for every format the file must be a regular file of bounded size.
#pragma once

#include <cstdint>
#include <string>

namespace hogel {

// The largest mesh file hogel reads, in bytes.
inline constexpr int64_t kMaxMeshFileBytes = int64_t(8) << 30;

// Throws InputError naming the file when it is not a regular file, is too large, or (PLY, OFF)
// declares more than it can hold, has no end to its header, or has no faces at all.
void PrecheckMeshFile(const std::string& path);

}  // namespace hogel
