# libFuzzer over the scenario parser (core/config) and the machine reader on top of it, built
# with clang (-fsanitize=fuzzer,address,undefined) while GCC builds the rest: a custom command,
# since one CMake build has one C++ compiler. Needs Debian's clang and libclang-rt-14-dev
# (scripts/install-deps.sh). Not in the default build or suite:
#   ctest --test-dir build -L fuzz            (builds the target, then fuzzes for SORTSIM_FUZZ_SECONDS)
set(SORTSIM_FUZZ_SECONDS 60 CACHE STRING "How long the fuzz test runs, in seconds")
find_program(SORTSIM_CLANGXX NAMES clang++ clang++-14 clang++-15 clang++-16)
if(NOT SORTSIM_CLANGXX)
  message(STATUS "fuzz: clang++ not found; the fuzz test is not available (scripts/install-deps.sh)")
  return()
endif()
# Probe for the libFuzzer runtime (libclang-rt-*-dev) so a missing package is a message here,
# not a failed build later.
set(probe_dir ${CMAKE_CURRENT_BINARY_DIR}/probe)
file(MAKE_DIRECTORY ${probe_dir})
file(WRITE ${probe_dir}/probe.cpp
     "#include <cstddef>\n#include <cstdint>\nextern \"C\" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }\n")
execute_process(COMMAND ${SORTSIM_CLANGXX} -fsanitize=fuzzer,address,undefined ${probe_dir}/probe.cpp -o ${probe_dir}/probe
                RESULT_VARIABLE probe_rc OUTPUT_QUIET ERROR_VARIABLE probe_err)
if(NOT probe_rc EQUAL 0)
  message(STATUS "fuzz: ${SORTSIM_CLANGXX} cannot link -fsanitize=fuzzer (libclang-rt-14-dev missing?); fuzz test not available")
  return()
endif()

get_target_property(fuzz_eigen_inc Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
# The program is not named after its target: Ninja refuses a custom target whose name is also the
# path of its output ("multiple rules generate tests/fuzz/fuzz_scenario").
set(fuzz_bin ${CMAKE_CURRENT_BINARY_DIR}/fuzz_scenario_fuzzer)
set(fuzz_sources
    ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_scenario.cpp
    ${CMAKE_SOURCE_DIR}/core/src/config.cpp
    ${CMAKE_SOURCE_DIR}/core/src/config_documenter.cpp
    ${CMAKE_SOURCE_DIR}/core/src/config_scenario.cpp
    ${CMAKE_SOURCE_DIR}/core/src/config_tree.cpp
    ${CMAKE_SOURCE_DIR}/core/src/geometry.cpp
    ${CMAKE_SOURCE_DIR}/core/src/registry.cpp
    ${CMAKE_SOURCE_DIR}/sorter/src/machine.cpp)
set(fuzz_include_flags -I${CMAKE_SOURCE_DIR}/core/include -I${CMAKE_SOURCE_DIR}/sorter/include)
foreach(d ${fuzz_eigen_inc})
  list(APPEND fuzz_include_flags -isystem ${d})
endforeach()
add_custom_command(
  OUTPUT ${fuzz_bin}
  COMMAND ${SORTSIM_CLANGXX} -std=c++17 -g -O1 -fno-omit-frame-pointer
          -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
          ${fuzz_include_flags} ${fuzz_sources} -lyaml-cpp -o ${fuzz_bin}
  DEPENDS ${fuzz_sources}
          ${CMAKE_SOURCE_DIR}/core/include/sortsim/core/config.hpp
          ${CMAKE_SOURCE_DIR}/core/src/config_tree.hpp
          ${CMAKE_SOURCE_DIR}/core/include/sortsim/core/geometry.hpp
          ${CMAKE_SOURCE_DIR}/core/include/sortsim/core/registry.hpp
          ${CMAKE_SOURCE_DIR}/sorter/include/sortsim/sorter/machine.hpp
  COMMENT "Building the libFuzzer target fuzz_scenario with ${SORTSIM_CLANGXX}"
  VERBATIM)
add_custom_target(fuzz_scenario DEPENDS ${fuzz_bin})

# The test builds the target first (a fixture), so `ctest -L fuzz` works in a fresh build folder.
add_test(NAME fuzz_scenario_build
         COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target fuzz_scenario)
set_tests_properties(fuzz_scenario_build PROPERTIES LABELS "fuzz;slow" FIXTURES_SETUP fuzz_bin)

# New inputs go to the first corpus folder (in the build); the seeds in the source are only read.
set(fuzz_corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus)
set(fuzz_seed_dirs ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
if(EXISTS ${CMAKE_SOURCE_DIR}/scenarios)
  list(APPEND fuzz_seed_dirs ${CMAKE_SOURCE_DIR}/scenarios)
endif()
set(fuzz_seed_args "")
foreach(d ${fuzz_seed_dirs})
  string(APPEND fuzz_seed_args " '${d}'")
endforeach()
add_test(NAME fuzz_scenario_parser
         COMMAND ${CMAKE_COMMAND} -E env
                 ASAN_OPTIONS=detect_leaks=1:abort_on_error=0
                 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
                 sh -c "mkdir -p '${fuzz_corpus}' '${CMAKE_CURRENT_BINARY_DIR}/artifacts' && exec '${fuzz_bin}' -max_total_time=${SORTSIM_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048 -max_len=4096 -print_final_stats=1 -dict='${CMAKE_CURRENT_SOURCE_DIR}/scenario.dict' -artifact_prefix='${CMAKE_CURRENT_BINARY_DIR}/artifacts/' '${fuzz_corpus}'${fuzz_seed_args}")
set_tests_properties(fuzz_scenario_parser PROPERTIES LABELS "fuzz;slow" FIXTURES_REQUIRED fuzz_bin
                     TIMEOUT 600)
# Inputs that once crashed (tests/fuzz/crashes/), run once each: they must stay fixed.
file(GLOB fuzz_crashes ${CMAKE_CURRENT_SOURCE_DIR}/crashes/*)
if(fuzz_crashes)
  add_test(NAME fuzz_scenario_reproducers
           COMMAND ${CMAKE_COMMAND} -E env SORTSIM_FUZZ_STRICT=1 ${fuzz_bin} -runs=1 ${fuzz_crashes})
  set_tests_properties(fuzz_scenario_reproducers PROPERTIES LABELS "fuzz;slow" FIXTURES_REQUIRED fuzz_bin)
endif()
