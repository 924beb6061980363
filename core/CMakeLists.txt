# The table generator runs at build time; it is never sanitized (it is not
# shipped) and its output is a plain C++ source compiled into ariso_base.
# It uses base's header-only cube (ariso_base_headers: ariso_base itself is
# built from its output), and the base tests check its exact geometry
# (ariso_tablegen_geometry).
add_library(ariso_base_headers INTERFACE)
target_include_directories(ariso_base_headers INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
ariso_room(core/ariso/base ariso_base_headers)
add_library(ariso_tablegen_geometry INTERFACE)
target_link_libraries(ariso_tablegen_geometry INTERFACE ariso_base_headers)
add_executable(ariso_tablegen tablegen/tablegen_main.cc tablegen/convex_hull_table.cc)
target_link_libraries(ariso_tablegen PRIVATE ariso_tablegen_geometry Qhull::qhull_r TBB::tbb ariso_warnings)
ariso_room(core/tablegen ariso_tablegen ariso_tablegen_geometry)
# The tsan preset's TBB is built with TSan (tools/tsan.sh) and needs TSan's
# runtime in the program; the generator's own code is not instrumented (it
# is a build step, not under test), so TSan would misread its hand-overs.
set(ARISO_TABLEGEN_ENV)
if(ARISO_TSAN)
  target_link_options(ariso_tablegen PRIVATE -fsanitize=thread)
  set(ARISO_TABLEGEN_ENV ${CMAKE_COMMAND} -E env TSAN_OPTIONS=report_bugs=0)
endif()

set(ARISO_TABLE_SOURCE ${CMAKE_CURRENT_BINARY_DIR}/iso_table_data.cc)
add_custom_command(
  OUTPUT ${ARISO_TABLE_SOURCE}
  COMMAND ${ARISO_TABLEGEN_ENV} $<TARGET_FILE:ariso_tablegen> ${ARISO_TABLE_SOURCE}
  DEPENDS ariso_tablegen
  COMMENT "Generating the 3D and 4D convex-hull isosurface tables")
set_source_files_properties(${ARISO_TABLE_SOURCE} PROPERTIES COMPILE_OPTIONS "-w")

# The library in layers, one folder and one target each. A layer may include
# exactly the layers its DEPS name (cmake/layers.cmake: the build checks every
# include against them; docs/architecture.md has the table):
#
#   base ─┬─ volumes                 volume files (NRRD, NIfTI, DICOM, raw, OpenEXR, Zarr), file access
#         │    └─ meshes             mesh files (PLY, OBJ, VTK, glb) and codecs (Draco, .tet)
#         ├─ analysis                checks and distances of meshes
#         └─ adaptive                the paper's steps 1-5
#              └─ extract (+ analysis)   extraction, the pipeline
#                   └─ fourd             slices, interval volumes
#                        └─ product (+ meshes)   (volume, query) -> product + stats
function(ariso_layer name)
  cmake_parse_arguments(L "" "" "DEPS;PRIVATE_DEPS;EXTRA_SOURCES" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ariso/${name}/*.cc)
  if(sources OR L_EXTRA_SOURCES)
    add_library(ariso_${name} STATIC ${sources} ${L_EXTRA_SOURCES})
    target_link_libraries(ariso_${name} PUBLIC ${L_DEPS} PRIVATE ${L_PRIVATE_DEPS} ariso_warnings)
  else()
    add_library(ariso_${name} INTERFACE)
    target_link_libraries(ariso_${name} INTERFACE ${L_DEPS})
  endif()
  ariso_room(core/ariso/${name} ariso_${name})
endfunction()

ariso_layer(base EXTRA_SOURCES ${ARISO_TABLE_SOURCE}
  DEPS absl::status absl::statusor absl::strings TBB::tbb ariso_sanitize)
target_include_directories(ariso_base PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
ariso_layer(volumes DEPS ariso_base PRIVATE_DEPS OpenEXR::OpenEXR Imath::Imath ZLIB::ZLIB NiftiClib::nifti2 gdcmMSFF
  nlohmann_json::nlohmann_json PkgConfig::BLOSC PkgConfig::ZSTD)
ariso_layer(meshes DEPS ariso_base ariso_volumes
  PRIVATE_DEPS absl::flat_hash_map absl::flat_hash_set draco::draco ZLIB::ZLIB)
ariso_layer(analysis DEPS ariso_base PRIVATE_DEPS absl::flat_hash_map absl::flat_hash_set)
ariso_layer(adaptive DEPS ariso_base PRIVATE_DEPS absl::flat_hash_map absl::flat_hash_set)
ariso_layer(extract DEPS ariso_base ariso_adaptive ariso_analysis PRIVATE_DEPS absl::flat_hash_map absl::flat_hash_set)
ariso_layer(fourd DEPS ariso_base ariso_adaptive ariso_analysis ariso_extract
  PRIVATE_DEPS absl::flat_hash_map absl::flat_hash_set)
ariso_layer(product DEPS ariso_base ariso_adaptive ariso_analysis ariso_extract ariso_fourd ariso_volumes ariso_meshes)

# Everything, for the programs: they may include every layer.
add_library(ariso_core INTERFACE)
target_link_libraries(ariso_core INTERFACE ariso_base ariso_volumes ariso_meshes ariso_analysis ariso_adaptive
                                           ariso_extract ariso_fourd ariso_product)

# Command-line pieces shared by `ariso` and `ariso-client`.
add_library(ariso_cli_common STATIC cli/cli_common.cc cli/stats_json.cc)
target_include_directories(ariso_cli_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(ariso_cli_common PUBLIC ariso_core CLI11::CLI11 PRIVATE ariso_warnings)

file(GLOB ARISO_CLI_SOURCES CONFIGURE_DEPENDS cli/*.cc)
list(REMOVE_ITEM ARISO_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_common.cc ${CMAKE_CURRENT_SOURCE_DIR}/cli/stats_json.cc)
add_executable(ariso ${ARISO_CLI_SOURCES})
target_link_libraries(ariso PRIVATE ariso_cli_common ariso_warnings)
ariso_room(core/cli ariso_cli_common ariso)
