# Benchmarks. Speed is measured here, never asserted in tests.

# Stage micro-benchmarks (Google Benchmark).
find_package(benchmark CONFIG REQUIRED)
add_executable(ariso_extract_benchmark extract_benchmark.cc)
target_link_libraries(ariso_extract_benchmark PRIVATE ariso_core benchmark::benchmark)

# ariso_vs_flying_edges needs VTK (deploy/install-deps.sh --bench installs
# libvtk9-dev); without it the target is skipped with a message.
find_package(VTK 9 QUIET COMPONENTS CommonCore CommonDataModel CommonExecutionModel FiltersCore)
if(VTK_FOUND)
  # VTK 9.1's headers do not parse as C++20: its wrapper is a C++17 library.
  add_library(ariso_vtk_reference STATIC vtk_flying_edges.cc)
  set_target_properties(ariso_vtk_reference PROPERTIES CXX_STANDARD 17)
  target_link_libraries(ariso_vtk_reference PRIVATE ${VTK_LIBRARIES})
  vtk_module_autoinit(TARGETS ariso_vtk_reference MODULES ${VTK_LIBRARIES})
  add_executable(ariso_vs_flying_edges ariso_vs_flying_edges.cc)
  target_link_libraries(ariso_vs_flying_edges PRIVATE ariso_core ariso_vtk_reference)
else()
  message(STATUS "VTK not found: the Flying Edges comparison (bench/ariso_vs_flying_edges) is not built")
endif()
