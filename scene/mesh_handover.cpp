#include "scene/mesh_handover.h"

#include "common/binary.h"

namespace hogel {
namespace {

void PutText(std::string* out, const std::string& s) {
  PutBinary(out, uint64_t(s.size()));
  PutBinaryBytes(out, s.data(), s.size());
}

std::string GetText(BinaryReader& r, const char* what) {
  const uint64_t n = r.Get<uint64_t>(what);
  return std::string(r.GetView(n, what));
}

}  // namespace

std::string EncodeImported(const Imported& in) {
  std::string out;
  PutBinary(&out, uint64_t(in.materials.size()));
  for (const ImportedMaterial& m : in.materials) {
    PutBinary(&out, uint8_t(m.has_color));
    PutBinary(&out, m.color);
    PutText(&out, m.texture);
    PutBinary(&out, uint8_t(m.base_color_texture));
    PutBinary(&out, m.embedded);
    PutText(&out, m.embedded_bytes);
  }
  PutBinary(&out, uint64_t(in.meshes.size()));
  for (const Mesh& mesh : in.meshes) {
    PutText(&out, mesh.name);
    PutBinary(&out, int32_t(mesh.material));
    for (uint64_t n :
         {mesh.positions.size(), mesh.normals.size(), mesh.uvs.size(), mesh.indices.size()}) {
      PutBinary(&out, n);
    }
    PutBinaryArray(&out, mesh.positions);
    PutBinaryArray(&out, mesh.normals);
    PutBinaryArray(&out, mesh.uvs);
    PutBinaryArray(&out, mesh.indices);
  }
  return out;
}

Imported DecodeImported(std::string_view bytes, const std::string& path) {
  BinaryReader r(path, bytes);
  Imported in;
  const uint64_t materials = r.Get<uint64_t>("the material count");
  if (materials > r.Left()) r.Fail("the importer handed back a corrupt scene");
  for (uint64_t i = 0; i < materials; ++i) {
    ImportedMaterial m;
    m.has_color = r.Get<uint8_t>("a material") != 0;
    m.color = r.Get<glm::vec3>("a material's colour");
    m.texture = GetText(r, "a texture reference");
    m.base_color_texture = r.Get<uint8_t>("a material") != 0;
    m.embedded = r.Get<ImportedMaterial::Embedded>("a material");
    m.embedded_bytes = GetText(r, "an embedded texture");
    in.materials.push_back(std::move(m));
  }
  const uint64_t meshes = r.Get<uint64_t>("the mesh count");
  if (meshes > r.Left()) r.Fail("the importer handed back a corrupt scene");
  for (uint64_t i = 0; i < meshes; ++i) {
    Mesh mesh;
    mesh.name = GetText(r, "a mesh name");
    mesh.material = r.Get<int32_t>("a mesh");
    uint64_t n[4];
    for (uint64_t& k : n) k = r.Get<uint64_t>("a mesh's sizes");
    r.GetArray(n[0], "a mesh's positions", &mesh.positions);
    r.GetArray(n[1], "a mesh's normals", &mesh.normals);
    r.GetArray(n[2], "a mesh's texture coordinates", &mesh.uvs);
    r.GetArray(n[3], "a mesh's triangles", &mesh.indices);
    for (uint32_t v : mesh.indices) {
      if (v >= mesh.positions.size())
        r.Fail("a triangle of mesh '" + mesh.name + "' names a missing vertex");
    }
    in.meshes.push_back(std::move(mesh));
  }
  return in;
}

}  // namespace hogel
