find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# Where the shared real volumes and regression cases live (read in place,
# never copied): ../shared beside the checkout unless told otherwise.
set(ARISO_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Folder holding data/ and cases/")

# Core tests: the library alone; these also run in the sanitizer build.
file(GLOB ARISO_CORE_TESTS CONFIGURE_DEPENDS core/*_test.cc)
add_executable(ariso_core_tests ${ARISO_CORE_TESTS} test_util.cc)
target_include_directories(ariso_core_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ariso_core_tests PRIVATE ariso_core GTest::gtest_main GTest::gmock ZLIB::ZLIB ariso_warnings)
target_compile_definitions(ariso_core_tests PRIVATE ARISO_SHARED_DIR="${ARISO_SHARED_DIR}")
if(TARGET ariso)
  target_compile_definitions(ariso_core_tests PRIVATE ARISO_CLI="$<TARGET_FILE:ariso>")
  add_dependencies(ariso_core_tests ariso)
endif()
gtest_discover_tests(ariso_core_tests PROPERTIES LABELS core DISCOVERY_TIMEOUT 60)

# Service tests: ariso-server and ariso-client as real processes on loopback.
if(TARGET ariso-server)
  file(GLOB ARISO_SERVER_TESTS CONFIGURE_DEPENDS server/*.cc)
  add_executable(ariso_server_tests ${ARISO_SERVER_TESTS} test_util.cc)
  target_include_directories(ariso_server_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/server)
  target_link_libraries(ariso_server_tests PRIVATE ariso_service ariso_client_lib GTest::gtest_main ariso_warnings)
  target_compile_definitions(ariso_server_tests PRIVATE
    ARISO_SHARED_DIR="${ARISO_SHARED_DIR}"
    ARISO_SERVER="$<TARGET_FILE:ariso-server>"
    ARISO_CLIENT="$<TARGET_FILE:ariso-client>"
    ARISO_CLI="$<TARGET_FILE:ariso>"
    ARISO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(ariso_server_tests ariso-server ariso-client ariso)
  gtest_discover_tests(ariso_server_tests PROPERTIES LABELS service DISCOVERY_TIMEOUT 60)
endif()
