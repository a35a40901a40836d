# File readers, parameter structs and the transfer-function table: the only code the OpenCL
# renderer and the reference renderer share.
find_package(BZip2 REQUIRED) # bzip2-encoded NRRD
add_library(keylight_common STATIC
  volume.cpp
  volume_io.cpp
  transfer_function.cpp
  image_io.cpp
  params.cpp
  storage.cpp
  scene.cpp
  view_state.cpp)
target_include_directories(keylight_common PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(keylight_common
  PUBLIC glm::glm
  PRIVATE keylight_flags nlohmann_json::nlohmann_json ZLIB::ZLIB BZip2::BZip2 opencv_core opencv_imgcodecs)
