# test_sorter: the classical sorting algorithms on synthetic frames (label "sorter;fast"); with
# render/ in the build, also detection and tracking on frames of the real camera.
set(SORTER_TEST_SOURCES test_algorithms.cpp test_algorithm_loop.cpp test_scenario_settings.cpp)
if(TARGET sortsim_render)
  list(APPEND SORTER_TEST_SOURCES test_rendered.cpp)
endif()
if(TARGET sortsim_coupling)
  # The machine-level jet cases (sorter/src/validation_machine_jets.cpp) exist only then.
  list(APPEND SORTER_TEST_SOURCES test_machine_validation.cpp)
endif()
add_executable(test_sorter ${SORTER_TEST_SOURCES})
target_link_libraries(test_sorter PRIVATE sortsim_sorter GTest::gtest_main ${OpenCV_LIBS})
if(TARGET sortsim_render)
  target_link_libraries(test_sorter PRIVATE sortsim_render)
endif()
if(TARGET sortsim_render AND TARGET sortsim_dem)
  # The DEM's particle shapes on rendered frames.
  target_link_libraries(test_sorter PRIVATE sortsim_dem)
  target_compile_definitions(test_sorter PRIVATE SORTSIM_TEST_HAVE_DEM)
endif()
set_target_properties(test_sorter PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
gtest_discover_tests(test_sorter WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                     PROPERTIES LABELS "sorter;fast")
