find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# Where the shared real volumes and regression cases live (read in place,
# never copied): ../shared beside the checkout unless told otherwise.
set(ARISO_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Folder holding data/ and cases/")

# One test target per layer of core/ (docs/architecture.md), named after it.
# The algorithm layers' tests link no I/O (no Draco, OpenEXR or zlib); they
# may use the layers above theirs to make inputs and check outputs. All of
# these also run in the sanitizer build.
function(ariso_test_target layer)
  cmake_parse_arguments(T "" "" "LIBS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${layer}/*_test.cc)
  add_executable(ariso_${layer}_tests ${sources} test_util.cc)
  target_include_directories(ariso_${layer}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(ariso_${layer}_tests PRIVATE ${T_LIBS} GTest::gtest_main GTest::gmock ariso_warnings)
  target_compile_definitions(ariso_${layer}_tests PRIVATE ARISO_SHARED_DIR="${ARISO_SHARED_DIR}"
                                                         ARISO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(ariso_${layer}_tests PROPERTIES LABELS "core;${layer}" DISCOVERY_TIMEOUT 60)
  ariso_room(tests/${layer} ariso_${layer}_tests)
endfunction()
# The shared helpers (tests/*.h, test_util.cc) include no file format and no
# product: the algorithm tests link neither.
add_library(ariso_test_helpers INTERFACE)
target_link_libraries(ariso_test_helpers INTERFACE ariso_base ariso_analysis ariso_adaptive ariso_extract ariso_fourd)
ariso_room(tests ariso_test_helpers)
set(helpers ariso_test_helpers)
ariso_test_target(base LIBS ariso_base ariso_tablegen_geometry ${helpers})
ariso_test_target(analysis LIBS ariso_base ariso_analysis ariso_extract ${helpers})
ariso_test_target(adaptive LIBS ariso_base ariso_adaptive ariso_analysis ariso_extract ${helpers})
ariso_test_target(extract LIBS ariso_base ariso_analysis ariso_extract ${helpers})
ariso_test_target(fourd LIBS ariso_base ariso_analysis ariso_extract ariso_fourd ${helpers})
ariso_test_target(volumes LIBS ariso_base ariso_volumes ZLIB::ZLIB PkgConfig::ZSTD nlohmann_json::nlohmann_json ${helpers})
ariso_test_target(meshes LIBS ariso_base ariso_volumes ariso_meshes ariso_analysis ariso_extract ariso_fourd ${helpers})
ariso_test_target(data LIBS ariso_core ${helpers})
ariso_test_target(cli LIBS ariso_core ${helpers})
if(TARGET ariso)
  target_compile_definitions(ariso_cli_tests PRIVATE ARISO_CLI="$<TARGET_FILE:ariso>")
  add_dependencies(ariso_cli_tests ariso)
endif()

# NIfTI against an independent writer (Debian's python3-nibabel, hence its
# /usr/bin/python3): real volumes round-trip, bad files are refused.
if(TARGET ariso)
  add_test(NAME Nifti.NibabelRoundTripsAndBadFiles
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/volumes/nifti_test.py $<TARGET_FILE:ariso> ${ARISO_SHARED_DIR})
  set_tests_properties(Nifti.NibabelRoundTripsAndBadFiles PROPERTIES LABELS core)
  # Zarr v2 and OME-Zarr groups written by Debian's python3-zarr 2.13, bad
  # stores, and ariso's own sharded v3 writer read back.
  add_test(NAME Zarr.PythonZarrRoundTripsAndBadStores
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/volumes/zarr_test.py $<TARGET_FILE:ariso> ${ARISO_SHARED_DIR})
  set_tests_properties(Zarr.PythonZarrRoundTripsAndBadStores PROPERTIES LABELS core)
  # Bricked extraction of a 256 MiB Zarr store and the same samples as a
  # mapped raw NRRD (python3-zarr and numpy write them): peak RSS below half
  # the volume, the unbricked topology, the same mesh from both; a 4D store.
  add_test(NAME Bricked.ZarrAndMappedNrrdStayBelowTheVolume
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/volumes/bricked_test.py $<TARGET_FILE:ariso>)
  set_tests_properties(Bricked.ZarrAndMappedNrrdStayBelowTheVolume PROPERTIES LABELS core)
  # Zarr v3 against zarrita (npm, tests/volumes/zarrita: ./dev test runs its
  # npm ci): zarrita's arrays read by ariso, ariso's sharded output read by
  # zarrita.
  find_program(ARISO_NODE node)
  if(ARISO_NODE)
    add_test(NAME Zarr.ZarritaV3BothWays
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/volumes/zarrita_test.py $<TARGET_FILE:ariso> ${ARISO_SHARED_DIR})
    set_tests_properties(Zarr.ZarritaV3BothWays PROPERTIES LABELS core)
  endif()
  # DICOM series written by pydicom (python3-pydicom), recompressed by gdcmconv.
  set(ARISO_DICOM_SERVICE "")
  if(TARGET ariso-server)
    set(ARISO_DICOM_SERVICE $<TARGET_FILE:ariso-server> $<TARGET_FILE:ariso-client>)
  endif()
  add_test(NAME Dicom.PydicomSeriesAndBadSeries
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/volumes/dicom_test.py $<TARGET_FILE:ariso> ${ARISO_SHARED_DIR}
                   ${ARISO_DICOM_SERVICE})
  set_tests_properties(Dicom.PydicomSeriesAndBadSeries PROPERTIES LABELS core)
endif()

# Includes point where their rooms' targets link (cmake/layers.cmake; the
# build checks it too), and docs/architecture.md's table is the rule's.
add_test(NAME Layers.IncludesPointOneWay
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check_layers.py
                 --rules ${CMAKE_BINARY_DIR}/layer_rules.json --check-doc docs/architecture.md ${PROJECT_SOURCE_DIR})
add_test(NAME Layers.CheckerRefusesEveryFormOfAWrongInclude
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check_layers_test.py)
set_tests_properties(Layers.IncludesPointOneWay Layers.CheckerRefusesEveryFormOfAWrongInclude PROPERTIES LABELS core)

# Service tests: ariso-server and ariso-client as real processes on loopback.
if(TARGET ariso-server)
  file(GLOB ARISO_SERVER_TESTS CONFIGURE_DEPENDS server/*.cc)
  add_executable(ariso_server_tests ${ARISO_SERVER_TESTS} test_util.cc)
  target_include_directories(ariso_server_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/server)
  target_link_libraries(ariso_server_tests PRIVATE ariso_service ariso_load ariso_proto_convert ariso_test_helpers
                                                   ariso_meshes ariso_base GTest::gtest_main ariso_warnings)
  ariso_room(tests/server ariso_server_tests)
  target_compile_definitions(ariso_server_tests PRIVATE
    ARISO_SHARED_DIR="${ARISO_SHARED_DIR}"
    ARISO_SERVER="$<TARGET_FILE:ariso-server>"
    ARISO_CLIENT="$<TARGET_FILE:ariso-client>"
    ARISO_BENCH="$<TARGET_FILE:ariso-bench>"
    ARISO_CLI="$<TARGET_FILE:ariso>"
    ARISO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(ariso_server_tests ariso-server ariso-client ariso-bench ariso)
  gtest_discover_tests(ariso_server_tests PROPERTIES LABELS service DISCOVERY_TIMEOUT 60)
  # deploy/ (systemd, container, Kubernetes, nginx) against the real server's flags.
  add_test(NAME Deploy.FilesAgreeWithTheServer
           COMMAND python3 ${PROJECT_SOURCE_DIR}/tools/check_deploy.py ${PROJECT_SOURCE_DIR} $<TARGET_FILE:ariso-server>)
  set_tests_properties(Deploy.FilesAgreeWithTheServer PROPERTIES LABELS service)
endif()

# The sources are as clang-format writes them (.clang-format, tools/check_format.sh --fix).
add_test(NAME Format.SourcesAreClangFormatted COMMAND ${PROJECT_SOURCE_DIR}/tools/check_format.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(Format.SourcesAreClangFormatted PROPERTIES LABELS core)
