# The independent CPU reference renderer (METHOD.md E1/E2): scalar C++ in double precision.
add_library(keylight_reference STATIC
  shape_volume.cpp
  light_volume.cpp
  raycast.cpp
  reference_renderer.cpp
  transfer_function.cpp)
target_include_directories(keylight_reference PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(keylight_reference
  PUBLIC keylight_common
  PRIVATE keylight_flags Threads::Threads)
