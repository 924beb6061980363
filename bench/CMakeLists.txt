# Benchmarks. Speed is measured here, never asserted in tests.

# Stage micro-benchmarks (Google Benchmark).
find_package(benchmark CONFIG REQUIRED)
add_executable(ariso_extract_benchmark extract_benchmark.cc)
target_link_libraries(ariso_extract_benchmark PRIVATE ariso_core benchmark::benchmark)

# ariso_vs_flying_edges needs VTK (deploy/install-deps.sh --bench installs
# libvtk9-dev); without it the target is skipped with a message.
find_package(VTK 9 QUIET COMPONENTS CommonCore CommonDataModel CommonExecutionModel FiltersCore)
# OpenVDB (libopenvdb-dev) ships only a FindOpenVDB.cmake that brings its own
# FindTBB/FindOpenEXR along; we look for the library and headers directly so
# that those cannot shadow the packages the core found.
find_library(ARISO_OPENVDB_LIBRARY openvdb)
find_path(ARISO_OPENVDB_INCLUDE openvdb/openvdb.h)
if(VTK_FOUND)
  # VTK 9.1's headers do not parse as C++20: its wrapper is a C++17 library.
  add_library(ariso_vtk_reference STATIC vtk_flying_edges.cc)
  target_include_directories(ariso_vtk_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  set_target_properties(ariso_vtk_reference PROPERTIES CXX_STANDARD 17)
  target_link_libraries(ariso_vtk_reference PRIVATE ${VTK_LIBRARIES})
  vtk_module_autoinit(TARGETS ariso_vtk_reference MODULES ${VTK_LIBRARIES})
  add_executable(ariso_vs_flying_edges ariso_vs_flying_edges.cc)
  target_link_libraries(ariso_vs_flying_edges PRIVATE ariso_core ariso_vtk_reference)
else()
  message(STATUS "VTK not found: the Flying Edges comparison (bench/ariso_vs_flying_edges) is not built")
endif()

# ariso_adaptive_comparison: adaptive vs full vs Flying Edges vs quadric
# decimation vs OpenVDB (deploy/install-deps.sh --bench installs both).
if(VTK_FOUND AND ARISO_OPENVDB_LIBRARY AND ARISO_OPENVDB_INCLUDE)
  add_library(ariso_openvdb_reference STATIC openvdb_mesher.cc)
  set_target_properties(ariso_openvdb_reference PROPERTIES CXX_STANDARD 17)
  target_include_directories(ariso_openvdb_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                             PRIVATE ${ARISO_OPENVDB_INCLUDE})
  target_link_libraries(ariso_openvdb_reference PRIVATE ${ARISO_OPENVDB_LIBRARY} TBB::tbb)
  add_executable(ariso_adaptive_comparison adaptive_comparison.cc)
  target_link_libraries(ariso_adaptive_comparison PRIVATE ariso_core ariso_vtk_reference ariso_openvdb_reference)
else()
  message(STATUS "VTK or OpenVDB not found: bench/ariso_adaptive_comparison is not built")
endif()

# ariso_4d_benchmark: 4D tetrahedra full vs adaptive, slices from a cached 4D
# isosurface vs 3D extraction of the frame, interval volumes.
add_executable(ariso_4d_benchmark four_d_benchmark.cc)
target_link_libraries(ariso_4d_benchmark PRIVATE ariso_core ariso_warnings)
ariso_room(bench ariso_extract_benchmark ariso_vtk_reference ariso_vs_flying_edges ariso_openvdb_reference
           ariso_adaptive_comparison ariso_4d_benchmark)
