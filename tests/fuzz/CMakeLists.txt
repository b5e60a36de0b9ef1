# Fuzz harnesses (fuzz.h): one executable per reader. With -DHOGEL_LIBFUZZER=ON and clang they are
# libFuzzer targets; otherwise they link driver.cpp, a deterministic mutation driver, and ctest
# runs each over its seed corpus (corpus/NAME) for HOGEL_FUZZ_RUNS mutated inputs.
option(HOGEL_LIBFUZZER "Build the fuzz harnesses as libFuzzer targets (clang)" OFF)
set(HOGEL_FUZZ_RUNS 2000 CACHE STRING "Mutated inputs per harness in the fuzz/ tests")

function(hogel_add_fuzzer name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  set(target fuzz_${name})
  if(HOGEL_LIBFUZZER)
    add_executable(${target} fuzz_${name}.cpp)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${target} fuzz_${name}.cpp driver.cpp)
    add_test(NAME fuzz/${name}
             COMMAND ${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} --runs ${HOGEL_FUZZ_RUNS})
    # An allocation larger than any input justifies is a finding (under AddressSanitizer).
    set_tests_properties(fuzz/${name} PROPERTIES TIMEOUT 1200
      ENVIRONMENT "ASAN_OPTIONS=max_allocation_size_mb=256:allocator_may_return_null=0:detect_leaks=1")
  endif()
  target_link_libraries(${target} PRIVATE ${F_LIBS} hogel_warnings)
endfunction()

hogel_add_fuzzer(job LIBS hogel_jobs)
hogel_add_fuzzer(profile LIBS hogel_printers)
hogel_add_fuzzer(manifest LIBS hogel_formats hogel_preview)
hogel_add_fuzzer(lightfield LIBS hogel_formats)
hogel_add_fuzzer(hogel_file LIBS hogel_preview)
hogel_add_fuzzer(table LIBS hogel_jobs)
