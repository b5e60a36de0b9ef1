// formats: the mesh, texture and hogel file formats hogel reads and writes.
#include <cstdio>
#include <memory>

#include "cmd/cli.h"
#include "formats/texture.h"
#include "scene/mesh_import.h"

namespace hogel::cmd {

Command AddFormatsCommand(CLI::App& app) {
  auto mesh_only = std::make_shared<bool>(false);
  CLI::App* f = app.add_subcommand(
      "formats", "The mesh, texture and hogel file formats hogel reads and writes");
  f->add_flag("--mesh-extensions", *mesh_only, "only the mesh file extensions, one per line");
  f->footer(Footer("  hogel formats\n  hogel formats --mesh-extensions | grep -x obj\n"));
  return {f, [mesh_only] {
            const std::vector<std::string> meshes = MeshExtensions();
            if (*mesh_only) {
              for (const std::string& e : meshes) std::printf("%s\n", e.c_str());
              return 0;
            }
            std::string list;
            for (const std::string& e : meshes) list += (list.empty() ? "" : " ") + e;
            std::printf("meshes (Assimp %s):\n  %s\n", AssimpVersion().c_str(), list.c_str());
            std::printf("textures (OpenImageIO):\n  %s\n", TextureFormats().c_str());
            std::printf(
                "hogel files: tiff (none, lzw, deflate; 8/16-bit; per hogel or one multi-page "
                "file per row), png (deflate; 8/16-bit), exr (none, zip; half float)\n");
            return 0;
          }};
}

}  // namespace hogel::cmd
