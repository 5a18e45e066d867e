# core: what every part shares. Scenario reading, machine geometry, random numbers, atomic output,
# VTK series, checkpoints, progress, validation cases, model registries.
add_library(sortsim_core
  src/config.cpp
  src/config_documenter.cpp
  src/config_scenario.cpp
  src/config_tree.cpp
  src/geometry.cpp
  src/io.cpp
  src/memory.cpp
  src/progress.cpp
  src/registry.cpp
  src/validation.cpp
  src/validation_markdown.cpp
  src/vtk_output.cpp
)
target_include_directories(sortsim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sortsim_core
  PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
