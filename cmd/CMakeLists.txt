add_executable(hogel hogel.cpp commands.cpp)
target_link_libraries(hogel PRIVATE hogel_jobs hogel_preview hogel_reports hogel_textures hogel_warnings CLI11::CLI11)
