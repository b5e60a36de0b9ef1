add_library(hogel_jobs STATIC
  checks.cpp
  job.cpp
  job_toml.cpp
  lightfield_keeper.cpp
  merge.cpp
  method_planner.cpp
  output_folder.cpp
  plan.cpp
  plan_report.cpp
  run_stats.cpp
  runner.cpp
  scene_setup.cpp
  sessions.cpp
  shards.cpp
  table_cache.cpp
  verify.cpp)
target_link_libraries(hogel_jobs
  PUBLIC hogel_common hogel_printers hogel_pipeline hogel_formats
  PRIVATE hogel_warnings hogel_toml hogel_textures)

# The MPI runner: its own library, so that MPI's headers and libraries stay out of everything else.
if(HOGEL_HAVE_MPI)
  add_library(hogel_mpi STATIC mpi_cluster.cpp)
  target_link_libraries(hogel_mpi PUBLIC hogel_jobs PRIVATE hogel_warnings MPI::MPI_C nlohmann_json::nlohmann_json)
  # The C API only: mpi.h would otherwise pull in the deprecated C++ bindings.
  target_compile_definitions(hogel_mpi PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
endif()
