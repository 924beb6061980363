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
