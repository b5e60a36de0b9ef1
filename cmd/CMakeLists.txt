add_executable(hogel hogel.cpp cli.cpp job_commands.cpp plan_command.cpp preview_commands.cpp
                     report_commands.cpp formats_command.cpp)
target_link_libraries(hogel PRIVATE hogel_jobs hogel_preview hogel_reports hogel_textures hogel_warnings CLI11::CLI11)
if(HOGEL_HAVE_MPI)
  target_link_libraries(hogel PRIVATE hogel_mpi)
  target_compile_definitions(hogel PRIVATE HOGEL_HAVE_MPI=1)
endif()
