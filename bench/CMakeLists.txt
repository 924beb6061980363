# Benchmarks. Speed is measured here, never asserted in tests.
#
# ariso_vs_flying_edges needs VTK (deploy/install-deps.sh --bench installs
# libvtk9-dev); without it the target is skipped with a message.
find_package(VTK 9 QUIET COMPONENTS CommonCore CommonDataModel CommonExecutionModel FiltersCore)
if(VTK_FOUND)
  add_executable(ariso_vs_flying_edges ariso_vs_flying_edges.cc)
  target_link_libraries(ariso_vs_flying_edges PRIVATE ariso_core ${VTK_LIBRARIES})
  vtk_module_autoinit(TARGETS ariso_vs_flying_edges MODULES ${VTK_LIBRARIES})
else()
  message(STATUS "VTK not found: the Flying Edges comparison (bench/ariso_vs_flying_edges) is not built")
endif()
