cmake_minimum_required(VERSION 3.25)
project(ariso VERSION 0.1.0 DESCRIPTION "Adaptive-resolution isosurfaces of 3D and 4D volumes" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ARISO_SANITIZE "Developer build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(ARISO_TSAN "Developer build with ThreadSanitizer (the tsan preset; docs/reliability.md)" OFF)
option(ARISO_BUILD_TESTS "Build the GoogleTest suites" ON)
option(ARISO_BUILD_SERVICE "Build the gRPC service (proto, ariso-server, ariso-client)" ON)
option(ARISO_BUILD_BENCH "Build the benchmarks (the VTK comparison needs libvtk9-dev)" ON)
option(ARISO_FUZZ "Link the fuzz targets with libFuzzer (clang; the fuzz preset)" OFF)
# Extraction counts sign bits with popcount; without x86-64-v2 (POPCNT,
# SSE4.2: every x86-64 server CPU since 2009) it becomes a libgcc call.
option(ARISO_X86_64_V2 "Target x86-64-v2 on x86_64 (POPCNT, SSE4.2)" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

if(ARISO_X86_64_V2 AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_compile_options(-march=x86-64-v2)
endif()

find_package(absl CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(Qhull CONFIG REQUIRED)
find_package(draco CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(Imath CONFIG REQUIRED)
find_package(ZLIB REQUIRED)
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
find_package(NiftiClib REQUIRED)  # cmake/FindNiftiClib.cmake
find_package(GDCM CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
# Zarr: Debian's JSON library and codec libraries (c-blosc 1 and zstd have
# pkg-config files, no CMake config).
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(BLOSC REQUIRED IMPORTED_TARGET blosc)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)

# Warnings for our own code only (not for generated tables or dependencies).
add_library(ariso_warnings INTERFACE)
target_compile_options(ariso_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

# Sanitizers apply to everything built after this point except the table
# generator, which only runs at build time.
add_library(ariso_sanitize INTERFACE)
if(ARISO_SANITIZE)
  target_compile_options(ariso_sanitize INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(ariso_sanitize INTERFACE -fsanitize=address,undefined)
elseif(ARISO_TSAN)
  target_compile_options(ariso_sanitize INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(ariso_sanitize INTERFACE -fsanitize=thread)
endif()

# Rooms (folders and their targets) and the rule of their includes.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
include(cmake/layers.cmake)

add_subdirectory(core)
if(ARISO_BUILD_SERVICE)
  find_package(Protobuf REQUIRED)
  find_package(gRPC CONFIG REQUIRED)
  find_package(tomlplusplus CONFIG REQUIRED)
  add_subdirectory(proto)
  add_subdirectory(server)
  add_subdirectory(client)
endif()

if(ARISO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ARISO_BUILD_TESTS OR ARISO_FUZZ)
  add_subdirectory(fuzz)
endif()
if(ARISO_BUILD_BENCH)
  add_subdirectory(bench)
endif()
ariso_check_layers()
