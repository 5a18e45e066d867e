file(GLOB TEST_CFD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(test_cfd ${TEST_CFD_SOURCES})
# The multigrid test reaches the solver's internal header.
target_include_directories(test_cfd PRIVATE ${CMAKE_SOURCE_DIR}/cfd/src)
target_link_libraries(test_cfd PRIVATE sortsim_cfd GTest::gtest_main)
set_target_properties(test_cfd PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
gtest_discover_tests(test_cfd WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} PROPERTIES LABELS "cfd;fast")
# The row kernels' bit-for-bit test compares with plain loops: no fused multiply-add there either.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/test_poisson_rows.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
