# Whole-program tests: broken scenarios, end-to-end runs, determinism and restart.
file(GLOB INTEGRATION_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(test_integration ${INTEGRATION_TEST_SOURCES})
target_link_libraries(test_integration PRIVATE sortsim_sorter nlohmann_json::nlohmann_json GTest::gtest_main)
# The program's parts, as the program has them (GridSort registers its algorithm from a static
# object: a broken scenario with a model that does not fit the camera needs it loaded).
if(TARGET sortsim_gridsort)
  target_link_libraries(test_integration PRIVATE sortsim_gridsort)
  target_link_options(test_integration PRIVATE "LINKER:--no-as-needed")
  target_compile_definitions(test_integration PRIVATE SORTSIM_HAVE_GRIDSORT=1)
endif()
set_target_properties(test_integration PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_compile_definitions(test_integration PRIVATE
  SORTSIM_SOURCE_DIR="${CMAKE_SOURCE_DIR}" SORTSIM_PROGRAM="$<TARGET_FILE:sortsim>")
add_dependencies(test_integration sortsim)
gtest_discover_tests(test_integration WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
  PROPERTIES LABELS "integration" TIMEOUT 900 DISCOVERY_TIMEOUT 60)

# docs/scenario-reference.md is generated from the readers; it must say what the code reads.
add_test(NAME scenario_reference_is_current
  COMMAND sh -c "'$<TARGET_FILE:sortsim>' scenario-reference | diff -u '${CMAKE_SOURCE_DIR}/docs/scenario-reference.md' - > /dev/null || { echo 'docs/scenario-reference.md is out of date: run build/sortsim scenario-reference --out docs/scenario-reference.md'; exit 1; }")
set_tests_properties(scenario_reference_is_current PROPERTIES LABELS "integration;fast")
