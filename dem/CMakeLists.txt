# dem: discrete element engine for rigid clusters of spheres (contacts, walls, feeder, neighbour
# lists, integration, checkpoints, VTK/CSV output) and its validation suite ("sortsim validate dem").
file(GLOB DEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(sortsim_dem ${DEM_SOURCES})
target_include_directories(sortsim_dem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                       PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(sortsim_dem PUBLIC sortsim_core PRIVATE OpenMP::OpenMP_CXX)
# The block kernel of the first half-step: no fused multiply-adds (every clone gives the scalar
# path's bits); no trapping math and no errno from sqrt, so its selects and square roots vectorise.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/integrate_rows.cpp PROPERTIES
                            COMPILE_OPTIONS "-ffp-contract=off;-fno-trapping-math;-fno-math-errno")
