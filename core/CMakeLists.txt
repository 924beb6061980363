# The table generator runs at build time; it is never sanitized (it is not
# shipped) and its output is a plain C++ source compiled into ariso_core.
add_executable(ariso_tablegen tablegen/tablegen_main.cc tablegen/convex_hull_table.cc)
target_include_directories(ariso_tablegen PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ariso_tablegen PRIVATE Qhull::qhull_r TBB::tbb ariso_warnings)

set(ARISO_TABLE_SOURCE ${CMAKE_CURRENT_BINARY_DIR}/iso_table_data.cc)
add_custom_command(
  OUTPUT ${ARISO_TABLE_SOURCE}
  COMMAND ariso_tablegen ${ARISO_TABLE_SOURCE}
  DEPENDS ariso_tablegen
  COMMENT "Generating the 3D and 4D convex-hull isosurface tables")
set_source_files_properties(${ARISO_TABLE_SOURCE} PROPERTIES COMPILE_OPTIONS "-w")

file(GLOB ARISO_CORE_SOURCES CONFIGURE_DEPENDS ariso/*.cc)
add_library(ariso_core STATIC ${ARISO_CORE_SOURCES} ${ARISO_TABLE_SOURCE})
target_include_directories(ariso_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ariso_core
  PUBLIC absl::status absl::statusor absl::strings TBB::tbb ariso_sanitize
  PRIVATE absl::flat_hash_map absl::flat_hash_set draco::draco OpenEXR::OpenEXR Imath::Imath ZLIB::ZLIB ariso_warnings)

# Command-line pieces shared by `ariso` and `ariso-client`.
add_library(ariso_cli_common STATIC cli/cli_common.cc)
target_include_directories(ariso_cli_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(ariso_cli_common PUBLIC ariso_core CLI11::CLI11 PRIVATE ariso_warnings)

file(GLOB ARISO_CLI_SOURCES CONFIGURE_DEPENDS cli/*.cc)
list(REMOVE_ITEM ARISO_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_common.cc)
add_executable(ariso ${ARISO_CLI_SOURCES})
target_link_libraries(ariso PRIVATE ariso_cli_common ariso_warnings)
