# The OpenCL backend: devices, programs, the three kernels' wrappers and the Renderer.
add_library(keylight_host STATIC
  cl_error.cpp
  empty_space.cpp
  device.cpp
  program_cache.cpp
  shape_volume.cpp
  storage.cpp
  light_volume.cpp
  preintegration.cpp
  raycast.cpp
  renderer.cpp
  memory_plan.cpp
  device_data.cpp
  device_volume.cpp)
target_include_directories(keylight_host PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_compile_definitions(keylight_host PUBLIC CL_HPP_TARGET_OPENCL_VERSION=120
  CL_HPP_MINIMUM_OPENCL_VERSION=120 CL_HPP_ENABLE_EXCEPTIONS)
target_link_libraries(keylight_host
  PUBLIC keylight_common OpenCL::OpenCL
  PRIVATE keylight_flags keylight_kernels Threads::Threads)

# Distributed rendering (MPI + IceT; optional, KEYLIGHT_DISTRIBUTED in the top CMakeLists.txt).
if(KEYLIGHT_HAVE_DISTRIBUTED)
  add_library(keylight_distributed STATIC distributed.cpp distributed.h)
  target_link_libraries(keylight_distributed
    PUBLIC keylight_host MPI::MPI_CXX IceT::IceT
    PRIVATE keylight_flags keylight_kernels)
endif()
