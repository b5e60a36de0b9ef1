cmake_minimum_required(VERSION 3.25)
project(hogel VERSION 0.2.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

option(HOGEL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(HOGEL_BUILD_BENCH "Build the Google Benchmark programs" ON)

# ---- every third-party dependency, in one place --------------------------------------------
find_package(embree 3.13 REQUIRED)
find_package(OpenImageIO REQUIRED)
# Debian's OIIO target names /usr/include/opencv4 even without OpenCV installed (measured on Debian 12).
get_target_property(_oiio_inc OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
list(FILTER _oiio_inc EXCLUDE REGEX "opencv")
set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_oiio_inc}")
find_package(OpenEXR 3 REQUIRED)
find_package(TIFF REQUIRED)
find_package(PNG REQUIRED)
find_package(TBB REQUIRED)
find_package(glm REQUIRED)
find_package(assimp REQUIRED)
find_package(meshoptimizer 0.18 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
# toml++ as a header-only library, with <charconv> floats: Debian's compiled library prints doubles
# with 17 significant digits (0.1 -> 0.10000000000000001); the header-only build, told that GCC's
# std::to_chars exists, prints the shortest text that reads back to the same double.
add_library(hogel_toml INTERFACE)
target_include_directories(hogel_toml INTERFACE
  $<TARGET_PROPERTY:tomlplusplus::tomlplusplus,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_definitions(hogel_toml INTERFACE TOML_HEADER_ONLY=1 TOML_FLOAT_CHARCONV=1)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
# Optional: the MPI runner (`mpirun -np K hogel run JOB`, jobs/mpi_cluster.cpp), built when MPI is
# found (Debian: libopenmpi-dev; scripts/deps.sh installs it, so the tested build has it).
option(HOGEL_WITH_MPI "Build the MPI runner when MPI is found" ON)
if(HOGEL_WITH_MPI)
  find_package(MPI COMPONENTS C)
endif()
set(HOGEL_HAVE_MPI ${MPI_C_FOUND})
find_library(XXHASH_LIBRARY NAMES xxhash REQUIRED)
find_path(XXHASH_INCLUDE_DIR NAMES xxhash.h REQUIRED)
add_library(xxhash_lib INTERFACE)
target_link_libraries(xxhash_lib INTERFACE ${XXHASH_LIBRARY})
target_include_directories(xxhash_lib INTERFACE ${XXHASH_INCLUDE_DIR})
if(HOGEL_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(HOGEL_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

# ---- warnings, in one interface target -----------------------------------------------------
add_library(hogel_warnings INTERFACE)
target_compile_options(hogel_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wno-missing-field-initializers)
# GCC 12's -Wrestrict misfires inside libstdc++'s std::string (GCC bug 105651).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(hogel_warnings INTERFACE -Wno-restrict)
endif()

# Every module's headers are included as "module/file.h" from the top of the tree.
add_library(hogel_includes INTERFACE)
target_include_directories(hogel_includes INTERFACE ${PROJECT_SOURCE_DIR})
# Math functions need not set errno (nothing here reads it after a math call): sqrt becomes one
# instruction that the packet loops vectorise, instead of a call on the slow path. Results are
# unchanged (sqrt is correctly rounded either way); this is not -ffast-math.
target_compile_options(hogel_includes INTERFACE -fno-math-errno)
# JSON_DISABLE_ENUM_SERIALIZATION: an enum written to JSON must be written by name (NameOf);
# nlohmann would otherwise write its number without a word.
target_compile_definitions(hogel_includes INTERFACE JSON_DISABLE_ENUM_SERIALIZATION=1
                                                    HOGEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                    HOGEL_BUILD_DIR="${PROJECT_BINARY_DIR}"
                                                    HOGEL_VERSION="${PROJECT_VERSION}")

include(GNUInstallDirs)
add_subdirectory(common)
add_subdirectory(printers)
add_subdirectory(scene)
add_subdirectory(pipeline)
add_subdirectory(formats)
add_subdirectory(jobs)
add_subdirectory(preview)
add_subdirectory(reports)
add_subdirectory(cmd)
if(HOGEL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HOGEL_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# ---- installation: the tool, its mesh reader, its printer profiles, its README ---------------
install(TARGETS hogel RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS hogel-mesh-reader RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/hogel)
install(DIRECTORY printers/ DESTINATION ${CMAKE_INSTALL_DATADIR}/hogel/printers
        FILES_MATCHING PATTERN "*.toml")
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
