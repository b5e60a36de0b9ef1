// Mesh utilities for making test and benchmark meshes: an icosphere, midpoint subdivision and a
// binary PLY writer that Assimp reads back (positions, normals, UVs).
#pragma once

#include <string>

#include "scene/scene.h"

namespace hogel {

// An icosphere: the icosahedron subdivided `levels` times (20·4^levels triangles), every vertex
// on the sphere, normals radial.
Mesh Icosphere(glm::vec3 center, float radius, int levels);

// Each triangle into four through its edge midpoints (shared between neighbours, so a closed
// mesh stays closed); normals (renormalised) and UVs interpolated. The surface is unchanged.
Mesh Subdivided(const Mesh& mesh);

// Writes `mesh` as binary little-endian PLY (float x y z [nx ny nz] [u v]; int vertex indices).
// Throws RuntimeError when the file cannot be written.
void WritePly(const Mesh& mesh, const std::string& path);

}  // namespace hogel
