// From a job's [scene] and [[lights]] to the scene description the renderer traces.
#pragma once

#include "jobs/job.h"
#include "pipeline/scene.h"

namespace hogel {

// Imports or builds the scene, places it in the hologram frame and adds lights and background.
// Throws InputError for a missing, corrupt, empty or non-finite scene.
SceneDesc BuildScene(const Job& job);
// The job hash (JobHash), with the texture files found by loading the scene.
std::string JobHashWithScene(const Job& job);

}  // namespace hogel
