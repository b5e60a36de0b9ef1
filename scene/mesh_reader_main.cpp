// hogel-mesh-reader MESH PARENT_PID: reads MESH with Assimp and writes what it found to stdout
// for the hogel process PARENT_PID (the handover of scene/mesh_handover.h, tagged as
// common/process.h's RunHelper reads it). Not a user command: hogel starts it for each mesh it
// imports, so that an Assimp reader that crashes on a corrupt file takes only this process down.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "common/process.h"
#include "scene/mesh_reader.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: hogel-mesh-reader MESH PARENT_PID (started by hogel itself)\n");
    return 2;
  }
  // Goes when hogel does (a run stopped at once leaves no reader behind).
  if (!hogel::DieWithParent(std::strtol(argv[2], nullptr, 10))) return 1;
  char tag = 'R';
  std::string answer;
  try {
    answer = hogel::ReadMeshForHandover(argv[1]);
  } catch (const std::exception& e) {
    tag = 'E';
    answer = e.what();
  }
  hogel::WriteHelperAnswer(tag, answer);
  return 0;
}
