# File readers, parameter structs and the transfer-function table: the only code the OpenCL
# renderer and the reference renderer share.
find_package(BZip2 REQUIRED) # bzip2-encoded NRRD

# ParaView's continuous colour maps (paraViewPresets()), embedded at build time.
set(KEYLIGHT_PRESETS_CPP ${CMAKE_CURRENT_BINARY_DIR}/paraview_presets_embedded.cpp)
add_custom_command(OUTPUT ${KEYLIGHT_PRESETS_CPP}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${PROJECT_SOURCE_DIR}/data/paraview_presets.json
          -DOUTPUT=${KEYLIGHT_PRESETS_CPP} -DFUNCTION=embeddedParaViewPresets
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_file.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/data/paraview_presets.json ${PROJECT_SOURCE_DIR}/cmake/embed_file.cmake
  COMMENT "Embedding data/paraview_presets.json")

add_library(keylight_common STATIC
  ${KEYLIGHT_PRESETS_CPP}
  volume.cpp
  volume_io.cpp
  transfer_function.cpp
  progress.cpp
  image_io.cpp
  params.cpp
  storage.cpp
  scene.cpp
  view_state.cpp)
target_include_directories(keylight_common PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(keylight_common
  PUBLIC glm::glm
  PRIVATE keylight_flags nlohmann_json::nlohmann_json ZLIB::ZLIB BZip2::BZip2 opencv_core opencv_imgcodecs)
