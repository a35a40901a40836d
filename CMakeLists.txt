cmake_minimum_required(VERSION 3.20)
project(keylight VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(KEYLIGHT_BUILD_TESTS "Build the test suite" ON)
option(KEYLIGHT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(KEYLIGHT_FUZZ "Build the libFuzzer parser targets (needs clang; instruments everything)" OFF)

find_package(OpenCL REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(glm REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)

# Distributed rendering (`keylight render --distributed`, host/distributed.*): MPI and IceT.
# AUTO builds it when both are found, ON requires them, OFF leaves it out.
set(KEYLIGHT_DISTRIBUTED AUTO CACHE STRING "MPI + IceT distributed rendering: AUTO, ON or OFF")
set_property(CACHE KEYLIGHT_DISTRIBUTED PROPERTY STRINGS AUTO ON OFF)
set(KEYLIGHT_HAVE_DISTRIBUTED OFF)
if(NOT KEYLIGHT_DISTRIBUTED STREQUAL "OFF")
  list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
  set(MPI_CXX_SKIP_MPICXX ON) # the C API only, from C++
  find_package(MPI COMPONENTS CXX QUIET)
  find_package(IceT QUIET)
  if(MPI_CXX_FOUND AND IceT_FOUND)
    set(KEYLIGHT_HAVE_DISTRIBUTED ON)
    message(STATUS "keylight: distributed rendering on (MPI ${MPI_CXX_VERSION}, IceT in ${IceT_INCLUDE_DIR})")
  elseif(KEYLIGHT_DISTRIBUTED STREQUAL "ON")
    message(FATAL_ERROR "KEYLIGHT_DISTRIBUTED=ON needs MPI (libopenmpi-dev) and IceT (paraview-dev, paraview); found MPI: ${MPI_CXX_FOUND}, IceT: ${IceT_FOUND}")
  else()
    message(STATUS "keylight: distributed rendering off (needs libopenmpi-dev and paraview-dev)")
  endif()
endif()

# Flags travel in INTERFACE targets, linked where needed.
add_library(keylight_warnings INTERFACE)
target_compile_options(keylight_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter)
add_library(keylight_sanitizers INTERFACE)
if(KEYLIGHT_SANITIZE)
  target_compile_options(keylight_sanitizers INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(keylight_sanitizers INTERFACE -fsanitize=address,undefined)
endif()
if(KEYLIGHT_FUZZ)
  # Coverage and sanitizers on every library, so the fuzzers see inside the parsers.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
add_library(keylight_flags INTERFACE)
target_link_libraries(keylight_flags INTERFACE keylight_warnings keylight_sanitizers)

add_subdirectory(kernels)
add_subdirectory(common)
add_subdirectory(compare)
add_subdirectory(reference)
add_subdirectory(host)
add_subdirectory(viewer) # optional: configures nothing when GLFW or ImGui is missing
add_subdirectory(app)
add_subdirectory(bench)
# The libraries go into the Python module and into other projects' shared libraries too.
set_target_properties(keylight_common keylight_kernels keylight_host keylight_compare
  keylight_reference keylight_cli PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_subdirectory(python) # optional: configures nothing when pybind11 or the Python headers are missing
include(cmake/install.cmake) # cmake --install: headers, libraries, find_package(Keylight CONFIG)

if(KEYLIGHT_FUZZ)
  add_subdirectory(fuzz)
endif()

if(KEYLIGHT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
