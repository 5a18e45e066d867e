if(NOT TARGET sortsim_gridsort)
  return()
endif()
add_executable(test_gridsort test_dataset.cpp test_model.cpp test_training.cpp test_activation.cpp
  tiny_data.cpp)
# No LibTorch here: the tests use gridsort's public API only (fast to compile).
target_link_libraries(test_gridsort PRIVATE sortsim_gridsort GTest::gtest_main)
set_target_properties(test_gridsort PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
# Loading LibTorch takes seconds on a busy 2-core machine: list the tests when ctest runs, not after
# every build.
gtest_discover_tests(test_gridsort WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
  DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120
  PROPERTIES LABELS "gridsort;fast" TIMEOUT 300)

# The LibTorch modules themselves (network.hpp, internal to gridsort): a test that links LibTorch.
find_package(Torch REQUIRED)
add_executable(test_gridsort_network test_network.cpp)
target_link_libraries(test_gridsort_network PRIVATE sortsim_gridsort ${TORCH_LIBRARIES} GTest::gtest_main)
separate_arguments(GRIDSORT_TEST_TORCH_FLAGS UNIX_COMMAND "${TORCH_CXX_FLAGS}")
target_compile_options(test_gridsort_network PRIVATE ${GRIDSORT_TEST_TORCH_FLAGS})
set_target_properties(test_gridsort_network PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
gtest_discover_tests(test_gridsort_network WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
  DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120
  PROPERTIES LABELS "gridsort;fast" TIMEOUT 300)
