# cfd: the air solver (incompressible Navier-Stokes on a staggered grid, projection method,
# multigrid pressure solve) and its validation suite.
file(GLOB CFD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(sortsim_cfd ${CFD_SOURCES})
target_include_directories(sortsim_cfd PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                       PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(sortsim_cfd PUBLIC sortsim_core)
# Its clones for wider vector units must give the same bits as the baseline: no fused multiply-add.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/poisson_rows.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
