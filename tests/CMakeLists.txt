# One gtest binary per area, each registered once with ctest as "module/name". A binary runs all its
# cases in one process: loading OpenImageIO costs ~0.5 s per process.
function(hogel_add_test module name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  set(target test_${module}_${name})
  add_executable(${target} ${T_SOURCES} test_util.cpp)
  target_link_libraries(${target} PRIVATE ${T_LIBS} hogel_warnings GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE
    HOGEL_BIN="$<TARGET_FILE:hogel>"
    HOGEL_TEST_MODELS="/usr/share/assimp/models")
  add_test(NAME ${module}/${name} COMMAND ${target})
  set_tests_properties(${module}/${name} PROPERTIES TIMEOUT 600)
endfunction()

hogel_add_test(common config SOURCES config_test.cpp LIBS hogel_common)
hogel_add_test(printers profile SOURCES printer_test.cpp LIBS hogel_printers)
hogel_add_test(jobs job_file SOURCES job_test.cpp LIBS hogel_jobs)
hogel_add_test(pipeline geometry SOURCES geometry_test.cpp LIBS hogel_pipeline)
hogel_add_test(pipeline dpp SOURCES dpp_test.cpp LIBS hogel_pipeline)
hogel_add_test(pipeline ortho SOURCES ortho_test.cpp LIBS hogel_pipeline)
hogel_add_test(pipeline depth_filter SOURCES depth_filter_test.cpp LIBS hogel_pipeline)
hogel_add_test(pipeline adaptive SOURCES adaptive_test.cpp LIBS hogel_pipeline)
hogel_add_test(pipeline simplify SOURCES simplify_test.cpp LIBS hogel_jobs)
hogel_add_test(pipeline resample SOURCES resample_test.cpp LIBS hogel_pipeline OpenImageIO::OpenImageIO)
hogel_add_test(formats files SOURCES formats_test.cpp LIBS hogel_formats OpenImageIO::OpenImageIO)
hogel_add_test(jobs end_to_end SOURCES end_to_end_test.cpp LIBS hogel_jobs OpenImageIO::OpenImageIO)
hogel_add_test(jobs depth SOURCES depth_test.cpp LIBS hogel_jobs)
hogel_add_test(jobs planner SOURCES planner_test.cpp LIBS hogel_jobs)
hogel_add_test(jobs depth_files SOURCES depth_files_test.cpp LIBS hogel_jobs OpenImageIO::OpenImageIO)
add_dependencies(test_jobs_end_to_end hogel)
hogel_add_test(jobs output_safety SOURCES output_safety_test.cpp LIBS hogel_jobs)
add_dependencies(test_jobs_output_safety hogel)
hogel_add_test(jobs shards SOURCES shards_test.cpp LIBS hogel_jobs)
add_dependencies(test_jobs_shards hogel)
hogel_add_test(jobs folder_rules SOURCES folder_rules_test.cpp LIBS hogel_jobs)
add_dependencies(test_jobs_folder_rules hogel)
hogel_add_test(jobs inputs SOURCES input_safety_test.cpp LIBS hogel_jobs hogel_textures)
add_dependencies(test_jobs_inputs hogel)
hogel_add_test(cmd cli SOURCES cli_test.cpp LIBS hogel_formats)
add_dependencies(test_cmd_cli hogel)
hogel_add_test(reports pages SOURCES report_test.cpp LIBS hogel_reports)
hogel_add_test(preview views SOURCES preview_test.cpp LIBS hogel_preview OpenImageIO::OpenImageIO)
# Sub-hogel views and the printer floor's convergence trace millions of lines: under ASan on 2
# loaded cores the binary took more than 600 s (about 30 s in a release build).
set_tests_properties(preview/views PROPERTIES TIMEOUT 1500)

# Every mesh of Debian's assimp-testmodels through the CLI: renders, or exit 2 with one message.
add_test(NAME meshes/sweep COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mesh_sweep.sh $<TARGET_FILE:hogel>)
set_tests_properties(meshes/sweep PROPERTIES TIMEOUT 900)
add_subdirectory(fuzz)

# The MPI runner, started for real with Open MPI's mpirun on this machine (2 and 3 ranks).
if(HOGEL_HAVE_MPI)
  add_test(NAME jobs/mpi COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi_test.sh $<TARGET_FILE:hogel>)
  set_tests_properties(jobs/mpi PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
endif()

# The Slurm scripts against a private single-node Slurm (munged, slurmctld, slurmd started by
# tests/slurm/local_slurm.sh; skipped where they cannot start).
if(HOGEL_HAVE_MPI)
  set(HOGEL_SLURM_MPI with-mpi)
endif()
add_test(NAME scripts/slurm COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh $<TARGET_FILE:hogel> ${HOGEL_SLURM_MPI})
set_tests_properties(scripts/slurm PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)

# Golden outputs: the checksums of a small job per method, pinned (tests/golden/check.sh --bless).
add_test(NAME golden/outputs COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/golden/check.sh $<TARGET_FILE:hogel>)
set_tests_properties(golden/outputs PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
# Installation into a temporary prefix, run from elsewhere.
add_test(NAME install/prefix COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(install/prefix PROPERTIES TIMEOUT 600)
# The include graph: no cycle between modules, each folder above the ones it includes.
add_test(NAME structure/layering COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/layering.py ${PROJECT_SOURCE_DIR})
